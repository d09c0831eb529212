#!/usr/bin/python3
"""dupin fit end to end (issues 6, 12): a general CAS on an analytic surface written by `dupin surface`,
read back from cas.json and checked with this file's own circle geometry: every arc rebuilt from
(v, w, a_vw) passes through w and arrives there with the stored tangent a_wv, the arcs at a node
share its tangent plane and meet at the prescribed angles, all within the documented goals of the
type; no face folds over (the surfaces are graphs over the xy plane). A fit that misses its goals
or ends in a tangle exits 3 and writes nothing, unless --accept.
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


# The documented goals of `dupin fit` (s_pl in degrees, s_cons, s_ang; docs/benchmarks.md), written
# here, not read from dupin.
GOALS = {"quad": (1e-5, 1e-6, 7e-5), "hex": (7e-6, 2e-7, 1e-4), "tri": (2e-3, 2e-4, 1e-3)}
VALENCE = {"quad": 4, "hex": 3, "tri": 6}


def folded_in_xy(vertices, faces):
    """Faces of a mesh over a graph z = h(x, y) that fold over: projected to the xy plane they must
    be simple and counter-clockwise (the orientation of the surface written by `dupin surface` and of
    the height fields here, normals up)."""
    def orient(a, b, c):
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    out = []
    for f, face in enumerate(faces):
        q = [vertices[i][:2] for i in face]
        k = len(q)
        area = sum(q[i][0] * q[(i + 1) % k][1] - q[(i + 1) % k][0] * q[i][1] for i in range(k)) / 2
        crossing = any(orient(q[i], q[(i + 1) % k], q[j]) * orient(q[i], q[(i + 1) % k], q[(j + 1) % k]) < 0 and
                       orient(q[j], q[(j + 1) % k], q[i]) * orient(q[j], q[(j + 1) % k], q[(i + 1) % k]) < 0
                       for i in range(k) for j in range(i + 2, k) if not (i == 0 and j == k - 1))
        if area <= 0 or crossing:
            out.append(f)
    return out


def worst_angle_error(doc, kind, angle_deg):
    """max |<a_uv, a_uw> - cos(phi)| over consecutive arcs (ordered about the node's normal) at the
    interior vertices of the type's valence; phi is the type's angle (quad: alpha or 180 - alpha)."""
    vertices, normals = doc["vertices"], doc["normals"]
    uses = {}
    for face in doc["faces"]:
        for i in range(len(face)):
            key = tuple(sorted((face[i], face[(i + 1) % len(face)])))
            uses[key] = uses.get(key, 0) + 1
    fans, interior = {}, {}
    for e in doc["edges"]:
        for node, t in ((e["v"], e["a_vw"]), (e["w"], e["a_wv"])):
            fans.setdefault(node, []).append(t)
        inner = uses.get(tuple(sorted((e["v"], e["w"]))), 0) == 2
        for node in (e["v"], e["w"]):
            interior[node] = interior.get(node, True) and inner
    if kind == "quad":
        allowed = [math.cos(math.radians(angle_deg)), math.cos(math.radians(180 - angle_deg))]
    else:
        allowed = [math.cos(math.radians(120 if kind == "hex" else 60))]
    worst = 0.0
    for node, fan in fans.items():
        if not interior[node] or len(fan) != VALENCE[kind]:
            continue
        n = normals[node]
        e1 = sub(fan[0], scale(n, dot(fan[0], n)))
        e1 = scale(e1, 1 / norm(e1))
        e2 = cross(n, e1)
        fan = sorted(fan, key=lambda t: math.atan2(dot(t, e2), dot(t, e1)))
        for i in range(len(fan)):
            c = dot(fan[i], fan[(i + 1) % len(fan)])
            worst = max(worst, min(abs(c - a) for a in allowed))
    return worst


def height_field(path, amplitude, n=60):
    """A terrain: five Gaussian bumps and dips of `amplitude` over [-1, 1]^2, n x n squares cut into
    triangles (counter-clockwise seen from above). Returns h."""
    bumps = [(-0.5, -0.4, 1.0, 0.3), (0.45, -0.3, -0.8, 0.25), (0.1, 0.5, 1.2, 0.3), (-0.55, 0.55, 0.6, 0.2),
             (0.6, 0.6, -0.7, 0.22)]

    def h(x, y):
        return amplitude * sum(a * math.exp(-((x - cx) ** 2 + (y - cy) ** 2) / (2 * s * s)) for cx, cy, a, s in bumps)

    with open(path, "w") as f:
        for j in range(n + 1):
            for i in range(n + 1):
                x, y = -1 + 2 * i / n, -1 + 2 * j / n
                f.write(f"v {x} {y} {h(x, y)}\n")
        for j in range(n):
            for i in range(n):
                a = j * (n + 1) + i + 1
                f.write(f"f {a} {a + 1} {a + n + 2}\nf {a} {a + n + 2} {a + n + 1}\n")
    return h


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
        worst_angle = worst_angle_error(doc, kind, doc.get("angle_deg", 90))
        folded = folded_in_xy(vertices, doc["faces"])
        print(f"[ measure  ] {kind}: |V| {row['V']}, rebuilt arcs end within {worst_end:.2g} of a_wv, "
              f"tangent planes within {worst_plane:.2g} deg, angles within {worst_angle:.2g}, "
              f"{len(folded)} folded faces; row {row}")
        goal_pl, goal_cons, goal_ang = GOALS[kind]
        self.assertLessEqual(worst_end, goal_cons * (1 + 1e-6) + 1e-12)
        self.assertLessEqual(worst_plane, goal_pl * (1 + 1e-6))
        self.assertLessEqual(worst_angle, goal_ang * (1 + 1e-6))
        self.assertEqual(folded, [])
        self.assertTrue(doc["metrics"]["converged"])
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

    def test_missed_goals_exit_3_and_write_nothing_unless_accepted(self):
        # One round cannot reach the quad goals; a goal of 1e-7 deg is beyond a triangular CAS.
        for kind, extra, named in (("quad", ("--max-rounds", 1), "--max-rounds"),
                                   ("tri", ("--goal-pl", 1e-7), "(goal 1e-07 deg)")):
            out = os.path.join(self.tmp, f"missed_{kind}")
            p = run("fit", self.surface, "--type", kind, "--count", 300, *extra, "-o", out, "--no-png", expect=3)
            self.assertIn("s_pl", p.stderr)
            self.assertIn(named, p.stderr)
            self.assertIn("--accept", p.stderr)
            self.assertIn("nothing written", p.stderr)
            self.assertFalse(os.path.exists(out))
            p = run("fit", self.surface, "--type", kind, "--count", 300, *extra, "--accept", "-o", out, "--no-png")
            self.assertIn("warning", p.stderr)
            with open(os.path.join(out, "cas.json")) as f:
                doc = json.load(f)
            self.assertFalse(doc["metrics"]["converged"])
            # The refusal was right: this file's own measure of the tangent planes misses the goal.
            vertices, normals = doc["vertices"], doc["normals"]
            worst_plane = max(abs(90 - math.degrees(math.acos(max(-1, min(1, dot(normals[node], t))))))
                              for e in doc["edges"] for node, t in ((e["v"], e["a_vw"]), (e["w"], e["a_wv"])))
            goal = 1e-7 if kind == "tri" else GOALS[kind][0]
            print(f"[ measure  ] {kind} {extra}: tangent planes within {worst_plane:.2g} deg (goal {goal:g})")
            self.assertGreater(worst_plane, goal)

    def test_tangle_on_a_terrain_is_refused(self):
        terrain = os.path.join(self.tmp, "terrain.obj")
        h = height_field(terrain, 2.0)
        out = os.path.join(self.tmp, "terrain_arap")
        # As rigid as possible: the lattice stays in one piece but the structure folds over.
        p = run("fit", terrain, "--type", "quad", "--count", 500, "--parameterization", "arap", "-o", out, "--no-png",
                expect=3)
        for word in ("s_pl", "s_cons", "folded faces", "--parameterization lscm", "--accept"):
            self.assertIn(word, p.stderr)
        self.assertFalse(os.path.exists(out))
        p = run("fit", terrain, "--type", "quad", "--count", 500, "--parameterization", "arap", "--accept", "-o", out,
                "--no-png")
        self.assertIn("warning", p.stderr)
        with open(os.path.join(out, "cas.json")) as f:
            doc = json.load(f)
        # This file's own check: over a height field a structure that follows the surface projects to
        # non-overlapping counter-clockwise faces in the xy plane; here some fold over.
        folded = folded_in_xy(doc["vertices"], doc["faces"])
        worst_height = max(abs(z - h(x, y)) for x, y, z in doc["vertices"])
        print(f"[ measure  ] terrain, arap: {len(folded)} of {len(doc['faces'])} faces fold over in xy, "
              f"vertices up to {worst_height:.2g} off the height field; dupin: {doc['metrics']['folded_faces']}")
        self.assertGreater(len(folded), 0)
        self.assertGreater(doc["metrics"]["folded_faces"], 0)
        # Conformal: the parameterization itself folds over, and the message says to try arap.
        out = os.path.join(self.tmp, "terrain_lscm")
        p = run("fit", terrain, "--type", "quad", "--count", 500, "--parameterization", "lscm", "-o", out, "--no-png",
                expect=3)
        self.assertIn("folds over", p.stderr)
        self.assertIn("--parameterization arap", p.stderr)
        self.assertFalse(os.path.exists(out))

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
