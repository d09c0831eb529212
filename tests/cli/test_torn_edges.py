#!/usr/bin/python3
"""Torn CAS (issue 13): where the patches on either side of an edge cannot share its arc — around
an interior vertex of valence 3 or 5, along a ring whose frames do not close up — `dupin cas`
refuses with exit 3, naming the edges, the cause and --allow-torn-edges, and writes nothing; with
the flag it writes cas.json listing them, and `dupin volume` refuses that file.

The inputs are built here: a fan of five circular kites (right angles at the edge midpoints) lifted
by an inversion in a sphere (which keeps circles circles), and a ring from `dupin generate`
perturbed and made circular again by `dupin circularize`.
Usage: test_torn_edges.py DUPIN_EXECUTABLE"""
import json
import math
import os
import random
import shutil
import sys
import tempfile
import unittest

from command import run_command

DUPIN = None


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=300)


def invert(x, centre, radius):
    d = [a - c for a, c in zip(x, centre)]
    s = radius * radius / sum(t * t for t in d)
    return [c + s * t for c, t in zip(centre, d)]


def kite_fan_obj(path, k):
    """Vertex 1 (OBJ numbering) of valence k inside k kites; circular because each kite has right
    angles at its two edge midpoints (then all four corners lie on the circle over the diagonal)."""
    verts, faces = [[0.0, 0.0, 0.0]], []
    for i in range(k):
        a, b = 2 * math.pi * i / k, 2 * math.pi * (i + 1) / k
        ca = [2 * math.cos(a), 2 * math.sin(a), 0.0]
        cb = [2 * math.cos(b), 2 * math.sin(b), 0.0]
        verts.append(ca)
        verts.append([(p + q) / 2 for p, q in zip(ca, cb)])
    for i in range(k):
        corner, mid, prev_mid = 1 + 2 * i, 2 + 2 * i, 2 + 2 * ((i + k - 1) % k)
        faces.append((0, prev_mid, corner, mid))
    verts = [invert(v, (1.0, -2.0, 3.0), 4.0) for v in verts]
    with open(path, "w") as f:
        for v in verts:
            f.write("v %.17g %.17g %.17g\n" % tuple(v))
        for q in faces:
            f.write("f %d %d %d %d\n" % tuple(i + 1 for i in q))


def side_mismatch(doc):
    """Edge -> largest |side tangent of an adjacent patch - stored tangent|, the side tangents read
    off the rational biquadratic control net: at corner (a, b) toward the next control point (c, d)
    the derivative is 2 (W_cd / W_ab) (X_cd - X_ab)."""
    edges = doc["edges"]
    index = {}
    for e, edge in enumerate(edges):
        index[(edge["v"], edge["w"])] = (e, edge["a_vw"])
        index[(edge["w"], edge["v"])] = (e, edge["a_wv"])
    out = {e: 0.0 for e in range(len(edges))}
    for patch in doc["patches"]:
        q = doc["faces"][patch["face"]]
        X, W = patch["control_points"], patch["weights"]
        # (from vertex, to vertex, corner (i, j), next control point (i, j))
        sides = [(q[0], q[1], (0, 0), (1, 0)), (q[0], q[3], (0, 0), (0, 1)), (q[1], q[0], (2, 0), (1, 0)),
                 (q[1], q[2], (2, 0), (2, 1)), (q[2], q[3], (2, 2), (1, 2)), (q[2], q[1], (2, 2), (2, 1)),
                 (q[3], q[2], (0, 2), (1, 2)), (q[3], q[0], (0, 2), (0, 1))]
        for v, w, (a, b), (c, d) in sides:
            if W[c][d] == 0:
                continue  # control point at infinity: no finite difference to read
            sign = 1.0 if W[c][d] / W[a][b] > 0 else -1.0
            t = [sign * (x - y) for x, y in zip(X[c][d], X[a][b])]
            n = math.sqrt(sum(x * x for x in t))
            e, stored = index[(v, w)]
            out[e] = max(out[e], math.sqrt(sum((x / n - y) ** 2 for x, y in zip(t, stored))))
    return out


class TornEdges(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="dupin-torn-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_a_valence_5_vertex_is_refused_and_written_only_on_request(self):
        net = os.path.join(self.tmp, "fan.obj")
        kite_fan_obj(net, 5)
        out = os.path.join(self.tmp, "out")
        p = run("cas", net, "-o", out, expect=3)
        self.assertIn("torn", p.stderr)
        self.assertIn("0 (valence 5)", p.stderr)
        self.assertIn("--allow-torn-edges", p.stderr)
        self.assertIn("fan.obj", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "cas.json")))

        run("cas", net, "-o", out, "--allow-torn-edges")
        with open(os.path.join(out, "cas.json")) as f:
            doc = json.load(f)
        torn = doc["metrics"]["torn_edges"]
        self.assertGreater(len(torn), 0)
        self.assertEqual(doc["metrics"]["num_torn_edges"], len(torn))
        # Recomputed here from the patches' control points: the side tangent of every patch at each
        # corner against the stored arc tangent of that edge. Exactly the listed edges disagree.
        mismatch = side_mismatch(doc)
        self.assertEqual(sorted(e for e, m in mismatch.items() if m > 1e-6), sorted(torn))
        for e, m in mismatch.items():
            if e not in torn:
                self.assertLess(m, 1e-9, e)
        p = run("volume", os.path.join(out, "cas.json"), "--thickness", "0.1", "-o", os.path.join(self.tmp, "vol"),
                expect=3)
        self.assertIn("torn", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "vol", "volume.json")))

    def test_a_ring_whose_frames_do_not_close_up_is_refused(self):
        ring = os.path.join(self.tmp, "ring.obj")
        run("generate", "hyperboloid", "--closed", "--rows", 4, "--cols", 12, "-o", ring)
        rng = random.Random(3)
        lines = []
        with open(ring) as f:
            for line in f:
                if line.startswith("v "):
                    x = [float(t) + rng.uniform(-0.15, 0.15) for t in line.split()[1:4]]
                    line = "v %.17g %.17g %.17g\n" % tuple(x)
                lines.append(line)
        bumpy = os.path.join(self.tmp, "bumpy.obj")
        with open(bumpy, "w") as f:
            f.writelines(lines)
        circular = os.path.join(self.tmp, "circular.obj")
        run("circularize", bumpy, "-o", circular)
        p = run("cas", circular, "-o", os.path.join(self.tmp, "out"), expect=3)
        self.assertIn("torn", p.stderr)
        self.assertIn("do not close up around a loop", p.stderr)
        self.assertIn("cut the ring open", p.stderr)
        # The unperturbed ring (a surface of revolution) closes up: no torn edge.
        run("cas", ring, "-o", os.path.join(self.tmp, "exact"))


if __name__ == "__main__":
    DUPIN = sys.argv[1]
    unittest.main(argv=[sys.argv[0]] + sys.argv[2:], verbosity=2)
