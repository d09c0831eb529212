#!/usr/bin/python3
"""dupin strips end to end (issue 16, developable strip model), judged with this file's own geometry on
generated nets (a Dupin cyclide vault; a closed torus ring, whose crown gives planes and whose
equators give cylinders), both families:
- tangency: the normal of every cyclide patch of cas.json (its rational Bezier form differentiated
  here) along every edge of the family equals the normal of the cone / cylinder / plane that
  strips.json gives for that edge (computed here from apex, axis, half-angle) to 1e-9;
- G1: consecutive cones of a strip have equal normals at their node and at the ends of its ruling;
- seams: every seam conic of strips.json (evaluated here from its homogeneous control points) lies in
  a plane and on a conic (numpy least squares) to 1e-9 of the diagonal, and on the cones of both
  edges of its face (the two neighbouring strips meet in it);
- strips.vtu: read by VTK, one rational Bezier quadrilateral per clipped piece, every point VTK
  evaluates on its edge's cone to 1e-9 of the diagonal, two of its corners at the edge's ends;
- strips_flat.svg (xml.etree): the developed flow-line arcs (SVG arc commands) have the 3D arc lengths
  of cas.json, the developed rulings the 3D distance from the node to the seam's end, and the developed
  seams (polylines of uniform-parameter samples, Richardson-extrapolated here) the 3D lengths of their
  conics (integrated here with scipy) — all to 1e-9 relative;
- refusals: a missing file, garbage, a volume.json and a general CAS exit 2 naming the file, nothing
  written; a hand-edited vertex (faces no longer circular) exits 3 naming the strip / edge and the flag.
Usage: test_strips.py DUPIN_EXECUTABLE [CLASS] (CLASS: StripFiles, Refusals)"""
import json
import math
import os
import re
import shutil
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import numpy as np
from scipy.integrate import quad

from command import load_json as load
from command import run_command
from geometry_oracles import bbox_diagonal as diagonal

DUPIN = None
SVG = "{http://www.w3.org/2000/svg}"


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=120)




def bern(t):
    return np.array([(1 - t) ** 2, 2 * t * (1 - t), t * t]), np.array([-2 * (1 - t), 2 - 4 * t, 2 * t])


def patch_normal(patch, u, v):
    """Unit normal and point of a cas.json patch at (u, v): quotient rule on its homogeneous form."""
    x = np.asarray(patch["control_points"], dtype=float)  # [i][j][3]
    w = np.asarray(patch["weights"], dtype=float)  # [i][j]
    h = x * w[:, :, None]
    bu, du = bern(u)
    bv, dv = bern(v)
    n, wd = np.einsum("i,j,ijk->k", bu, bv, h), np.einsum("i,j,ij", bu, bv, w)
    nu, wu = np.einsum("i,j,ijk->k", du, bv, h), np.einsum("i,j,ij", du, bv, w)
    nv, wv = np.einsum("i,j,ijk->k", bu, dv, h), np.einsum("i,j,ij", bu, dv, w)
    fu, fv = (nu * wd - n * wu) / wd ** 2, (nv * wd - n * wv) / wd ** 2
    c = np.cross(fu, fv)
    return c / np.linalg.norm(c), n / wd


def cone_normal(e, x):
    x = np.asarray(x)
    if e["type"] == "plane":
        return np.asarray(e["normal"])
    axis = np.asarray(e["axis"])
    if e["type"] == "cylinder":
        d = x - np.asarray(e["axis_point"])
        d = d - d.dot(axis) * axis
        return d / np.linalg.norm(d)
    ruling = x - np.asarray(e["apex"])
    ruling /= np.linalg.norm(ruling)
    side = np.cross(axis, ruling)
    n = np.cross(ruling, side / np.linalg.norm(side))
    return n / np.linalg.norm(n)


