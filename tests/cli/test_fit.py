#!/usr/bin/python3
"""dupin fit end to end (issue 6): a general CAS on an analytic surface written by `dupin surface`,
read back from cas.json and checked with this file's own circle geometry: every arc rebuilt from
(v, w, a_vw) passes through w and arrives there with the stored tangent a_wv; the arcs at a node
share its tangent plane; the Figure 23 row is printed and stored.
Usage: test_fit.py DUPIN_EXECUTABLE"""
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


def scale(a, s):
    return [x * s for x in a]


def arc_end(v, w, a):
    """The circle through v tangent to a that passes through w: its centre, radius, and the unit
    tangent at w pointing back along the arc (None for a straight segment)."""
    c = sub(w, v)
    m = cross(a, c)
    if norm(m) < 1e-14 * norm(c):
        return None
    # |c| sin(angle of a and c) = |a x c| / |a|, and the inward normal from m x a: with c - (c.a) a
    # instead, a tangent 1e-16 off unit length moves the radius of a nearly straight arc by
    # 2e-16 / angle^2 (5e-7 at an angle of 5e-5 rad).
    inward = cross(m, a)
    inward = scale(inward, 1 / norm(inward))
    r = dot(c, c) * norm(a) / (2 * norm(m))
    centre = [v[i] + r * inward[i] for i in range(3)]
    m = scale(m, 1 / norm(m))
    # Orientation: at v the tangent m × (v − centre) / r must be a.
    sign = 1 if dot(scale(cross(m, sub(v, centre)), 1 / r), a) > 0 else -1
    forward = scale(cross(m, sub(w, centre)), sign / r)
    return centre, r, scale(forward, -1)


