#!/usr/bin/python3
"""Mean curvature of CAS end to end (issue 17; paper §2.3, Lemma 3 and Definition 4): cas.json's
per-vertex `mean_curvature`, the point data `mean_curvature` of cas_nodes.vtu (read with python3-vtk9)
and the line of `dupin info`, against analytic values computed here:
- a cyclidic CAS on a net sampled from a sphere of radius R (`dupin generate sphere`): every node
  has H n_v = (c - v) / R^2 (H = -1/R with dupin's outward normals), to 1e-9 relative;
- one on a torus net: H n_v = H_torus N_in, H_torus = (R + 2r cos v) / (2r (R + r cos v)) with N_in
  toward the tube's centre line;
- a hexagonal CAS fitted by `dupin fit --type hex` to a spherical cap: the stored values equal
  Lemma 3 recomputed here from the file's vertices, normals and edges, are null exactly where a node
  has fewer than three arcs, and average -1/R toward the outside within 5% (the fit's arcs are
  only near the sphere: s_prox).
Usage: test_mean_curvature.py DUPIN_EXECUTABLE"""
import json
import math
import os
import re
import shutil
import sys
import tempfile
import unittest

from command import run_command
from geometry_oracles import dot, norm, sub

DUPIN = None


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=300)


def scale(a, s):
    return [x * s for x in a]


def read_nodes_vtu(path):
    """Points and the point array `mean_curvature` of a cas_nodes.vtu, by VTK's own reader."""
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader  # the module alone: `import vtk` loads all
    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(path)
    reader.Update()
    grid = reader.GetOutput()
    array = grid.GetPointData().GetArray("mean_curvature")
    if array is None:
        raise AssertionError(f"{path}: no point data 'mean_curvature'")
    points = [grid.GetPoint(i) for i in range(grid.GetNumberOfPoints())]
    return points, [array.GetValue(i) for i in range(array.GetNumberOfTuples())]


def info_summary(path):
    """min, max, mean of the `dupin info` mean curvature line."""
    out = run("info", path).stdout
    m = re.search(r"mean curvature H .*: min (\S+), max (\S+), mean (\S+) over (\d+) nodes", out)
    if not m:
        raise AssertionError(f"dupin info {path}: no mean curvature line in\n{out}")
    return float(m.group(1)), float(m.group(2)), float(m.group(3)), int(m.group(4))