def off_cone(e, x):
    x = np.asarray(x)
    if e["type"] == "plane":
        return abs((x - np.asarray(e["point"])).dot(e["normal"]))
    axis = np.asarray(e["axis"])
    if e["type"] == "cylinder":
        d = x - np.asarray(e["axis_point"])
        return abs(np.linalg.norm(d - d.dot(axis) * axis) - e["radius"])
    # Axial and radial coordinates from the apex; the ruling is radial = axial * tan(half_angle).
    w = x - np.asarray(e["apex"])
    h = w.dot(axis)
    r = np.linalg.norm(w - h * axis)
    return abs(r * math.cos(e["half_angle"]) - h * math.sin(e["half_angle"]))


def conic(seam, t):
    h = np.asarray(seam["homogeneous"], dtype=float)
    b, _ = bern(t)
    p = b @ h
    return p[:3] / p[3]


def conic_length(seam):
    h = np.asarray(seam["homogeneous"], dtype=float)

    def speed(t):
        b, d = bern(t)
        p, dp = b @ h, d @ h
        return np.linalg.norm((dp[:3] * p[3] - p[:3] * dp[3]) / p[3] ** 2)

    return quad(speed, 0.0, 1.0, epsabs=0, epsrel=1e-13, limit=200)[0]


def plane_conic_residual(points):
    p = np.asarray(points)
    c = p - p.mean(axis=0)
    _, _, vt = np.linalg.svd(c)
    plane = float(np.abs(c @ vt[2]).max())
    scale = float(np.linalg.norm(c, axis=1).max())
    x, y = c @ vt[0] / scale, c @ vt[1] / scale
    a = np.column_stack([x * x, x * y, y * y, x, y, np.ones_like(x)])
    k = np.linalg.svd(a)[2][5]
    val = a @ k
    grad = np.hypot(2 * k[0] * x + k[1] * y + k[3], k[1] * x + 2 * k[2] * y + k[4])
    return plane, float(np.abs(val / grad).max() * scale)


def tangent_at(cas, edge_id, node):
    """Unit tangent line direction of cas.json arc `edge_id` at its end `node`."""
    e = cas["edges"][edge_id]
    t = np.asarray(e["a_vw"] if e["v"] == node else e["a_wv"], dtype=float)
    return t / np.linalg.norm(t)


def ruling_end(cas, seam, node, tangent):
    """The end of the seam conic on the ruling through `node`: perpendicular to the node's normal and
    to the flow line's tangent there (the other end lies on the next node's ruling)."""
    node_x = np.asarray(cas["vertices"][node])
    n = np.asarray(cas["frames"][node][2])

    def off(x):
        d = (x - node_x) / np.linalg.norm(x - node_x)
        return abs(d.dot(n)) + abs(d.dot(tangent))

    return min([conic(seam, 0.0), conic(seam, 1.0)], key=off)


def arc_length(cas, edge):
    """Length of a cas.json arc from its chord and the angle of a_vw to it."""
    x = cas["vertices"]
    chord = np.subtract(x[edge["w"]], x[edge["v"]])
    c = np.linalg.norm(chord)
    a = np.asarray(edge["a_vw"]) / np.linalg.norm(edge["a_vw"])
    alpha = math.acos(max(-1.0, min(1.0, a.dot(chord) / c)))
    return c if alpha < 1e-12 else c / (2 * math.sin(alpha)) * 2 * alpha


def svg_arc_length(d):
    """Length of a path 'M x,y A r,r 0 large,sweep x,y' (or 'M x,y L x,y')."""
    nums = [float(s) for s in re.findall(r"[-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?", d)]
    if "A" not in d:
        return math.hypot(nums[2] - nums[0], nums[3] - nums[1])
    x0, y0, r, _, _, large, _, x1, y1 = nums
    c = math.hypot(x1 - x0, y1 - y0)
    angle = 2 * math.asin(min(1.0, c / (2 * r)))
    if large:
        angle = 2 * math.pi - angle
    return r * angle


def richardson(points):
    p = np.asarray(points)

    def poly(stride):
        q = p[::stride]
        return float(np.linalg.norm(np.diff(q, axis=0), axis=1).sum())

    l1, l2, l4 = poly(1), poly(2), poly(4)
    r1, r2 = (4 * l1 - l2) / 3, (4 * l2 - l4) / 3
    return (16 * r1 - r2) / 15


