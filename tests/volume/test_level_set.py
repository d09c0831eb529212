#!/usr/bin/python3
"""Reads the shell.vdb written by dupin_write_level_set with an independent reader (pyopenvdb,
Debian's python3-openvdb) and checks it against exact sample points of the cells.

Usage: /usr/bin/python3 test_level_set.py PATH/TO/dupin_write_level_set

Runs it twice: the dome shell at its place, and translated far from the origin (float precision).

Checks: grid names, FloatGrid level-set class, one common transform with the requested voxel
size, background = half width; cell interior points negative in the shell and in their layer's
grid (positive in the other layers'); points 3 voxels outside positive; the zero set within one
voxel of the exact boundary (|phi| <= 1 voxel at exact face points, trilinear interpolation).
"""
import json
import math
import os
import subprocess
import sys
import tempfile

import pyopenvdb as vdb


def trilinear(grid, accessor, p):
    x, y, z = grid.transform.worldToIndex(tuple(p))
    i, j, k = math.floor(x), math.floor(y), math.floor(z)
    fx, fy, fz = x - i, y - j, z - k
    value = 0.0
    for di in (0, 1):
        for dj in (0, 1):
            for dk in (0, 1):
                w = (fx if di else 1 - fx) * (fy if dj else 1 - fy) * (fz if dk else 1 - fz)
                value += w * accessor.getValue((i + di, j + dj, k + dk))
    return value


def checkRun(helper, offset):
    failures = []

    def check(condition, message):
        if not condition:
            failures.append(message)

    with tempfile.TemporaryDirectory(prefix="dupin_vdb_") as outdir:
        subprocess.run([helper, outdir] + [str(c) for c in offset], check=True)
        path = os.path.join(outdir, "shell.vdb")
        with open(os.path.join(outdir, "samples.json")) as f:
            samples = json.load(f)
        leftovers = [n for n in os.listdir(outdir) if n not in ("shell.vdb", "samples.json")]
        check(not leftovers, "temporary files left: %s" % leftovers)

        grids, meta = vdb.readAll(path)
        voxel = samples["voxel"]
        byName = {g.name: g for g in grids}
        check(sorted(byName) == sorted(samples["grids"]), "grid names %s" % sorted(byName))
        reference = None
        for g in grids:
            check(isinstance(g, vdb.FloatGrid), "%s is not a FloatGrid" % g.name)
            check(g.gridClass == vdb.GridClass.LEVEL_SET, "%s has class %s" % (g.name, g.gridClass))
            vs = g.transform.voxelSize()
            check(all(abs(c - voxel) < 1e-12 for c in vs), "%s voxel size %s" % (g.name, vs))
            check(abs(g.background - samples["half_width"] * voxel) < 1e-6, "%s background %s" % (g.name, g.background))
            check(g.activeVoxelCount() > 0, "%s is empty" % g.name)
            probe = [g.transform.indexToWorld(ijk) for ijk in ((0, 0, 0), (7, -3, 11))]
            if reference is None:
                reference = probe
            check(all(abs(a - b) < 1e-12 for p, q in zip(probe, reference) for a, b in zip(p, q)),
                  "%s has a different transform" % g.name)
        if failures:
            return failures
        acc = {name: g.getConstAccessor() for name, g in byName.items()}

        def phi(name, p):
            return trilinear(byName[name], acc[name], p)

        worstBoundary = 0.0
        for s in samples["boundary"]:
            for name in s["grids"]:
                value = phi(name, s["p"])
                worstBoundary = max(worstBoundary, abs(value) / voxel)
                check(abs(value) <= voxel, "boundary point %s: |phi| = %.3f voxels in %s" % (s["p"], abs(value) / voxel, name))
        for s in samples["interior"]:
            own = "layer_%d" % s["layer"]
            check(phi("shell", s["p"]) < 0, "interior point %s not inside the shell" % s["p"])
            check(phi(own, s["p"]) < 0, "interior point %s not inside %s" % (s["p"], own))
            for k in range(1, samples["layers"] + 1):
                if k != s["layer"]:
                    check(phi("layer_%d" % k, s["p"]) > 0, "point %s of %s inside layer_%d" % (s["p"], own, k))
        for s in samples["exterior"]:
            check(phi(s["grid"], s["p"]) > 0, "exterior point %s not outside %s" % (s["p"], s["grid"]))

    print("level sets at offset %s: %d grids, %d interior, %d boundary, %d exterior samples; worst |phi| on the boundary "
          "%.3f voxels (subdivisions %s, chord error %.2e)" %
          (offset, len(grids), len(samples["interior"]), len(samples["boundary"]), len(samples["exterior"]), worstBoundary,
           samples["subdivisions"], samples["chord_error"]))
    return failures


def main():
    helper = sys.argv[1]
    failures = []
    for offset in ([], [100000.0, -200000.0, 30000.0]):
        failures += checkRun(helper, offset)
    if failures:
        print("\n".join(failures[:20]))
        raise SystemExit("%d failures" % len(failures))


if __name__ == "__main__":
    main()
