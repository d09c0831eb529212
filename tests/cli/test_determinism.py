#!/usr/bin/python3
"""Determinism (issue 7, docs/determinism.md): the same job twice writes byte-identical files (every
output, the picture and the OpenVDB file included), and the thread count does not change them:
--threads 1 and --threads 2 give the same bytes, so the measured bound on every number is 0.
Usage: test_determinism.py DUPIN_EXECUTABLE DATA_DIR XVFB_RUN"""
import json
import os
import random
import shutil
import subprocess
import sys
import tempfile
import unittest

from command import xvfb_prefix

DUPIN = None
DATA = None
XVFB_RUN = None

# The bound measured on the numbers of cas.json, volume.json and circularized meshes between 1 and 2
# threads (and between two runs): none differs at all.
NUMERIC_BOUND = 0.0


def run(*args, display=False):
    cmd = [DUPIN, "--quiet", *map(str, args)]
    if display:
        cmd = [*xvfb_prefix(XVFB_RUN), *cmd]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)}: exit {p.returncode}\nstderr: {p.stderr}")
    return p


def contents(folder):
    """Every file below `folder` by relative path, with its bytes."""
    found = {}
    for root, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                found[os.path.relpath(path, folder)] = f.read()
    return found


def numbers(doc, path="", out=None):
    """The numbers of a JSON document by path (lists flattened in order)."""
    out = {} if out is None else out
    if isinstance(doc, dict):
        for key, value in doc.items():
            numbers(value, f"{path}.{key}", out)
    elif isinstance(doc, list):
        for i, value in enumerate(doc):
            numbers(value, f"{path}[{i}]", out)
    elif isinstance(doc, (int, float)) and not isinstance(doc, bool):
        out[path] = float(doc)
    return out


def obj_numbers(text):
    vertices = [line.split()[1:] for line in text.splitlines() if line.startswith("v ")]
    return {f"v{i}.{k}": float(x) for i, xyz in enumerate(vertices) for k, x in enumerate(xyz)}


class Determinism(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_det_")
        # Like the demo (every output the demo writes, plus tets), on a closed ring: not a grid, so
        # the variable layers take the multi-threaded constrained solve.
        cls.design = os.path.join(cls.tmp, "ring.json")
        with open(cls.design, "w") as f:
            json.dump({"name": "determinism", "base": {"generate": {"kind": "hyperboloid", "rows": 2, "cols": 8,
                                                                    "closed": True}},
                       "layers": [{"thickness": "0.4 + 0.002*h"}, {"min": 0.3, "max": 0.5}, {"thickness": 0.2}],
                       "outputs": {"cas": True, "vtk": {"subdivide": 2}, "vdb": {"voxel": 0.3}, "tets": True,
                                   "png": {"size": [320, 240]}}}, f)
        cls.outputs = {}
        for name, threads in (("first", []), ("again", []), ("one", ["--threads", 1]), ("two", ["--threads", 2])):
            out = os.path.join(cls.tmp, name)
            run(*threads, "shell", cls.design, "-o", out, display=True)
            cls.outputs[name] = contents(out)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def assertSameFiles(self, a, b):
        self.assertEqual(sorted(a), sorted(b))
        for name in a:
            self.assertEqual(a[name], b[name], f"{name} differs")

    def assertSameNumbers(self, a, b):
        """Same keys, and no number differs by more than NUMERIC_BOUND (relative to its size)."""
        self.assertEqual(sorted(a), sorted(b))
        worst = max((abs(a[k] - b[k]) / max(1.0, abs(a[k])) for k in a), default=0.0)
        self.assertLessEqual(worst, NUMERIC_BOUND)

    def test_the_same_job_twice_writes_identical_files(self):
        files = self.outputs["first"]
        for name in ("cas.json", "volume.json", "cells.vtu", "cells_linear.vtu", "layers.vtm", "shell.vdb",
                     "tets.vtu", "shell.png", "cas_patches.vtu"):
            self.assertIn(name, files)
        self.assertGreater(len([n for n in files if n.startswith("layers" + os.sep)]), 3)
        self.assertSameFiles(files, self.outputs["again"])

    def test_one_and_two_threads_write_identical_files(self):
        one, two = self.outputs["one"], self.outputs["two"]
        for name in ("cas.json", "volume.json"):
            self.assertSameNumbers(numbers(json.loads(one[name])), numbers(json.loads(two[name])))
        self.assertSameFiles(one, two)

    def test_surface_pipeline_does_not_depend_on_the_thread_count(self):
        # Reference surface -> curvature-line network -> circularize (Ceres) -> layers.
        # The bundled hypar's network -> circularize route gives wavy arcs (78 deg turning) and
        # patches 1.8% of the diagonal off the surface, which the CAS quality gate refuses (issue
        # 14); relaxed here explicitly, as this test is about threads, not quality.
        with open(os.path.join(DATA, "designs", "hypar.json")) as f:
            doc = json.load(f)
        doc["base"]["surface"] = os.path.abspath(os.path.join(DATA, "surfaces", "hypar.obj"))
        doc["cas"].update({"max_turning_deg": 80, "max_patch_distance": 0.02})
        design = os.path.join(self.tmp, "hypar_relaxed.json")
        with open(design, "w") as f:
            json.dump(doc, f)
        outs = []
        for threads in (1, 2):
            out = os.path.join(self.tmp, f"hypar{threads}")
            run("--threads", threads, "shell", design, "-o", out, "--no-png", "--voxel", "0.3")
            outs.append(contents(out))
        for name in ("cas.json", "volume.json"):
            self.assertSameNumbers(numbers(json.loads(outs[0][name])), numbers(json.loads(outs[1][name])))
        self.assertSameFiles(*outs)

    def test_circularize_does_not_depend_on_the_thread_count(self):
        dome = os.path.join(self.tmp, "dome.obj")
        run("generate", "dome", "--rows", 10, "--cols", 14, "-o", dome)
        rng = random.Random(3)
        noisy = os.path.join(self.tmp, "noisy.obj")
        with open(dome) as f, open(noisy, "w") as g:
            for line in f:
                if line.startswith("v "):
                    line = "v " + " ".join(repr(float(x) + rng.gauss(0, 0.05)) for x in line.split()[1:]) + "\n"
                g.write(line)
        results = []
        for threads in (1, 2):
            out = os.path.join(self.tmp, f"circular{threads}.obj")
            run("--threads", threads, "circularize", noisy, "--reference", dome, "-o", out)
            with open(out) as f:
                results.append(f.read())
        self.assertSameNumbers(obj_numbers(results[0]), obj_numbers(results[1]))
        self.assertEqual(results[0], results[1])
        self.assertNotEqual(obj_numbers(results[0]), obj_numbers(open(noisy).read()))  # it did move the net


if __name__ == "__main__":
    DUPIN, DATA, XVFB_RUN = sys.argv[1], sys.argv[2], sys.argv[3]
    unittest.main(argv=[sys.argv[0], "-v"])
