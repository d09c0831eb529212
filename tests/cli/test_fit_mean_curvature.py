#!/usr/bin/python3
"""dupin fit --mean-curvature / --boundary-only / the soap-film sequence (issue 17; paper §2.3,
Figure 8), and the Möbius invariance of the Meusnier spheres (§2.3), judged from the files with
geometry computed here (not by dupin):
- H_v of every interior node recomputed from cas.json: per arc the curvature vector of the circle
  through v and w tangent to a_vw, 2 (d - <a, d> a) / |d|^2 with d = w - v, projected on the node's
  normal, averaged over the node's three arcs (Lemma 3); max |H_v - H| must be within the goal and
  agree with the reported value;
- --boundary-only on a flat disk: the vertices on the boundary stay on the disk's boundary polygon
  (distance computed here), the interior leaves the plane (it is not pulled to the surface);
- the sequence writes one folder per value, each meeting its goal, sequence.json lists them; a step
  that cannot be reached exits 3 naming the step, the worst node and --goal-h, and keeps the steps
  before it;
- Meusnier spheres: a cyclidic CAS on a torus net and on its image under `dupin generate --invert`;
  at every node the spheres tangent to the node's tangent plane with curvature the arc's normal
  curvature, the average of the two arcs of a flow line (Definition 4) and the mean curvature H:
  the image of each sphere under the inversion is the corresponding sphere of the image CAS.
Usage: test_fit_mean_curvature.py DUPIN_EXECUTABLE"""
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
    return run_command(DUPIN, *args, expect=expect, timeout=300)


def scale(a, s):
    return [x * s for x in a]


def add(a, b):
    return [x + y for x, y in zip(a, b)]


def curvature_vector(v, w, a):
    """Curvature vector at v of the circle through v and w tangent to the unit vector a."""
    d = sub(w, v)
    return scale(sub(d, scale(a, dot(a, d))), 2.0 / dot(d, d))


def arcs_at_nodes(doc):
    """Per vertex: list of (tangent at the vertex, other end)."""
    at = [[] for _ in doc["vertices"]]
    for e in doc["edges"]:
        at[e["v"]].append((e["a_vw"], e["w"]))
        at[e["w"]].append((e["a_wv"], e["v"]))
    return at


def mesh_boundary(doc):
    """Vertices on the mesh's boundary (edges used by one face)."""
    count = {}
    for f in doc["faces"]:
        for i in range(len(f)):
            key = tuple(sorted((f[i], f[(i + 1) % len(f)])))
            count[key] = count.get(key, 0) + 1
    return {v for key, c in count.items() if c == 1 for v in key}


def own_mean_curvature(doc):
    """Lemma 3 at the interior nodes with three arcs (None elsewhere)."""
    vertices, normals = doc["vertices"], doc["normals"]
    boundary = mesh_boundary(doc)
    out = []
    for v, arcs in enumerate(arcs_at_nodes(doc)):
        if len(arcs) != 3 or v in boundary:
            out.append(None)
            continue
        n = normals[v]
        out.append(sum(dot(curvature_vector(vertices[v], vertices[w], a), n) for a, w in arcs) / 3)
    return out


def write_disk(path, rings=8):
    """A flat triangulated unit disk in z = 0, counter-clockwise seen from +z; returns its boundary
    polygon."""
    verts, faces, prev = [(0.0, 0.0, 0.0)], [], [0]
    for i in range(1, rings + 1):
        n, r = 6 * i, i / rings
        ring = list(range(len(verts), len(verts) + n))
        verts += [(r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n), 0.0) for k in range(n)]
        if i == 1:
            faces += [(0, ring[k], ring[(k + 1) % n]) for k in range(n)]
        else:  # ring i-1 has 6(i-1) vertices: each sector of 60 degrees has i-1 and i vertices
            m = len(prev)
            for s in range(6):
                a = [prev[(s * (i - 1) + j) % m] for j in range(i)]
                b = [ring[(s * i + j) % n] for j in range(i + 1)]
                for j in range(i):
                    faces.append((a[j], b[j], b[j + 1]))
                    if j + 1 < i:
                        faces.append((a[j], b[j + 1], a[j + 1]))
        prev = ring
    with open(path, "w") as f:
        for v in verts:
            f.write("v %.17g %.17g %.17g\n" % v)
        for t in faces:
            f.write("f %d %d %d\n" % tuple(x + 1 for x in t))
    return [verts[k] for k in prev]


