#!/usr/bin/env python3
"""Builds each layering probe (tests/layering/CMakeLists.txt) and checks the outcome.

A probe named X_includes_Y must fail to compile, and the compiler must say that it cannot find the
one header of module Y that the probe includes (not some other error). A probe whose name does not
contain "_includes_" followed by a module name is a control and must compile.
Usage: check_layering.py CMAKE BUILD_DIR SOURCE_DIR PROBE...
"""
import re
import subprocess
import sys


def header_of(source):
    with open(source) as f:
        return re.findall(r'#include "([^"]+)"', f.read())


def main():
    cmake, build, source_dir, probes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
    failures = []
    for probe in probes:
        r = subprocess.run([cmake, "--build", build, "--target", "dupin_layering_" + probe],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        headers = header_of(f"{source_dir}/{probe}.cpp")
        must_fail = not probe.endswith("_below")
        if must_fail:
            header = headers[0]
            if r.returncode == 0:
                failures.append(f"{probe}: compiled, but {header} must not be visible there")
            elif not re.search(re.escape(header) + r".*No such file", r.stdout):
                failures.append(f"{probe}: failed for another reason than the missing {header}:\n{r.stdout[-2000:]}")
            else:
                print(f"ok: {probe}: {header} is not visible")
        else:
            if r.returncode != 0:
                failures.append(f"{probe}: the control did not compile:\n{r.stdout[-2000:]}")
            else:
                print(f"ok: {probe}: compiles ({len(headers)} headers of the modules below)")
    for f in failures:
        print("FAILED:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