class FitEndToEnd(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_fit_")
        cls.surface = os.path.join(cls.tmp, "saddle.obj")
        run("surface", "saddle", "--axes", "1.2,1.6", "--radius", 1, "--resolution", 30, "-o", cls.surface)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def check(self, kind, extra=(), source=("--count", 300), name=None):
        out = os.path.join(self.tmp, name or kind)
        p = run("fit", self.surface, "--type", kind, *source, *extra, "-o", out, "--no-png")
        self.assertIn("s_prox", p.stdout)
        with open(os.path.join(out, "cas.json")) as f:
            doc = json.load(f)
        with open(os.path.join(out, "figure23.json")) as f:
            row = json.load(f)
        self.assertEqual(doc["kind"], "general")
        self.assertEqual(doc["type"], kind)
        self.assertEqual(row["V"], len(doc["vertices"]))
        vertices, normals = doc["vertices"], doc["normals"]
        lo = [min(p[i] for p in vertices) for i in range(3)]
        hi = [max(p[i] for p in vertices) for i in range(3)]
        diagonal = math.dist(lo, hi)
        worst_end, worst_plane = 0.0, 0.0
        for e in doc["edges"]:
            v, w = vertices[e["v"]], vertices[e["w"]]
            a, b = e["a_vw"], e["a_wv"]
            self.assertAlmostEqual(norm(a), 1, delta=1e-12)
            end = arc_end(v, w, a)
            if end is None:
                expected = scale(sub(v, w), 1 / norm(sub(v, w)))
            else:
                centre, r, expected = end
                self.assertAlmostEqual(math.dist(w, centre), abs(r), delta=1e-9 * diagonal)
                if e["radius"] is not None:  # curvatures agree (radii of near-straight arcs are ill-conditioned)
                    self.assertAlmostEqual(1 / e["radius"], 1 / abs(r), delta=1e-8 / diagonal)
            worst_end = max(worst_end, norm(sub(expected, b)))
            for node, t in ((e["v"], a), (e["w"], b)):
                worst_plane = max(worst_plane, abs(90 - math.degrees(math.acos(max(-1, min(1, dot(normals[node], t)))))))
        print(f"[ measure  ] {kind}: |V| {row['V']}, rebuilt arcs end within {worst_end:.2g} of a_wv, "
              f"tangent planes within {worst_plane:.2g} deg; row {row}")
        self.assertLessEqual(worst_end, 1e-6 if kind != "tri" else 2e-3)
        self.assertLessEqual(worst_plane, 1e-4 if kind != "tri" else 0.16)
        self.assertLessEqual(row["s_prox"], 0.01)
        self.assertTrue(os.path.exists(os.path.join(out, "cas_arcs.vtu")))
        self.assertTrue(os.path.exists(os.path.join(out, "cas_nodes.vtu")))
        return doc

    def test_quad(self):
        self.check("quad")

    def test_quad_60_degrees(self):
        doc = self.check("quad", ("--angle", 60))
        self.assertEqual(doc["angle_deg"], 60)

    def test_quad_arap(self):
        # As rigid as possible instead of conformal: still a valid CAS on the surface.
        p = run("-v", "fit", self.surface, "--type", "quad", "--count", 300, "--parameterization", "arap",
                "-o", os.path.join(self.tmp, "quad_arap_log"), "--no-png")
        self.assertIn("arap parameterization", p.stderr)
        self.check("quad", ("--parameterization", "arap"), name="quad_arap")

    def test_hex(self):
        doc = self.check("hex")
        self.assertIsNone(doc["metrics"]["s_delta_e"])

    def test_tri(self):
        self.check("tri")

    def test_hex_from_the_dual_of_a_triangle_mesh(self):
        coarse = os.path.join(self.tmp, "coarse.obj")
        run("surface", "saddle", "--axes", "1.2,1.6", "--radius", 1, "--resolution", 8, "-o", coarse)
        doc = self.check("hex", source=("--init", coarse, "--dual"), name="hex_dual")
        # The dual of the coarse triangle mesh: one vertex per triangle (all touch an interior vertex).
        with open(coarse) as f:
            triangles = sum(1 for line in f if line.startswith("f "))
        self.assertEqual(len(doc["vertices"]), triangles)
        self.assertEqual(doc["metrics"]["singular_vertices"], 0)

    def test_quad_from_a_curvature_network(self):
        quads = os.path.join(self.tmp, "network.obj")
        run("network", self.surface, "--rows", 12, "--cols", 12, "-o", quads)
        doc = self.check("quad", source=("--init", quads), name="quad_network")
        self.assertGreater(len(doc["vertices"]), 50)

    def test_quad_from_a_mesh_with_a_singular_vertex(self):
        # Five quad grids around the origin (a valence-5 vertex) on z = (x²/1.2² − y²/1.6²) / 2.
        n, sectors, radius = 5, 5, 0.8
        index, vertices, faces = {}, [], []

        def vertex(x, y):
            key = (round(x, 9), round(y, 9))
            if key not in index:
                index[key] = len(vertices)
                vertices.append((x, y, 0.5 * (x * x / 1.44 - y * y / 2.56)))
            return index[key] + 1

        for i in range(sectors):
            t0, t1 = 2 * math.pi * i / sectors, 2 * math.pi * (i + 1) / sectors
            p = (radius * math.cos(t0), radius * math.sin(t0))
            r = (radius * math.cos(t1), radius * math.sin(t1))
            q = (radius * math.cos((t0 + t1) / 2), radius * math.sin((t0 + t1) / 2))

            def at(si, ti):
                s_, t_ = si / n, ti / n
                return vertex(*[s_ * (1 - t_) * p[k] + s_ * t_ * q[k] + (1 - s_) * t_ * r[k] for k in range(2)])

            for si in range(n):
                for ti in range(n):
                    faces.append((at(si, ti), at(si + 1, ti), at(si + 1, ti + 1), at(si, ti + 1)))
        star = os.path.join(self.tmp, "star.obj")
        with open(star, "w") as f:
            f.writelines(f"v {x} {y} {z}\n" for x, y, z in vertices)
            f.writelines("f " + " ".join(map(str, face)) + "\n" for face in faces)
        doc = self.check("quad", source=("--init", star), name="quad_star")
        self.assertEqual(doc["metrics"]["singular_vertices"], 1)
        p = run("info", os.path.join(self.tmp, "quad_star", "cas.json"))
        self.assertIn("1 singular vertices", p.stdout)

    def test_bad_initial_meshes(self):
        out = os.path.join(self.tmp, "bad_init")
        coarse = os.path.join(self.tmp, "coarse_bad.obj")
        run("surface", "saddle", "--axes", "1.2,1.6", "--radius", 1, "--resolution", 6, "-o", coarse)
        # A triangle mesh is not a quad mesh.
        p = run("fit", self.surface, "--type", "quad", "--init", coarse, "-o", out, "--no-png", expect=2)
        self.assertIn("coarse_bad.obj", p.stderr)
        self.assertIn("not a quad mesh", p.stderr)
        # ... and a hex CAS wants its dual.
        p = run("fit", self.surface, "--type", "hex", "--init", coarse, "-o", out, "--no-png", expect=2)
        self.assertIn("--dual", p.stderr)
        # --dual needs --init; --init excludes --count.
        run("fit", self.surface, "--type", "hex", "--dual", "--count", 100, "-o", out, "--no-png", expect=2)
        run("fit", self.surface, "--type", "hex", "--init", coarse, "--count", 100, "-o", out, "--no-png", expect=2)
        run("fit", self.surface, "--type", "hex", "--init", coarse, "--dual", "--parameterization", "arap",
            "-o", out, "--no-png", expect=2)
        # A mesh lifted away from the surface (wrong units or the wrong surface).
        lifted = os.path.join(self.tmp, "lifted.obj")
        with open(coarse) as f, open(lifted, "w") as g:
            for line in f:
                if line.startswith("v "):
                    x, y, z = map(float, line.split()[1:4])
                    line = f"v {x} {y} {z + 1.0}\n"
                g.write(line)
        p = run("fit", self.surface, "--type", "hex", "--init", lifted, "--dual", "-o", out, "--no-png", expect=2)
        self.assertIn("lifted.obj", p.stderr)
        self.assertIn("from the surface", p.stderr)
        self.assertFalse(os.path.exists(out))

    def test_bad_input(self):
        out = os.path.join(self.tmp, "bad")
        p = run("fit", self.surface, "--type", "quad", "-o", out, "--no-png", expect=2)
        self.assertIn("--size, --count or --init", p.stderr)
        run("fit", self.surface, "--type", "pentagon", "--count", 100, "-o", out, "--no-png", expect=2)
        p = run("fit", self.surface, "--type", "quad", "--size", 100, "-o", out, "--no-png", expect=2)
        self.assertIn("saddle.obj", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "cas.json")))
        missing = os.path.join(self.tmp, "missing.obj")
        p = run("fit", missing, "--type", "hex", "--count", 100, "-o", out, "--no-png", expect=2)
        self.assertIn("missing.obj", p.stderr)


if __name__ == "__main__":
    DUPIN = sys.argv[1]
    unittest.main(argv=[sys.argv[0]], verbosity=2)
