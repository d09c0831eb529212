#!/usr/bin/python3
"""End to end from a reference surface (issue 5): dupin surface -> network -> circularize -> cas,
and dupin shell on a design whose base is a surface. Judged with this file's own geometry (the
exact principal directions of the hyperbolic paraboloid z = (x²/a² − y²/b²)/2) and readers.
Usage: test_network.py DUPIN_EXECUTABLE DATA_DIR"""
import json
import math
import os
import shutil
import sys
import tempfile
import unittest

from command import run_command
from geometry_oracles import vtk_cell_jacobians

DUPIN = None
DATA = None
A, B = 1.2, 1.6  # the saddle of `dupin surface saddle --axes 1.2,1.6`


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=300)


def read_obj(path):
    vertices, faces = [], []
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "v":
                vertices.append([float(x) for x in t[1:4]])
            elif t[0] == "f":
                faces.append([int(x.split("/")[0]) - 1 for x in t[1:]])
    return vertices, faces


def saddle_height(x, y):
    return (x * x / (A * A) - y * y / (B * B)) / 2


def saddle_distance(p):
    """Distance from p to the graph, to first order: |z − f(x, y)| / sqrt(1 + |∇f|²)."""
    fx, fy = p[0] / (A * A), -p[1] / (B * B)
    return abs(p[2] - saddle_height(p[0], p[1])) / math.sqrt(1 + fx * fx + fy * fy)


def saddle_principal_directions(x, y):
    """The two principal directions at (x, y, f(x, y)) as 3D unit vectors: eigenvectors of the
    shape operator I⁻¹ II of the graph (f_xy = 0)."""
    fx, fy = x / (A * A), -y / (B * B)
    fxx, fyy = 1 / (A * A), -1 / (B * B)
    w = math.sqrt(1 + fx * fx + fy * fy)
    e, f, g = 1 + fx * fx, fx * fy, 1 + fy * fy
    l, m, n = fxx / w, 0.0, fyy / w
    det = e * g - f * f
    # S = I⁻¹ II
    s11, s12 = (g * l - f * m) / det, (g * m - f * n) / det
    s21, s22 = (e * m - f * l) / det, (e * n - f * m) / det
    tr, dt = s11 + s22, s11 * s22 - s12 * s21
    disc = math.sqrt(max(tr * tr / 4 - dt, 0))
    out = []
    for k in (tr / 2 + disc, tr / 2 - disc):
        # (S − k) (du, dv) = 0
        if abs(s12) > abs(s21) or abs(s12) > 1e-14:
            du, dv = s12, k - s11
        elif abs(s21) > 1e-14:
            du, dv = k - s22, s21
        else:
            du, dv = (1.0, 0.0) if abs(k - s11) < abs(k - s22) else (0.0, 1.0)
        t = [du, dv, fx * du + fy * dv]
        nt = math.sqrt(sum(c * c for c in t))
        out.append([c / nt for c in t])
    return out


def angle_to(u, d):
    nu = math.sqrt(sum(c * c for c in u))
    c = abs(sum(a * b for a, b in zip(u, d))) / nu
    return math.degrees(math.acos(min(1.0, c)))


