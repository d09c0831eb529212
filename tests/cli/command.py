"""The one way the CLI tests run a command: capture its output, and fail with both streams when
the exit code is not the expected one (expect=None: any)."""
import subprocess


def run_command(command, *args, expect=0, timeout=300, env=None):
    p = subprocess.run([str(command), *map(str, args)], capture_output=True, text=True, timeout=timeout, env=env)
    if expect is not None and p.returncode != expect:
        raise AssertionError(f"{command} {' '.join(map(str, args))}: exit {p.returncode}, expected {expect}\n"
                             f"stdout: {p.stdout}\nstderr: {p.stderr}")
    return p
