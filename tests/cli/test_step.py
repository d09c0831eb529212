#!/usr/bin/python3
"""STEP export end to end (issue 16), read back by gmsh's Python API (python3-gmsh: its own
OpenCASCADE-based STEP reader) and judged with this file's own geometry:
- `dupin shell` with `outputs.step` on a small design writes shell.step: every cell a volume named
  "layer L cell F" whose mass (gmsh occ.getMass) equals the cell's volume integrated here from the
  volume.json control points and weights (Gauss-Legendre quadrature of the rational Jacobian,
  numpy) to 1e-8 relative; every vertex layer's faces as surfaces named "layer K face F";
- `dupin export cas.json --step`: every surface named "layer 0 face F" evaluated by gmsh at random
  parameters in its bounds equals the cas.json patch F evaluated here (geometry_oracles.patch_point)
  to 1e-9 of the diagonal; every arc "layer 0 edge E" a gmsh Circle through the edge's vertices with
  the radius |w - v| / (2 sin angle(a_vw, w - v)) computed here;
- every rational B-spline weight written in the files (parsed from the STEP text) is positive;
- bad input: exit 2, one line naming the file or option, no STEP file left.
Usage: test_step.py DUPIN_EXECUTABLE"""
import json
import math
import os
import random
import re
import shutil
import sys
import tempfile
import unittest

import numpy as np

from command import load_json as load
from command import run_command
from geometry_oracles import bbox_diagonal as diagonal
from geometry_oracles import patch_point

DUPIN = None

DESIGN = {
    "name": "small STEP test: a Moebius image of a dome, 2 x 3 faces, 2 layers",
    "base": {"generate": {"kind": "dome", "rows": 2, "cols": 3, "radius": 12, "height": 7, "polar": [30, 70],
                          "azimuth": [0, 90], "invert": [13, -21, 17, 25]}},
    "layers": [{"thickness": 0.3}, {"thickness": 0.2}],
    "outputs": {"cas": True, "vtk": False, "vdb": False, "tets": False, "png": False,
                "step": {"what": ["cells", "patches", "arcs"]}},
}


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=120)




def gmsh_read(path):
    """gmsh's model of a STEP file: {dim: {name: [tags]}} with the last component of the XDE label
    path as the name ("Shapes/layer 1 cells/=>[0:1:1:3]/layer 1 cell 0" -> "layer 1 cell 0"), and
    the masses of the volumes by name (gmsh.model.occ.getMass). gmsh 4.8 attaches the names of
    parts that are single edges to no curve (it reports them as 3D labels): arcs are matched by
    their end points instead."""
    import gmsh

    gmsh.model.remove() if gmsh.model.list() else None
    gmsh.model.add(os.path.basename(path))
    gmsh.option.setString("Geometry.OCCTargetUnit", "M")  # the file's unit: no scaling
    gmsh.model.occ.importShapes(path)
    gmsh.model.occ.synchronize()
    named = {1: {}, 2: {}, 3: {}}
    for dim in (1, 2, 3):
        for _, tag in gmsh.model.getEntities(dim):
            name = gmsh.model.getEntityName(dim, tag).split("/")[-1]
            named[dim].setdefault(name, []).append(tag)
    named["mass"] = {name: [gmsh.model.occ.getMass(3, t) for t in tags] for name, tags in named[3].items()}
    return named


BERN = lambda t: np.array([(1 - t) ** 2, 2 * t * (1 - t), t * t])
DBERN = lambda t: np.array([-2 * (1 - t), 2 - 4 * t, 2 * t])


def vtk_ijk_order():
    """VTK_BEZIER_HEXAHEDRON point index of control point (i, j, k) of degree 2 (VTK's own table)."""
    import vtk

    return [vtk.vtkBezierHexahedron.PointIndexFromIJK(i, j, k, [2, 2, 2])
            for k in range(3) for j in range(3) for i in range(3)]