class NetworkFromSurface(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_network_")
        cls.surface = os.path.join(cls.tmp, "saddle.obj")
        run("surface", "saddle", "--axes", f"{A},{B}", "--radius", 1, "--resolution", 40, "-o", cls.surface)
        cls.network = os.path.join(cls.tmp, "network.obj")
        cls.result = run("network", cls.surface, "--rows", 14, "--cols", 14, "-o", cls.network)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_network_edges_follow_the_exact_principal_directions(self):
        vertices, faces = read_obj(self.network)
        self.assertGreater(len(faces), 60)
        self.assertTrue(all(len(f) == 4 for f in faces))
        worst, total, count = 0.0, 0.0, 0
        # Vertices moved onto the rim x² + y² = 1 (the cells cut by the boundary, issue 14): their
        # edges follow the rim, not a curvature line.
        rim = [abs(math.hypot(p[0], p[1]) - 1) < 2e-3 for p in vertices]
        self.assertGreater(sum(rim), 10)
        faces = [f for f in faces if not any(rim[i] for i in f)]
        for face in faces:
            for k in range(4):
                p, q = vertices[face[k]], vertices[face[(k + 1) % 4]]
                mid = [(a + b) / 2 for a, b in zip(p, q)]
                d1, d2 = saddle_principal_directions(mid[0], mid[1])
                chord = [b - a for a, b in zip(p, q)]
                # Edges alternate between the two families around a quad: k even one, k odd the other.
                err = min(angle_to(chord, d1), angle_to(chord, d2))
                worst, total, count = max(worst, err), total + err, count + 1
        print(f"[ measure  ] saddle network: {len(faces)} quads, angle to the exact principal directions "
              f"mean {total / count:.3f} deg, max {worst:.3f} deg")
        self.assertLess(total / count, 0.5)
        self.assertLess(worst, 3.0)
        # Around each quad the families alternate: consecutive edges are nearly orthogonal.
        for face in faces:
            e = [[vertices[face[(k + 1) % 4]][i] - vertices[face[k]][i] for i in range(3)] for k in range(4)]
            c = abs(sum(a * b for a, b in zip(e[0], e[1]))) / (math.dist(e[0], [0, 0, 0]) * math.dist(e[1], [0, 0, 0]))
            self.assertLess(c, 0.1)
        for p in vertices:
            self.assertLess(saddle_distance(p), 1e-3)

    def test_printed_coverage_is_the_area_fraction_under_the_quads(self):
        # Issues 12 and 14: "covered" is the area of the surface under the quads over its area, the
        # grid cells cut by the rim included. Judged by integrating the area element of the exact
        # saddle (a graph over the unit disk) on a polar grid, counting the points whose (x, y)
        # lies in the (x, y) shadow of a network quad.
        import re

        qv, qf = read_obj(self.network)

        def side(a, b, p):
            return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])

        def in_triangle(p, a, b, c):
            s = (side(a, b, p), side(b, c, p), side(c, a, p))
            return min(s) >= 0 or max(s) <= 0

        cell = 0.1
        buckets = {}
        for q in qf:
            xs = [qv[i][0] for i in q]
            ys = [qv[i][1] for i in q]
            for i in range(int(math.floor(min(xs) / cell)), int(math.floor(max(xs) / cell)) + 1):
                for j in range(int(math.floor(min(ys) / cell)), int(math.floor(max(ys) / cell)) + 1):
                    buckets.setdefault((i, j), []).append(q)
        total = covered = 0.0
        nr, nt = 100, 200
        for i in range(nr):
            r = (i + 0.5) / nr
            for j in range(nt):
                t = 2 * math.pi * (j + 0.5) / nt
                p = (r * math.cos(t), r * math.sin(t))
                fx, fy = p[0] / (A * A), -p[1] / (B * B)
                da = r * math.sqrt(1 + fx * fx + fy * fy)
                total += da
                for a, b, c, d in buckets.get((int(math.floor(p[0] / cell)), int(math.floor(p[1] / cell))), []):
                    pa, pb, pc, pd = qv[a], qv[b], qv[c], qv[d]
                    if (in_triangle(p, pa, pb, pc) or in_triangle(p, pa, pc, pd) or in_triangle(p, pa, pb, pd)
                            or in_triangle(p, pb, pc, pd)):
                        covered += da
                        break
        m = re.search(r"covered\s+([0-9.e+-]+) %", self.result.stdout)
        self.assertIsNotNone(m, self.result.stdout)
        printed = float(m.group(1))
        expected = 100 * covered / total
        print(f"[ measure  ] saddle network covers {expected:.1f} % of the area (printed {printed} %)")
        self.assertAlmostEqual(printed, expected, delta=1.5)
        # Up to the rim: the cut cells are kept (a staircase of whole cells covered about 80 %).
        self.assertGreater(printed, 85)
        self.assertLessEqual(printed, 100)
        self.assertNotIn("domain", self.result.stdout)

    def test_summary_names_umbilics_and_angle(self):
        self.assertIn("edge angle to the field", self.result.stdout)
        self.assertIn("umbilic vertices", self.result.stdout)

    def test_circularize_then_cas_stays_near_the_surface(self):
        circular = os.path.join(self.tmp, "circular.obj")
        run("circularize", self.network, "--reference", self.surface, "-o", circular)
        out = os.path.join(self.tmp, "cas")
        run("cas", circular, "-o", out)
        with open(os.path.join(out, "cas.json")) as f:
            doc = json.load(f)
        vertices = doc["vertices"]
        xs = [p[i] for p in vertices for i in range(3)]
        surface_vertices, _ = read_obj(self.surface)
        lo = [min(p[i] for p in surface_vertices) for i in range(3)]
        hi = [max(p[i] for p in surface_vertices) for i in range(3)]
        diagonal = math.dist(lo, hi)
        self.assertTrue(all(math.isfinite(x) for x in xs))
        worst = max(saddle_distance(p) for p in vertices)
        print(f"[ measure  ] saddle CAS: {len(vertices)} vertices within {worst / diagonal:.2e} of the diagonal")
        self.assertLess(worst / diagonal, 0.01)
        self.assertLessEqual(doc["metrics"]["max_face_circularity"], 1e-9)

    def test_non_disk_surface_is_refused_naming_the_file(self):
        # A closed ring (the sides of a cylinder): two boundary loops.
        ring = os.path.join(self.tmp, "ring.obj")
        with open(ring, "w") as f:
            n = 12
            for k in range(n):
                a = 2 * math.pi * k / n
                f.write(f"v {math.cos(a)} {math.sin(a)} 0\nv {math.cos(a)} {math.sin(a)} 1\n")
            for k in range(n):
                a, b, c, d = 2 * k + 1, 2 * ((k + 1) % n) + 1, 2 * ((k + 1) % n) + 2, 2 * k + 2
                f.write(f"f {a} {b} {c}\nf {a} {c} {d}\n")
        out = os.path.join(self.tmp, "ring_net.obj")
        p = run("network", ring, "--rows", 4, "--cols", 4, "-o", out, expect=2)
        self.assertIn("ring.obj", p.stderr)
        self.assertIn("disk-like", p.stderr)
        self.assertFalse(os.path.exists(out))

    def test_spacing_and_rows_are_exclusive_and_one_is_required(self):
        out = os.path.join(self.tmp, "x.obj")
        run("network", self.surface, "--spacing", 0.1, "--rows", 3, "--cols", 3, "-o", out, expect=2)
        run("network", self.surface, "-o", out, expect=2)
        p = run("network", self.surface, "--spacing", 50, "-o", out, expect=2)
        self.assertIn("empty", p.stderr)
        self.assertFalse(os.path.exists(out))


