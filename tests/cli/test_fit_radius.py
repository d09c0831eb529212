#!/usr/bin/python3
"""dupin fit --repeat-radius end to end (issue 17; paper section 3, Definition 6) on a catenoid patch
written by `dupin surface` (a surface of revolution: its parallels are curves of constant curvature).
Every arc's radius is computed here from cas.json (its end points and start tangent: the circle's
centre on the bisector plane of the chord, on the line through v perpendicular to a_vw) with this
file's own geometry; per group the spread must be <= 1e-6 relative, the groups' radii distinct; the
Figure 23 columns in figure23.json, the radius_group cell data of cas_arcs.vtu and the schedule
radii.csv must agree with cas.json. A spread above --max-radius-spread exits 3 and writes nothing.
Usage: test_fit_radius.py DUPIN_EXECUTABLE"""
import csv
import json
import math
import os
import shutil
import sys
import tempfile
import unittest

from command import run_command
from geometry_oracles import cross, dot, norm, sub

DUPIN = None


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=600)


def arc_radius(v, w, a):
    """Radius of the circle through v and w tangent to a at v, from its centre."""
    d = sub(w, v)
    t = [x / norm(a) for x in a]
    m = [d[i] - dot(d, t) * t[i] for i in range(3)]  # toward the centre
    if norm(m) < 1e-14 * norm(d):
        return math.inf
    m = [x / norm(m) for x in m]
    s = dot(d, d) / (2 * dot(d, m))
    centre = [v[i] + s * m[i] for i in range(3)]
    rv, rw = norm(sub(centre, v)), norm(sub(centre, w))
    assert abs(rv - rw) <= 1e-9 * rv, (rv, rw)
    return rv


def measure(doc):
    """Per group of cas.json: the arcs' radii by arc_radius()."""
    vertices, edges = doc["vertices"], doc["edges"]
    out = []
    for group in doc["radius_groups"]["groups"]:
        out.append([arc_radius(vertices[edges[e]["v"]], vertices[edges[e]["w"]], edges[e]["a_vw"])
                    for e in group["edges"]])
    return out


def spread(radii):
    mean = sum(radii) / len(radii)
    return (max(radii) - min(radii)) / mean


def distinct(values, tolerance=1e-6):
    values = sorted(values)
    return sum(1 for i, x in enumerate(values) if i == 0 or x - values[i - 1] > tolerance * x)