def cell_volume(cell, order, ijk):
    """Volume of a rational triquadratic Bezier cell (volume.json entry, VTK point order):
    Gauss-Legendre quadrature of det(f_u, f_v, f_s), f = N / D, derivatives by the quotient rule."""
    P = np.asarray(cell["control_points"], float)
    W = np.asarray(cell["weights"], float)
    idx = np.array(ijk).reshape(3, 3, 3)  # [k][j][i]
    H = np.zeros((3, 3, 3, 4))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                p = idx[k][j][i]
                H[i, j, k, :3] = W[p] * P[p]
                H[i, j, k, 3] = W[p]
    x, w = np.polynomial.legendre.leggauss(order)
    x, w = 0.5 * (x + 1), 0.5 * w
    B = np.array([BERN(t) for t in x])  # [node][i]
    dB = np.array([DBERN(t) for t in x])
    F = np.einsum("ai,bj,ck,ijkl->abcl", B, B, B, H)
    parts = [np.einsum("ai,bj,ck,ijkl->abcl", *m, H) for m in ((dB, B, B), (B, dB, B), (B, B, dB))]
    D = F[..., 3:]
    d = [(G[..., :3] * D - F[..., :3] * G[..., 3:]) / D ** 2 for G in parts]
    det = np.einsum("abcl,abcl->abc", d[0], np.cross(d[1], d[2]))
    total = np.einsum("a,b,c,abc->", w, w, w, det)
    return abs(total)


def step_weights(path):
    """Every weight of every RATIONAL_B_SPLINE_SURFACE in the STEP text."""
    with open(path) as f:
        text = f.read()
    out = []
    for m in re.finditer(r"RATIONAL_B_SPLINE_SURFACE\s*\(\s*\(((?:\s*\([^()]*\)\s*,?)+)\)\s*\)", text):
        out += [float(x) for x in re.findall(r"[-+0-9.Ee]+", m.group(1))]
    return out, text.count("RATIONAL_B_SPLINE_SURFACE")