class CyclidicCas(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_mc_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def build(self, name, *generate):
        net, out = os.path.join(self.tmp, name + ".obj"), os.path.join(self.tmp, name)
        run("generate", *generate, "-o", net)
        self.cas_stdout = run("cas", net, "-o", out).stdout
        with open(os.path.join(out, "cas.json")) as f:
            doc = json.load(f)
        return doc, os.path.join(out, "cas.json"), os.path.join(out, "cas_nodes.vtu")

    def check_vector(self, doc, expected):
        h = doc["mean_curvature"]
        self.assertEqual(len(h), len(doc["vertices"]))
        for v, (p, frame) in enumerate(zip(doc["vertices"], doc["frames"])):
            self.assertIsNotNone(h[v], f"vertex {v}")
            want = expected(p)
            err = norm(sub(scale(frame[2], h[v]), want)) / norm(want)
            self.assertLessEqual(err, 1e-9, f"vertex {v}: H {h[v]}, expected vector {want}")

    def test_sphere(self):
        r = 4.0
        doc, path, nodes = self.build("sphere", "sphere", "--radius", r, "--rows", 5, "--cols", 7)
        self.check_vector(doc, lambda p: scale(p, -1 / r ** 2))
        for v, h in enumerate(doc["mean_curvature"]):  # outward normals: H = -1/R
            self.assertAlmostEqual(h, -1 / r, delta=1e-9 / r, msg=f"vertex {v}")
        points, values = read_nodes_vtu(nodes)
        self.assertEqual(len(values), len(doc["vertices"]))
        for p, h in zip(points, values):
            self.assertAlmostEqual(norm(p), r, delta=1e-9 * r)
            self.assertAlmostEqual(h, -1 / r, delta=1e-9 / r)
        lo, hi, mean, count = info_summary(path)
        self.assertEqual(count, len(doc["vertices"]))
        for x in (lo, hi, mean):
            self.assertAlmostEqual(x, -1 / r, delta=1e-5 / r)  # printed with 6 digits
        # dupin cas's own summary shows the range too (3 significant digits), and the patches'
        # orthogonality at rounding level
        m = re.search(r"mean curvature H\s+(\S+) \.\. (\S+)\s+mean (\S+) over (\d+) nodes", self.cas_stdout)
        self.assertIsNotNone(m, self.cas_stdout)
        for x in m.groups()[:3]:
            self.assertAlmostEqual(float(x), -1 / r, delta=1e-3 / r)
        self.assertEqual(int(m.group(4)), len(doc["vertices"]))
        m = re.search(r"patches: orthogonality\s+(\S+)", self.cas_stdout)
        self.assertIsNotNone(m, self.cas_stdout)
        self.assertLess(float(m.group(1)), 1e-9)

    def test_torus(self):
        big, small = 10.0, 4.0
        doc, path, nodes = self.build("torus", "torus", "--rows", 6, "--cols", 8)

        def expected(p):
            rho = math.hypot(p[0], p[1])
            cos_v = (rho - big) / small
            h = (big + 2 * small * cos_v) / (2 * small * (big + small * cos_v))
            tube_centre = [big * p[0] / rho, big * p[1] / rho, 0.0]
            return scale(sub(tube_centre, p), h / small)

        self.check_vector(doc, expected)
        _, values = read_nodes_vtu(nodes)
        for a, b in zip(values, doc["mean_curvature"]):
            self.assertAlmostEqual(a, b, delta=1e-12)


class HexCas(unittest.TestCase):
    R = 2.0

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_mc_hex_")
        cap = os.path.join(cls.tmp, "cap.obj")
        run("surface", "ellipsoid-cap", "--axes", f"{cls.R},{cls.R},{cls.R}", "--resolution", 20, "-o", cap)
        cls.out = os.path.join(cls.tmp, "hex")
        run("fit", cap, "--type", "hex", "--count", 200, "-o", cls.out, "--no-png")
        with open(os.path.join(cls.out, "cas.json")) as f:
            cls.doc = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def lemma3(self):
        """Per node: Lemma 3, (1/3) sum of 2 <(w - v) / |w - v|^2, n_v> over its arcs if it has three
        arcs whose tangent lines are 60 deg apart (within 0.5 deg; normal curvature does not change
        when a direction is reversed, so Lemma 2 needs the lines, not the directions, to be regular:
        arcs at 120 deg, or a boundary node's arcs at 0, 60 and 120 deg); "undefined" for nodes with
        fewer arcs or with three whose lines are more than 2 deg off (Lemma 2 does not apply); None
        (not judged) in between."""
        doc = self.doc
        arcs = [[] for _ in doc["vertices"]]  # (other end, tangent at this node)
        for e in doc["edges"]:
            arcs[e["v"]].append((e["w"], e["a_vw"]))
            arcs[e["w"]].append((e["v"], e["a_wv"]))
        out = []
        for v, (p, n) in enumerate(zip(doc["vertices"], doc["normals"])):
            if len(arcs[v]) < 3:
                out.append("undefined")
                continue
            if len(arcs[v]) > 3:
                out.append(None)
                continue
            lines = [math.degrees(math.acos(min(1, abs(dot(arcs[v][i][1], arcs[v][j][1])))))
                     for i, j in ((0, 1), (1, 2), (0, 2))]
            off = max(abs(a - 60) for a in lines)
            if off > 2:
                out.append("undefined")
            elif off > 0.5:
                out.append(None)
            else:
                d = [sub(doc["vertices"][w], p) for w, _ in arcs[v]]
                out.append(sum(2 * dot(x, n) / dot(x, x) for x in d) / 3)
        return out

    def test_stored_values_are_lemma_3(self):
        stored, mine = self.doc["mean_curvature"], self.lemma3()
        self.assertEqual(len(stored), len(self.doc["vertices"]))
        for v, (a, b) in enumerate(zip(stored, mine)):
            if b == "undefined":
                self.assertIsNone(a, f"vertex {v}: the mean curvature is not determined there")
            elif b is not None:
                self.assertIsNotNone(a, f"vertex {v}")
                self.assertAlmostEqual(a, b, delta=1e-6 / self.R, msg=f"vertex {v}")
        judged = sum(isinstance(b, float) for b in mine)
        print(f"{judged} nodes judged by Lemma 3, {mine.count('undefined')} undefined, {mine.count(None)} not judged")
        self.assertGreater(judged, len(stored) / 2)

    def test_close_to_the_sphere(self):
        # Sign from the side the normal points to (the cap is centred at the origin).
        signed = [h * (1 if dot(n, p) > 0 else -1)
                  for h, n, p in zip(self.doc["mean_curvature"], self.doc["normals"], self.doc["vertices"])
                  if h is not None]
        mean = sum(signed) / len(signed)
        print(f"hex CAS on a sphere cap of radius {self.R}: {len(signed)} nodes, H toward the outside "
              f"{min(signed):.4f} .. {max(signed):.4f}, mean {mean:.4f} (exact {-1 / self.R})")
        self.assertAlmostEqual(mean, -1 / self.R, delta=0.05 / self.R)

    def test_vtk_and_info_agree_with_the_file(self):
        _, values = read_nodes_vtu(os.path.join(self.out, "cas_nodes.vtu"))
        stored = self.doc["mean_curvature"]
        self.assertEqual(len(values), len(stored))
        for a, b in zip(values, stored):
            if b is None:
                self.assertTrue(math.isnan(a))
            else:
                self.assertAlmostEqual(a, b, delta=1e-12)
        defined = [x for x in stored if x is not None]
        lo, hi, mean, count = info_summary(os.path.join(self.out, "cas.json"))
        self.assertEqual(count, len(defined))
        self.assertAlmostEqual(lo, min(defined), delta=1e-5 * abs(min(defined)))
        self.assertAlmostEqual(hi, max(defined), delta=1e-5 * abs(max(defined)))
        self.assertAlmostEqual(mean, sum(defined) / count, delta=1e-5 * abs(sum(defined) / count))


if __name__ == "__main__":
    DUPIN = sys.argv.pop(1)
    unittest.main(verbosity=2)