class StripFiles(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin-strips-")
        cls.cases = {}
        for name, args in {"cyclide": ["cyclide", "--rows", 4, "--cols", 5],
                           "ring": ["torus", "--closed", "--rows", 4, "--cols", 6]}.items():
            mesh = os.path.join(cls.tmp, name + ".obj")
            run("generate", *args, "-o", mesh)
            out = os.path.join(cls.tmp, name)
            run("cas", mesh, "--no-vtk", "-o", out)
            for family in ("u", "v"):
                sout = os.path.join(out, "strips_" + family)
                p = run("strips", os.path.join(out, "cas.json"), "--family", family, "-o", sout)
                cls.cases[(name, family)] = (load(os.path.join(out, "cas.json")), sout, p.stdout)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_cones_tangent_to_the_patches_and_g1_at_the_nodes(self):
        types = set()
        for (name, family), (cas, out, stdout) in self.cases.items():
            doc = load(os.path.join(out, "strips.json"))
            d = diagonal(cas["vertices"])
            self.assertIn("max tangency error", stdout)
            corner = [(0, 0), (1, 0), (1, 1), (0, 1)]
            edges = {e["edge"]: e for e in doc["edges"]}
            for e in doc["edges"]:
                types.add(e["type"])
                for f in (e["left_face"], e["right_face"]):
                    if f < 0:
                        continue
                    face = cas["faces"][f]
                    a, b = np.asarray(corner[face.index(e["from"])]), np.asarray(corner[face.index(e["to"])])
                    for t in np.linspace(0, 1, 7):
                        u, v = (1 - t) * a + t * b
                        n, p = patch_normal(cas["patches"][f], u, v)
                        self.assertLessEqual(np.linalg.norm(np.cross(n, cone_normal(e, p))), 1e-9,
                                             f"{name} {family} edge {e['edge']} face {f}")
                        self.assertLessEqual(off_cone(e, p), 1e-9 * d)
            # G1: the node and the ends of its ruling (the seam conics' ends there) on both cones, same normal.
            seams = {s["face"]: s for s in doc["seams"]}
            for s in doc["strips"]:
                seq = s["edges"] + ([s["edges"][0]] if s["closed"] else [])
                for a, b in zip(seq, seq[1:]):
                    ea, eb = edges[a], edges[b]
                    self.assertEqual(ea["to"], eb["from"])
                    node = np.asarray(cas["vertices"][ea["to"]])
                    t = tangent_at(cas, a, ea["to"])
                    pts = [node]
                    for f in (ea["left_face"], ea["right_face"]):
                        if f >= 0:
                            pts.append(ruling_end(cas, seams[f], ea["to"], t))
                    for x in pts:
                        self.assertLessEqual(np.linalg.norm(np.cross(cone_normal(ea, x), cone_normal(eb, x))), 1e-9)
                        self.assertLessEqual(off_cone(eb, x), 1e-9 * d)
        self.assertEqual(types, {"cone", "cylinder", "plane"})

    def test_seams_are_planar_conics_on_both_cones(self):
        for (name, family), (cas, out, _) in self.cases.items():
            doc = load(os.path.join(out, "strips.json"))
            d = diagonal(cas["vertices"])
            edges = {e["edge"]: e for e in doc["edges"]}
            self.assertEqual(len(doc["seams"]), len(cas["faces"]))
            for s in doc["seams"]:
                pts = [conic(s, t) for t in np.linspace(0, 1, 41)]
                plane, con = plane_conic_residual(pts)
                self.assertLessEqual(plane, 1e-9 * d, f"{name} {family} face {s['face']}")
                self.assertLessEqual(con, 1e-9 * d, f"{name} {family} face {s['face']}")
                # The plane and implicit conic written in the file describe the same points.
                o, nrm = np.asarray(s["plane"]["point"]), np.asarray(s["plane"]["normal"])
                xa, ya = np.asarray(s["plane"]["x_axis"]), np.asarray(s["plane"]["y_axis"])
                k = s["conic_coefficients"]
                for p in pts:
                    self.assertLessEqual(abs((p - o).dot(nrm)), 1e-9 * d)
                    x, y = (p - o).dot(xa), (p - o).dot(ya)
                    val = k[0] * x * x + k[1] * x * y + k[2] * y * y + k[3] * x + k[4] * y + k[5]
                    grad = math.hypot(2 * k[0] * x + k[1] * y + k[3], k[1] * x + 2 * k[2] * y + k[4])
                    self.assertLessEqual(abs(val) / grad, 1e-9 * d)
                for e in s["edges"]:
                    for p in pts:
                        self.assertLessEqual(off_cone(edges[e], p), 1e-9 * d)

    def test_vtu_pieces_lie_on_their_cones(self):
        import vtk

        for (name, family), (cas, out, _) in self.cases.items():
            doc = load(os.path.join(out, "strips.json"))
            d = diagonal(cas["vertices"])
            edges = {e["edge"]: e for e in doc["edges"]}
            seams = {s["face"]: s for s in doc["seams"]}
            reader = vtk.vtkXMLUnstructuredGridReader()
            reader.SetFileName(os.path.join(out, "strips.vtu"))
            reader.Update()
            grid = reader.GetOutput()
            self.assertEqual(grid.GetNumberOfCells(), len(doc["pieces"]))
            expected = sum((e["left_face"] >= 0) + (e["right_face"] >= 0) for e in doc["edges"])
            self.assertEqual(grid.GetNumberOfCells(), expected)
            cd = grid.GetCellData()
            for c in range(grid.GetNumberOfCells()):
                self.assertEqual(grid.GetCellType(c), vtk.VTK_BEZIER_QUADRILATERAL)
                e = edges[int(cd.GetArray("edge").GetValue(c))]
                self.assertEqual(int(cd.GetArray("strip").GetValue(c)), e["strip"])
                cell = grid.GetCell(c)
                pts = []
                for i in range(5):
                    for j in range(5):
                        point = [0.0, 0.0, 0.0]
                        cell.EvaluateLocation(vtk.reference(0), [i / 4, j / 4, 0.0], point, [0.0] * 9)
                        pts.append(point)
                        self.assertLessEqual(off_cone(e, point), 1e-9 * d, f"{name} {family} cell {c}")
                # Two corners at the edge's ends, the other two at the ends of its face's seam, and the
                # seam's points on the piece's boundary.
                seam = seams[int(cd.GetArray("face").GetValue(c))]
                targets = [cas["vertices"][v] for v in (e["from"], e["to"])] + [conic(seam, t) for t in (0, 0.5, 1)]
                for x in targets:
                    self.assertLessEqual(min(np.linalg.norm(np.subtract(p, x)) for p in pts), 1e-9 * d)

    def test_developments_keep_lengths(self):
        closed = False
        for (name, family), (cas, out, _) in self.cases.items():
            doc = load(os.path.join(out, "strips.json"))
            edges = {e["edge"]: e for e in doc["edges"]}
            seams = {s["face"]: s for s in doc["seams"]}
            root = ET.parse(os.path.join(out, "strips_flat.svg")).getroot()
            groups = [g for g in root.iter(SVG + "g") if g.get("class") == "strip"]
            self.assertEqual(len(groups), len(doc["strips"]))
            counts = {"flow": 0, "ruling": 0, "seam": 0}
            for g in groups:
                label = [t.text for t in g.iter(SVG + "text")]
                self.assertEqual(label, ["S" + g.get("data-strip")])
                for p in g.iter(SVG + "path"):
                    if p.get("class") != "flow":
                        continue
                    counts["flow"] += 1
                    e = int(p.get("data-edge"))
                    l3 = arc_length(cas, cas["edges"][e])
                    self.assertAlmostEqual(svg_arc_length(p.get("d")), l3, delta=1e-9 * l3, msg=f"{name} edge {e}")
                for line in g.iter(SVG + "line"):
                    counts["ruling"] += 1
                    v = int(line.get("data-node"))
                    node = np.asarray(cas["vertices"][v])
                    strip_edges = doc["strips"][int(g.get("data-strip"))]["edges"]
                    eid = strip_edges[min(int(line.get("data-index")), len(strip_edges) - 1)]
                    end = ruling_end(cas, seams[int(line.get("data-face"))], v, tangent_at(cas, eid, v))
                    l3 = float(np.linalg.norm(end - node))
                    l2 = math.hypot(float(line.get("x2")) - float(line.get("x1")),
                                    float(line.get("y2")) - float(line.get("y1")))
                    self.assertAlmostEqual(l2, l3, delta=1e-9 * l3, msg=f"{name} node {line.get('data-node')}")
                for poly in g.iter(SVG + "polyline"):
                    counts["seam"] += 1
                    pts = [tuple(map(float, q.split(","))) for q in poly.get("points").split()]
                    self.assertEqual((len(pts) - 1) % 4, 0)
                    l3 = conic_length(seams[int(poly.get("data-face"))])
                    self.assertAlmostEqual(richardson(pts), l3, delta=1e-9 * l3,
                                           msg=f"{name} {family} face {poly.get('data-face')}")
            self.assertEqual(counts["flow"], len(doc["edges"]))
            self.assertEqual(counts["seam"], len(doc["pieces"]))
            self.assertGreater(counts["ruling"], 0)
            if name == "ring":
                closed |= any(s["closed"] for s in doc["strips"])
        # The ring's strips around its axis are closed (developed cut at their first ruling).
        self.assertTrue(closed)


class Refusals(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin-strips-refusals-")
        mesh = os.path.join(cls.tmp, "cyclide.obj")
        run("generate", "cyclide", "--rows", 4, "--cols", 5, "-o", mesh)
        cls.out = os.path.join(cls.tmp, "cyclide")
        run("cas", mesh, "--no-vtk", "-o", cls.out)
        cls.cas = os.path.join(cls.out, "cas.json")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_bad_input_exits_2_naming_the_file_and_writes_nothing(self):
        t = self.tmp
        inputs = {
            "garbage.json": "{ this is not JSON",
            "volume.json": json.dumps({"format": "dupin.volume", "version": 1}),
            "general.json": json.dumps({"format": "dupin.cas", "version": 1, "kind": "general", "type": "quad",
                                        "vertices": [], "faces": []}),
        }
        for file, text in inputs.items():
            path = os.path.join(t, file)
            with open(path, "w") as f:
                f.write(text)
            out = os.path.join(t, "bad_out")
            p = run("strips", path, "-o", out, expect=2)
            self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
            self.assertIn(path, p.stderr)
            self.assertFalse(os.path.exists(out), file)
            if file != "garbage.json":
                self.assertIn("cyclidic", p.stderr)
        p = run("strips", os.path.join(t, "missing.json"), "-o", os.path.join(t, "bad_out"), expect=2)
        self.assertIn("missing.json", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(t, "bad_out")))
        p = run("strips", self.cas, "--family", "w", "-o", os.path.join(t, "bad_out"), expect=2)
        self.assertIn("--family", p.stderr)

    def test_an_edited_vertex_breaks_tangency_and_is_refused_with_exit_3(self):
        cas = load(self.cas)
        x = cas["vertices"]
        d = diagonal(x)
        count = {}
        for face in cas["faces"]:
            for v in face:
                count[v] = count.get(v, 0) + 1
        v = next(v for v, c in sorted(count.items()) if c == 4)
        x[v] = [x[v][k] + 1e-6 * d * cas["frames"][v][2][k] for k in range(3)]
        path = os.path.join(self.tmp, "edited.json")
        with open(path, "w") as f:
            json.dump(cas, f)
        out = os.path.join(self.tmp, "edited_out")
        p = run("strips", path, "-o", out, expect=3)
        self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
        self.assertRegex(p.stderr, r"strip \d+ edge \d+")
        self.assertIn("--max-tangency-error", p.stderr)
        self.assertFalse(os.path.exists(out))
        # The flag relaxes the limit.
        run("strips", path, "-o", out, "--max-tangency-error", "1e-3", "--max-g1-error", "1e-3",
            "--max-seam-residual", "1e-3", "--max-length-error", "1e-3")
        self.assertTrue(os.path.exists(os.path.join(out, "strips.json")))


if __name__ == "__main__":
    DUPIN = sys.argv.pop(1)
    unittest.main()