class StepFiles(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import gmsh

        cls.tmp = tempfile.mkdtemp(prefix="dupin_step_")
        design = os.path.join(cls.tmp, "design.json")
        with open(design, "w") as f:
            json.dump(DESIGN, f)
        cls.out = os.path.join(cls.tmp, "out")
        cls.shell = run("shell", design, "-o", cls.out)
        cls.cas = load(os.path.join(cls.out, "cas.json"))
        cls.volume = load(os.path.join(cls.out, "volume.json"))
        cls.cas_step = os.path.join(cls.tmp, "cas.step")
        cls.export = run("export", os.path.join(cls.out, "cas.json"), "--step", cls.cas_step, "--what", "patches")
        # Arcs alone: gmsh 4.8 drops free edges from a file that also has faces.
        cls.arcs_step = os.path.join(cls.tmp, "arcs.step")
        run("export", os.path.join(cls.out, "cas.json"), "--step", cls.arcs_step, "--what", "arcs")
        gmsh.initialize()
        gmsh.option.setNumber("General.Terminal", 0)
        cls.shell_model = gmsh_read(os.path.join(cls.out, "shell.step"))
        cls.cas_model = gmsh_read(cls.cas_step)
        cls.arcs = {}  # tag -> (start, end, curvatures at 5 parameters, unit start tangent)
        gmsh_read(cls.arcs_step)
        for _, tag in gmsh.model.getEntities(1):
            if gmsh.model.getType(1, tag) != "Circle":
                continue
            lo, hi = gmsh.model.getParametrizationBounds(1, tag)
            d = np.asarray(gmsh.model.getDerivative(1, tag, [lo[0]]))
            cls.arcs[tag] = (np.asarray(gmsh.model.getValue(1, tag, [lo[0]])),
                             np.asarray(gmsh.model.getValue(1, tag, [hi[0]])),
                             [gmsh.model.getCurvature(1, tag, [s])[0] for s in np.linspace(lo[0], hi[0], 5)],
                             d / np.linalg.norm(d))
        gmsh_read(cls.cas_step)

    @classmethod
    def tearDownClass(cls):
        import gmsh

        gmsh.finalize()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_shell_lists_the_step_file(self):
        self.assertIn("shell.step", self.shell.stdout)
        self.assertIn("STEP", self.export.stdout)

    def test_cells_are_solids_with_the_exact_volumes(self):
        import gmsh

        ijk = vtk_ijk_order()
        cells = self.volume["cells"]
        nf = len(self.cas["faces"])
        self.assertEqual(len(cells), 2 * nf)
        for c, cell in enumerate(cells):
            name = f"layer {c // nf + 1} cell {c % nf}"
            tags = self.shell_model[3].get(name)
            self.assertIsNotNone(tags, name)
            self.assertEqual(len(tags), 1, name)
            exact = cell_volume(cell, 14, ijk)
            self.assertAlmostEqual(exact, cell_volume(cell, 18, ijk), delta=1e-13 * exact)  # converged
            mass = self.shell_model["mass"][name][0]
            self.assertLess(abs(mass - exact), 1e-8 * exact, f"{name}: gmsh {mass} vs {exact}")

    def test_cas_surfaces_are_the_patches(self):
        import gmsh

        rng = random.Random(5)
        diag = diagonal(self.cas["vertices"])
        patches = {p["face"]: p for p in self.cas["patches"]}
        self.assertEqual(len(patches), len(self.cas["faces"]))
        for f, patch in patches.items():
            name = f"layer 0 face {f}"
            tags = self.cas_model[2].get(name)
            self.assertIsNotNone(tags, name)
            area = 0.0
            for tag in tags:
                self.assertEqual(gmsh.model.getType(2, tag), "BSpline surface")
                lo, hi = gmsh.model.getParametrizationBounds(2, tag)
                area += (hi[0] - lo[0]) * (hi[1] - lo[1])
                for _ in range(20):
                    u, v = rng.uniform(lo[0], hi[0]), rng.uniform(lo[1], hi[1])
                    got = gmsh.model.getValue(2, tag, [u, v])
                    want = patch_point(patch, u, v)
                    self.assertLess(math.dist(got, want), 1e-9 * diag, f"{name} at ({u}, {v})")
            self.assertAlmostEqual(area, 1.0, delta=1e-12, msg=name)

    def test_strips_are_the_strip_pieces(self):
        # dupin export --what strips against the pieces of dupin strips' strips.json, evaluated here
        # from their homogeneous control points, on gmsh's surfaces found by name.
        import gmsh

        cas_json = os.path.join(self.out, "cas.json")
        strips_dir = os.path.join(self.tmp, "strips_u")
        run("strips", cas_json, "--family", "u", "-o", strips_dir)
        pieces = load(os.path.join(strips_dir, "strips.json"))["pieces"]
        self.assertGreater(len(pieces), 0)
        step = os.path.join(self.tmp, "strips.step")
        run("export", cas_json, "--step", step, "--what", "strips", "--family", "u")
        model = gmsh_read(step)
        diag = diagonal(self.cas["vertices"])
        rng = random.Random(9)

        def piece_point(h, u, v):
            bu, bv = BERN(u), BERN(v)
            x = sum(bu[i] * bv[j] * np.asarray(h[i + 3 * j]) for i in range(3) for j in range(3))
            return x[:3] / x[3]

        for piece in pieces:
            name = f"strips u strip {piece['strip']} edge {piece['edge']} face {piece['face']}"
            tags = model[2].get(name)
            self.assertIsNotNone(tags, name)
            area = 0.0
            for tag in tags:
                lo, hi = gmsh.model.getParametrizationBounds(2, tag)
                area += (hi[0] - lo[0]) * (hi[1] - lo[1])
                for _ in range(10):
                    u, v = rng.uniform(lo[0], hi[0]), rng.uniform(lo[1], hi[1])
                    got = gmsh.model.getValue(2, tag, [u, v])
                    self.assertLess(math.dist(got, piece_point(piece["homogeneous"], u, v)), 1e-9 * diag, name)
            self.assertAlmostEqual(area, 1.0, delta=1e-12, msg=name)
        self.assertEqual(sum(len(t) > 0 for n, t in model[2].items() if n.startswith("strips u ")), len(pieces))
        gmsh_read(self.cas_step)  # leave the model the other tests expect

    def test_shell_vertex_layers_are_named_surfaces(self):
        nf = len(self.cas["faces"])
        for k in range(3):
            for f in range(nf):
                self.assertIn(f"layer {k} face {f}", self.shell_model[2])

    def test_arcs_are_circles_of_the_exact_radius(self):
        verts = self.cas["vertices"]
        diag = diagonal(verts)
        self.assertEqual(len(self.arcs), len(self.cas["edges"]))
        for e, edge in enumerate(self.cas["edges"]):
            a, b = np.asarray(verts[edge["v"]]), np.asarray(verts[edge["w"]])
            match = [arc for arc in self.arcs.values()
                     if np.linalg.norm(arc[0] - a) < 1e-12 * diag and np.linalg.norm(arc[1] - b) < 1e-12 * diag]
            self.assertEqual(len(match), 1, f"edge {e}: {len(match)} circles from v to w")
            _, _, curvatures, tangent = match[0]
            t = np.asarray(edge["a_vw"]) / np.linalg.norm(edge["a_vw"])
            chord = b - a
            sin_alpha = np.linalg.norm(np.cross(t, chord / np.linalg.norm(chord)))
            radius = np.linalg.norm(chord) / (2 * sin_alpha)
            for kappa in curvatures:
                self.assertAlmostEqual(1.0 / kappa, radius, delta=1e-10 * radius, msg=f"edge {e}")
            self.assertLess(np.linalg.norm(tangent - t), 1e-10, f"edge {e}: start tangent is not a_vw")

    def test_every_weight_in_the_files_is_positive(self):
        for path in (self.cas_step, os.path.join(self.out, "shell.step")):
            weights, surfaces = step_weights(path)
            self.assertGreater(surfaces, 0)
            self.assertEqual(len(weights), 9 * surfaces, path)
            self.assertGreater(min(weights), 0.0, path)


class BadInput(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="dupin_step_bad_")
        self.step = os.path.join(self.tmp, "x.step")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def refused(self, *args, mention):
        p = run("export", *args, "--step", self.step, expect=2)
        lines = p.stderr.strip().splitlines()
        self.assertEqual(len(lines), 1, p.stderr)
        self.assertIn(mention, lines[0])
        self.assertFalse(os.path.exists(self.step))
        self.assertEqual([f for f in os.listdir(self.tmp) if f != os.path.basename(self.step) and f.endswith("step")
                          or "tmp" in f], [])
        return lines[0]

    def test_garbage_and_wrong_files(self):
        garbage = os.path.join(self.tmp, "garbage.json")
        with open(garbage, "w") as f:
            f.write("{not json")
        self.refused(garbage, mention="garbage.json")
        other = os.path.join(self.tmp, "other.json")
        with open(other, "w") as f:
            json.dump({"format": "something.else"}, f)
        self.refused(other, mention="other.json")
        self.refused(os.path.join(self.tmp, "missing.json"), mention="missing.json")

    def test_what_words(self):
        cas = os.path.join(self.tmp, "cas")
        mesh = os.path.join(self.tmp, "dome.obj")
        run("generate", "dome", "--rows", "2", "--cols", "2", "-o", mesh)
        run("cas", mesh, "-o", cas)
        cas_json = os.path.join(cas, "cas.json")
        line = self.refused(cas_json, "--what", "patches,supports", mention="supports")
        self.assertIn("patches, cells, arcs, strips", line)
        self.refused(cas_json, "--what", "strips", "--family", "w", mention="w")
        self.refused(cas_json, "--what", "banana", mention="banana")
        self.refused(cas_json, "--what", "cells", mention="cas.json")


if __name__ == "__main__":
    DUPIN = sys.argv.pop(1)
    unittest.main()
