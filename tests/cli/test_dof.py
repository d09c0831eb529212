#!/usr/bin/python3
"""dupin dof end to end (issue 18): the sparse path agrees with the dense SVD through the CLI (same
count, the exact 3+m+n of a generated m x n cyclide grid, singular values near the gap within 1e-6),
and an experiment above --max-unknowns is skipped with one line while the others run (the bundled
10x36 tower ring with --cas; its sizes counted here from the OBJ file).
Usage: test_dof.py DUPIN_EXECUTABLE DATA_DIR"""
import json
import os
import sys
import tempfile
import unittest

from command import run_command

DUPIN = None
DATA = None


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=300)


def obj_sizes(path):
    """Vertices and undirected edges of a polygon OBJ file."""
    vertices, edges = 0, set()
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                vertices += 1
            elif parts[0] == "f":
                face = [int(p.split("/")[0]) for p in parts[1:]]
                for a, b in zip(face, face[1:] + face[:1]):
                    edges.add((min(a, b), max(a, b)))
    return vertices, len(edges)


def sigma(result, k):
    """sigma_k (1-based) of a --json experiment, or None where not computed."""
    i = k - 1 - result["first_singular_index"]
    return result["singular_values"][i] if 0 <= i < len(result["singular_values"]) else None


class Dof(unittest.TestCase):
    def test_sparse_agrees_with_dense(self):
        with tempfile.TemporaryDirectory() as tmp:
            mesh = os.path.join(tmp, "c.obj")
            m, n = 6, 9
            run("generate", "cyclide", "--rows", m, "--cols", n, "-o", mesh)
            dense = json.loads(run("dof", mesh, "--method", "dense", "--json").stdout)
            sparse = json.loads(run("dof", mesh, "--method", "sparse", "--json").stdout)
            self.assertEqual(dense["method"], "dense SVD")
            self.assertEqual(sparse["method"], "sparse")
            vertices, _ = obj_sizes(mesh)
            for r in (dense, sparse):
                self.assertEqual(r["unknowns"], 3 * vertices)
                self.assertEqual(r["dof"], 3 + m + n)  # paper sec. 5
                self.assertGreater(r["gap"], 1e4)
                self.assertGreater(r["peak_memory_mib"], 0)
            rank = dense["rank"]
            self.assertEqual(sparse["rank"], rank)
            for k in range(rank - 2, rank + 1):
                self.assertAlmostEqual(sigma(sparse, k) / sigma(dense, k), 1.0, delta=1e-6)
            self.assertLess(sigma(sparse, rank + 1), 1e-8 * sparse["sigma_max"])

    def test_plot_marks_the_gap(self):
        """--plot: blue markers (above the threshold) left of the green gap line and above the orange
        threshold line, red ones (the kernel) right of it and below; read back with VTK's PNG reader."""
        from vtkmodules.vtkIOImage import vtkPNGReader
        from vtkmodules.util.numpy_support import vtk_to_numpy

        with tempfile.TemporaryDirectory() as tmp:
            mesh, png = os.path.join(tmp, "c.obj"), os.path.join(tmp, "spectrum.png")
            run("generate", "cyclide", "--rows", 5, "--cols", 7, "-o", mesh)
            for method in ("dense", "sparse"):
                out = json.loads(run("dof", mesh, "--method", method, "--plot", png, "--json").stdout)
                self.assertEqual(out["dof"], 3 + 5 + 7)
                reader = vtkPNGReader()
                reader.SetFileName(png)
                reader.Update()
                image = reader.GetOutput()
                w, h, _ = image.GetDimensions()
                self.assertEqual((w, h), (900, 540))
                pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3]

                def where(rgb):
                    ys, xs = (abs(pixels.astype(int) - rgb).sum(axis=2) < 10).nonzero()
                    return xs, ys

                bx, by = where((31, 92, 190))
                rx, ry = where((205, 40, 40))
                gx, _ = where((30, 160, 60))
                ox, oy = where((240, 150, 20))
                for xs in (bx, rx, gx, ox):
                    self.assertGreater(len(xs), 0, method)
                self.assertLess(bx.max(), gx.min(), method)
                self.assertGreater(rx.min(), gx.max(), method)
                self.assertGreater(by.min(), oy.max(), method)  # image rows go up from the bottom
                self.assertLess(ry.max(), oy.min(), method)
            os.chmod(tmp, 0o500)
            try:
                p = run("dof", mesh, "--plot", os.path.join(tmp, "no", "x.png"), expect=2)
                self.assertIn("x.png", p.stderr)
            finally:
                os.chmod(tmp, 0o700)

    def test_too_large_experiment_is_skipped(self):
        ring = os.path.join(DATA, "nets", "tower_ring_10x36.obj")
        vertices, edges = obj_sizes(ring)
        # Layer and cyclidic CAS: 3 per vertex; orthogonal CAS: 2 per halfedge.
        limit = 3 * vertices
        self.assertLess(limit, 4 * edges)
        args = ("dof", ring, "--cas", "--method", "sparse", "--max-unknowns", limit)
        out = json.loads(run(*args, "--json").stdout)
        self.assertEqual(len(out["experiments"]), 2)
        self.assertEqual(out["unknowns"], 3 * vertices)
        self.assertEqual(out["dof"], 36 + 10 + 1)  # n+m+1 over a ring of revolution
        self.assertEqual(len(out["skipped"]), 1)
        self.assertIn(f"{4 * edges} unknowns", out["skipped"][0])
        text = run(*args)
        lines = [l for l in (text.stdout + text.stderr).splitlines() if "skipped" in l and "orthogonal" in l]
        self.assertEqual(len(lines), 1, text.stdout + text.stderr)
        # Nothing is too large for the default limit.
        out = json.loads(run("dof", ring, "--cas", "--method", "sparse", "--json").stdout)
        self.assertEqual(len(out["experiments"]), 3)
        self.assertEqual(out["skipped"], [])

    def test_dense_svd_converges_on_the_generic_ring(self):
        # A generic 2x12 ring (--generic-base): n = 12 by the closing-condition count of
        # tests/volume/dof_test.cpp (ClosedRingOfRevolution). With OMP_NUM_THREADS=1 (as Snakemake
        # sets it for its jobs) LAPACK's dgesvd did not converge there and the command exited 3;
        # the dense path must still count it, and agree with the sparse one.
        with tempfile.TemporaryDirectory() as tmp:
            ring = os.path.join(tmp, "ring.obj")
            run("generate", "hyperboloid", "--closed", "--rows", 2, "--cols", 12, "-o", ring)
            env = dict(os.environ, OMP_NUM_THREADS="1")
            for method in ("dense", "sparse"):
                p = run_command(DUPIN, "dof", ring, "--generic-base", "--method", method, "--json", env=env)
                out = json.loads(p.stdout)  # one experiment: the object itself
                self.assertEqual(out["dof"], 12, method)
                self.assertGreater(out["gap"], 1e6, method)
                # the walk to a generic base moved (walk_steps counts the steps that projected back)
                self.assertGreater(out["walk_steps"], 0, method)


if __name__ == "__main__":
    DUPIN, DATA = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1])