def polygon_distance(p, polygon):
    best = float("inf")
    for i in range(len(polygon)):
        a, b = polygon[i], polygon[(i + 1) % len(polygon)]
        ab = sub(b, a)
        t = max(0.0, min(1.0, dot(sub(p, a), ab) / dot(ab, ab)))
        best = min(best, norm(sub(p, add(a, scale(ab, t)))))
    return best


class SoapFilm(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_hfit_")
        cls.disk = os.path.join(cls.tmp, "disk.obj")
        cls.polygon = write_disk(cls.disk)
        cls.diagonal = math.sqrt(8.0)  # bounding box [-1, 1]^2 x {0}

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def check_cas(self, path, target):
        with open(path) as f:
            doc = json.load(f)
        fit = doc["mean_curvature_fit"]
        self.assertEqual(fit["H"], target)
        own = own_mean_curvature(doc)
        interior = [v for v, b in enumerate(doc["on_boundary"]) if own[v] is not None and not b]
        self.assertGreater(len(interior), 20)
        worst = max(abs(own[v] - target) for v in interior)
        # Within the goal (the fit's default: 1e-4 / diagonal), and what the file reports (the
        # fit's own normal differs from the stored one by at most s_pl).
        self.assertLessEqual(worst, fit["goal"] * 1.001, path)
        self.assertAlmostEqual(fit["goal"], 1e-4 / self.diagonal, delta=1e-12)
        self.assertLess(abs(worst - fit["max_deviation"]), 1e-3 * fit["goal"] + 1e-6 * abs(target), path)
        self.assertTrue(doc["metrics"]["converged"])
        # The boundary vertices on the disk's boundary polygon; the interior off the plane for H != 0.
        on = [p for p, b in zip(doc["vertices"], doc["on_boundary"]) if b]
        self.assertGreater(len(on), 6)
        off = max(polygon_distance(p, self.polygon) for p in on)
        self.assertLessEqual(off, 1e-5, path)
        return doc

    def test_single_value_boundary_only(self):
        out = os.path.join(self.tmp, "single")
        run("fit", self.disk, "--type", "hex", "--count", "120", "--boundary-only", "--mean-curvature", "0.3",
            "--no-png", "-o", out)
        doc = self.check_cas(os.path.join(out, "cas.json"), 0.3)
        lift = max(abs(p[2]) for p, b in zip(doc["vertices"], doc["on_boundary"]) if not b)
        self.assertGreater(lift, 1e-3, "the interior stayed on the reference plane")
        with open(os.path.join(out, "figure23.json")) as f:
            row = json.load(f)
        self.assertEqual(row["H"], 0.3)
        self.assertLessEqual(row["max_mean_curvature_deviation"], row["goal_mean_curvature_deviation"])

    def test_cap_stays_a_cap_of_radius_one_over_h(self):
        # Analytic oracle: the constant-mean-curvature disk spanning the unit circle with H = 0.5 is the
        # spherical cap of radius 2. Started on that cap (the reference, whose interior is then free),
        # the film must stay on a sphere of radius 1/H through the circle. (From a flat start the
        # goals are met by a different, non-spherical CAS: docs/mean-curvature.md, "Known limitation".)
        import numpy
        cap = os.path.join(self.tmp, "cap.obj")
        with open(self.disk) as f, open(cap, "w") as g:
            for line in f:
                if line.startswith("v "):
                    x, y, _ = map(float, line.split()[1:])
                    line = "v %.17g %.17g %.17g\n" % (x, y, 2 - math.sqrt(4 - x * x - y * y))
                g.write(line)
        out = os.path.join(self.tmp, "cap")
        run("fit", cap, "--type", "hex", "--count", "120", "--boundary-only", "--mean-curvature", "0.5", "--no-png",
            "-o", out)
        with open(os.path.join(out, "cas.json")) as f:
            doc = json.load(f)
        p = numpy.array(doc["vertices"])
        # Algebraic sphere fit |p|^2 = 2 c.p + k, then the geometric deviation.
        sol = numpy.linalg.lstsq(numpy.c_[2 * p, numpy.ones(len(p))], (p ** 2).sum(1), rcond=None)[0]
        centre, radius = sol[:3], math.sqrt(sol[3] + sol[:3] @ sol[:3])
        deviation = numpy.abs(numpy.linalg.norm(p - centre, axis=1) - radius).max()
        print(f"cap: fitted sphere radius {radius:.4f} (1/H = 2), centre {centre}, max deviation {deviation:.4f}")
        self.assertLess(abs(radius - 2.0), 0.1)
        self.assertLess(deviation, 0.03)
        self.assertGreater(centre[2], 1.8)  # on the side of the normals (+z): H n is the curvature vector

    def test_sequence_one_folder_per_value(self):
        out = os.path.join(self.tmp, "sequence")
        stdout = run("fit", self.disk, "--type", "hex", "--count", "120", "--boundary-only", "--mean-curvature",
                     "0:0.2:0.1", "--no-png", "-o", out).stdout
        self.assertEqual(sorted(d for d in os.listdir(out) if d.startswith("H_")), ["H_0.0", "H_0.1", "H_0.2"])
        with open(os.path.join(out, "sequence.json")) as f:
            seq = json.load(f)
        self.assertEqual([s["folder"] for s in seq["steps"]], ["H_0.0", "H_0.1", "H_0.2"])
        for step, h in zip(seq["steps"], [0.0, 0.1, 0.2]):
            self.assertAlmostEqual(step["H"], h, delta=1e-12)
            self.check_cas(os.path.join(out, step["folder"], "cas.json"), step["H"])
            self.assertLessEqual(step["max_mean_curvature_deviation"], step["goal_mean_curvature_deviation"])
            self.assertIn(step["folder"][2:], stdout)  # the printed table has a row per step
        self.assertFalse(os.path.exists(os.path.join(out, "sequence.png")))  # --no-png

    def test_unreachable_step_is_refused_and_earlier_steps_kept(self):
        out = os.path.join(self.tmp, "refused")
        # H = 100 on a disk of radius 1 with edges of 0.14: arcs of radius 0.01 between nodes — impossible.
        p = run("fit", self.disk, "--type", "hex", "--count", "120", "--boundary-only", "--mean-curvature", "0:100:100",
                "--no-png", "-o", out, expect=3)
        self.assertIn("step 2 (H = 100.0)", p.stderr)
        self.assertIn("at node", p.stderr)
        self.assertIn("--goal-h", p.stderr)
        self.assertIn("H_0.0", p.stderr)
        self.assertTrue(os.path.exists(os.path.join(out, "H_0.0", "cas.json")))
        self.assertFalse(os.path.exists(os.path.join(out, "H_100.0")))
        with open(os.path.join(out, "sequence.json")) as f:
            seq = json.load(f)
        self.assertEqual([s["folder"] for s in seq["steps"]], ["H_0.0"])
        self.assertEqual(seq["failed"]["folder"], "H_100.0")

    def test_bad_arguments(self):
        for args in (["--mean-curvature", "0:1:0"], ["--mean-curvature", "x"], ["--type", "tri", "--mean-curvature", "0"],
                     ["--type", "quad", "--angle", "60", "--mean-curvature", "0"]):
            full = ["fit", self.disk, "--count", "60", "--no-png", "-o", os.path.join(self.tmp, "bad")]
            if "--type" not in args:
                full += ["--type", "hex"]
            p = run(*full, *args, expect=2)
            self.assertIn("mean-curvature", p.stderr)
            self.assertFalse(os.path.exists(os.path.join(self.tmp, "bad", "cas.json")))


def invert(x, c, r):
    d = sub(x, c)
    return add(c, scale(d, r * r / dot(d, d)))


def invert_sphere(centre, radius, c, r):
    """Image of the sphere (centre, radius) under the inversion in the sphere (c, r)."""
    d = sub(centre, c)
    s = r * r / (dot(d, d) - radius * radius)
    return add(c, scale(d, s)), abs(s) * radius


class MeusnierSpheres(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_meusnier_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def cas(self, name, *extra):
        net, out = os.path.join(self.tmp, name + ".obj"), os.path.join(self.tmp, name)
        run("generate", "torus", "--rows", "4", "--cols", "6", *extra, "-o", net)
        run("cas", net, "-o", out)
        with open(os.path.join(out, "cas.json")) as f:
            return json.load(f)

    @staticmethod
    def curvatures(doc, v):
        """Normal curvatures at node v: per arc, per flow line (pairs of opposite tangents, averaged:
        Definition 4), and the mean H; with the node's unit normal."""
        n = doc["frames"][v][2]
        arcs = arcs_at_nodes(doc)[v]
        p = doc["vertices"][v]
        kappas = [(a, dot(curvature_vector(p, doc["vertices"][w], a), n)) for a, w in arcs]
        pairs = []
        for i in range(len(kappas)):
            for j in range(i + 1, len(kappas)):
                if dot(kappas[i][0], kappas[j][0]) < -0.999999:
                    pairs.append((kappas[i][1] + kappas[j][1]) / 2)
        return n, [k for _, k in kappas], pairs, sum(pairs) / len(pairs) if pairs else None

    def test_spheres_map_to_spheres(self):
        c, r = [30.0, 0.0, 20.0], 25.0
        a = self.cas("torus")
        b = self.cas("cyclide", "--invert", "30,0,20,25")
        self.assertEqual(len(a["vertices"]), len(b["vertices"]))
        checked = {"arc": 0, "pair": 0, "mean": 0}
        worst = 0.0
        for v, p in enumerate(a["vertices"]):
            q = b["vertices"][v]
            self.assertLess(norm(sub(invert(p, c, r), q)), 1e-9 * (1 + norm(q)), "vertex correspondence")
            na, arcs_a, pairs_a, h_a = self.curvatures(a, v)
            nb, arcs_b, pairs_b, h_b = self.curvatures(b, v)
            # Arcs of the image CAS are the images of the arcs: match them by their other end.
            self.assertEqual(len(pairs_a), len(pairs_b))
            # Per arc, pair and mean: the sphere through v tangent to the plane with normal na and
            # curvature kappa has centre v + na / kappa; its image must be the sphere through the image
            # node tangent to nb with the image CAS's curvature.
            per_arc_a = self.per_arc(a, v, na)
            per_arc_b = self.per_arc(b, v, nb)
            groups = [("arc", [(per_arc_a[w], per_arc_b[w]) for w in per_arc_a])]
            pa = self.pairs_by_ends(a, v, na)
            pb = self.pairs_by_ends(b, v, nb)
            groups.append(("pair", [(pa[key], pb[key]) for key in pa]))
            if pa:
                groups.append(("mean", [(sum(pa.values()) / len(pa), sum(pb.values()) / len(pb))]))
            for kind, matches in groups:
                for kappa_a, kappa_b in matches:
                    if abs(kappa_a) < 1e-9:
                        continue  # a plane: its image is a sphere through the inversion centre; skipped
                    centre, radius = invert_sphere(add(p, scale(na, 1 / kappa_a)), 1 / abs(kappa_a), c, r)
                    # The image sphere passes through q, is tangent there to the plane normal to nb,
                    # and has the signed curvature kappa_b along nb.
                    to_centre = sub(centre, q)
                    self.assertLess(abs(norm(to_centre) - radius), 1e-7 * radius)
                    self.assertLess(norm(cross(to_centre, nb)), 1e-7 * radius)
                    kappa_image = dot(to_centre, nb) / (radius * radius)
                    err = abs(kappa_image - kappa_b) / (abs(kappa_b) + 1e-3)
                    worst = max(worst, err)
                    self.assertLess(err, 1e-6, f"{kind} sphere at node {v}")
                    checked[kind] += 1
        print(f"Meusnier spheres checked: {checked}, worst relative curvature error {worst:.2e}")
        self.assertGreater(checked["pair"], 10)
        self.assertGreater(checked["mean"], 5)

    @staticmethod
    def per_arc(doc, v, n):
        """Normal curvature at v of each arc, keyed by the arc's other end."""
        p = doc["vertices"][v]
        out = {}
        for e in doc["edges"]:
            if v == e["v"]:
                out[e["w"]] = dot(curvature_vector(p, doc["vertices"][e["w"]], e["a_vw"]), n)
            elif v == e["w"]:
                out[e["v"]] = dot(curvature_vector(p, doc["vertices"][e["v"]], e["a_wv"]), n)
        return out

    def pairs_by_ends(self, doc, v, n):
        """Average normal curvature of each flow line through v (two arcs with opposite tangents),
        keyed by the pair of other ends."""
        tangents = {}
        for e in doc["edges"]:
            if v == e["v"]:
                tangents[e["w"]] = e["a_vw"]
            elif v == e["w"]:
                tangents[e["v"]] = e["a_wv"]
        kappa = self.per_arc(doc, v, n)
        out, ends = {}, sorted(tangents)
        for i, x in enumerate(ends):
            for y in ends[i + 1:]:
                if dot(tangents[x], tangents[y]) < -0.999999:
                    out[(x, y)] = (kappa[x] + kappa[y]) / 2
        return out


if __name__ == "__main__":
    DUPIN = sys.argv.pop(1)
    unittest.main(verbosity=2)