class ShellFromSurface(unittest.TestCase):
    def test_design_with_a_surface_base_runs_the_cyclidic_fit_and_volume(self):
        tmp = tempfile.mkdtemp(prefix="dupin_shell_surface_")
        try:
            out = os.path.join(tmp, "out")
            # The bundled hypar goes through the cyclidic fit and passes the CAS quality gate at its
            # default limits (issue 14: the old network -> circularize route turned its arcs by 78 deg
            # and was refused); a copy with an absolute surface path is run here.
            bundled = os.path.join(DATA, "designs", "hypar.json")
            with open(bundled) as f:
                relaxed = json.load(f)
            relaxed["base"]["surface"] = os.path.abspath(os.path.join(DATA, "surfaces", "hypar.obj"))
            design = os.path.join(tmp, "hypar_copy.json")
            with open(design, "w") as f:
                json.dump(relaxed, f)
            p = run("shell", design, "-o", out, "--no-vdb", "--no-png")
            self.assertIn("cyclidic fit to", p.stdout)
            for name in ("network.obj", "circular.obj", "cas.json", "volume.json", "cells.vtu"):
                self.assertTrue(os.path.exists(os.path.join(out, name)), name)
            with open(os.path.join(out, "volume.json")) as f:
                vol = json.load(f)
            self.assertLessEqual(vol["metrics"]["max_face_circularity"], 1e-9)
            surface_vertices, _ = read_obj(os.path.join(DATA, "surfaces", "hypar.obj"))
            lo = [min(p[i] for p in surface_vertices) for i in range(3)]
            hi = [max(p[i] for p in surface_vertices) for i in range(3)]
            diagonal = math.dist(lo, hi)
            circular, faces = read_obj(os.path.join(out, "circular.obj"))
            # data/surfaces/hypar.obj is `dupin surface saddle --axes 5,7 --radius 10`.
            fx = lambda p: abs(p[2] - (p[0] ** 2 / 25 - p[1] ** 2 / 49) / 2)
            self.assertLess(max(fx(p) for p in circular) / diagonal, 0.01)
            # No written cell folds inside, by VTK's own evaluation of the cells (issue 13).
            dets = vtk_cell_jacobians(vol["cells"], n=2)
            worst = min(min(d) / max(d) for d in dets)
            print(f"[ measure  ] hypar shell: {len(dets)} cells, min Jacobian / max Jacobian per cell {worst:.3f}")
            self.assertGreater(worst, 0.0)
            # A finer network of the same surface: its CAS folded (exit 3) while circularize sheared
            # the corners to 56-124 deg (issue 14); with the corners kept, no cell folds.
            with open(design) as f:
                fine = json.load(f)
            fine["base"]["spacing"] = 1.2
            fine["base"]["surface"] = os.path.abspath(os.path.join(DATA, "surfaces", "hypar.obj"))
            fine_design = os.path.join(tmp, "fine.json")
            with open(fine_design, "w") as f:
                json.dump(fine, f)
            run("shell", fine_design, "-o", os.path.join(tmp, "fine_out"), "--no-vdb", "--no-png")
            with open(os.path.join(tmp, "fine_out", "volume.json")) as f:
                fine_vol = json.load(f)
            fine_dets = vtk_cell_jacobians(fine_vol["cells"], n=2)
            fine_worst = min(min(d) / max(d) for d in fine_dets)
            print(f"[ measure  ] fine hypar shell: {len(fine_dets)} cells, min Jacobian / max Jacobian {fine_worst:.3f}")
            self.assertGreater(fine_worst, 0.0)
            # Bad surface bases name the key.
            bad = os.path.join(tmp, "bad.json")
            with open(design) as f:
                doc = json.load(f)
            doc["base"] = {"surface": os.path.join(DATA, "surfaces", "hypar.obj")}
            with open(bad, "w") as f:
                json.dump(doc, f)
            p = run("shell", bad, "-o", os.path.join(tmp, "bad_out"), expect=2)
            self.assertIn("bad.json", p.stderr)
            self.assertIn("spacing", p.stderr)
            self.assertFalse(os.path.exists(os.path.join(tmp, "bad_out", "volume.json")))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    DUPIN, DATA = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0]], verbosity=2)
