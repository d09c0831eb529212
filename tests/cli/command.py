"""The one way the CLI tests run a command: capture its output, and fail with both streams when
the exit code is not the expected one (expect=None: any)."""
import json
import subprocess


def run_command(command, *args, expect=0, timeout=300, env=None):
    p = subprocess.run([str(command), *map(str, args)], capture_output=True, text=True, timeout=timeout, env=env)
    if expect is not None and p.returncode != expect:
        raise AssertionError(f"{command} {' '.join(map(str, args))}: exit {p.returncode}, expected {expect}\n"
                             f"stdout: {p.stdout}\nstderr: {p.stderr}")
    return p


def xvfb_prefix(xvfb_run):
    """`xvfb-run` with a display number of this call's own. `xvfb-run -a` picks the first free
    number, and two of them started at once (ctest -j, or two test runs on one machine) can pick the
    same one: the loser's program then talks to the winner's server and aborts when it goes away.
    A random number from a large range, skipping those whose lock file exists, makes that
    practically impossible."""
    import os
    import random

    rng = random.SystemRandom()
    for _ in range(100):
        n = rng.randrange(1000, 30000)
        if not os.path.exists(f"/tmp/.X{n}-lock") and not os.path.exists(f"/tmp/.X11-unix/X{n}"):
            break
    # -noreset: a plain Xvfb resets when its last client disconnects and drops connections that
    # arrive meanwhile (pvbatch connects more than once).
    return [str(xvfb_run), "-n", str(n), "-s", "-noreset -screen 0 1280x1024x24"]


def load_json(path):
    """A JSON file written by dupin."""
    with open(path) as f:
        return json.load(f)