class FitRadius(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_fit_radius_")
        cls.surface = os.path.join(cls.tmp, "catenoid.obj")
        run("surface", "catenoid", "--z-range", "-0.6,0.6", "--angle", "120", "--resolution", "24", "-o", cls.surface)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp)

    def fit(self, name, *options, expect=0):
        out = os.path.join(self.tmp, name)
        p = run("fit", self.surface, "--type", "quad", "--count", "100", "--no-png", "-o", out, *options,
                expect=expect)
        return out, p

    def check_folder(self, out, mode, groups=None):
        with open(os.path.join(out, "cas.json")) as f:
            doc = json.load(f)
        with open(os.path.join(out, "figure23.json")) as f:
            row = json.load(f)
        section = doc["radius_groups"]
        self.assertEqual(section["mode"], mode)
        radii = measure(doc)
        worst = max(spread(r) for r in radii)
        means = [sum(r) / len(r) for r in radii]
        print(f"[ measure  ] {mode}: {len(radii)} groups, {distinct(means)} distinct radii "
              f"({min(means):.4g} to {max(means):.4g}), max spread {worst:.2g} (dupin: {row['max_radius_spread']:.2g})")
        self.assertLessEqual(worst, 1e-6)
        self.assertEqual(distinct(means), len(radii))
        if groups:
            self.assertEqual(len(radii), groups)
        # Every edge in at most one group; the groups cover one family.
        seen = [e for g in section["groups"] for e in g["edges"]]
        self.assertEqual(len(seen), len(set(seen)))
        self.assertEqual(sorted(seen), sorted(e for e, g in enumerate(section["family"]) if g == (0 if mode == "along" else 1)))
        # figure23.json's radius columns and the usual ones, within the quad goals.
        self.assertEqual(row["repeat_radius"], mode)
        self.assertEqual(row["radius_groups"], len(radii))
        self.assertEqual(row["distinct_radii"], len(radii))
        self.assertLessEqual(row["max_radius_spread"], 1e-6)
        self.assertAlmostEqual(row["max_radius_spread"], worst, delta=1e-9)
        self.assertLessEqual(row["s_pl_deg"], 1e-5)
        self.assertLessEqual(row["s_cons"], 1e-6)
        self.assertLessEqual(row["s_ang"], 7e-5)
        self.assertLessEqual(row["s_prox"], 0.01)
        # radii.csv: per group its radius and arcs, as cas.json says.
        with open(os.path.join(out, "radii.csv")) as f:
            rows = list(csv.DictReader(f))
        by_group = {}
        for r in rows:
            by_group.setdefault(int(r["group"]), []).append(r)
        self.assertEqual(sorted(by_group), list(range(len(radii))))
        for g, group in enumerate(section["groups"]):
            self.assertEqual([int(r["edge"]) for r in by_group[g]], group["edges"])
            for r in by_group[g]:
                e = doc["edges"][int(r["edge"])]
                self.assertEqual((int(r["v"]), int(r["w"])), (e["v"], e["w"]))
                self.assertAlmostEqual(float(r["radius"]), means[g], delta=1e-6 * means[g])
        # cas_arcs.vtu: the radius_group of each cell is its edge's group.
        import vtk
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(os.path.join(out, "cas_arcs.vtu"))
        reader.Update()
        data = reader.GetOutput().GetCellData()
        group_of = {e: g for g, group in enumerate(section["groups"]) for e in group["edges"]}
        cells = reader.GetOutput().GetNumberOfCells()
        self.assertGreaterEqual(cells, len(doc["edges"]))
        for c in range(cells):
            e = int(data.GetArray("edge").GetValue(c))
            self.assertEqual(data.GetArray("radius_group").GetValue(c), group_of.get(e, -1))
        return doc

    def test_along(self):
        out, p = self.fit("along", "--repeat-radius", "along")
        self.assertIn("distinct radii", p.stdout)
        self.check_folder(out, "along")

    def test_across_two_dies(self):
        out, _ = self.fit("across2", "--repeat-radius", "across", "--radius-groups", "2")
        self.check_folder(out, "across", groups=2)

    def test_spread_gate(self):
        out, p = self.fit("gate", "--repeat-radius", "along", "--max-radius-spread", "1e-13", "--max-rounds", "6",
                          expect=3)
        self.assertIn("--max-radius-spread", p.stderr)
        self.assertIn("group", p.stderr)
        self.assertFalse(os.path.exists(out))

    def test_bad_arguments(self):
        for options, named in ((["--repeat-radius", "sideways"], "--repeat-radius"),
                               (["--radius-groups", "3"], "--radius-groups"),
                               ):
            out, p = self.fit("bad", *options, expect=2)
            self.assertIn(named, p.stderr.strip().splitlines()[0])
            self.assertFalse(os.path.exists(out))
        out = os.path.join(self.tmp, "bad")
        for options, named in ((["--type", "hex", "--count", "100"], "--type quad"),
                               (["--type", "cyclidic", "--count", "100"], "--type quad"),
                               (["--type", "quad", "--init", self.surface], "not --init")):
            p = run("fit", self.surface, *options, "--no-png", "-o", out, "--repeat-radius", "along", expect=2)
            self.assertIn(named, p.stderr)
            self.assertFalse(os.path.exists(out))


if __name__ == "__main__":
    DUPIN = sys.argv.pop(1)
    unittest.main()
