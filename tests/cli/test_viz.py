#!/usr/bin/python3
"""End-to-end tests of dupin's VTK files and pictures, read back with independent readers
(python3-vtk9; ParaView's pvbatch for the ParaView class).

Usage: test_viz.py --dupin DUPIN --write-viz WRITE_VIZ [--xvfb-run XVFB_RUN]
                   [--pvbatch PVBATCH --paraview-python DIR] [unittest names...]
A structure is built through the CLI (generate, cas, volume); write_viz (tests/viz) writes
cells.vtu, cells_linear.vtu and layers.vtm from its volume.json, as `dupin shell` will.
Nothing here passes by being skipped: a class that cannot run (xvfb-run, pvbatch or ParaView's
Python modules missing) fails the run; tools/scripts/install-deps.sh (run by make test) provides them."""
import argparse
import json
import math
import os
import random
import shutil
import sys
import tempfile
import time

from command import run_command, xvfb_prefix
import unittest

from geometry_oracles import circle_distance, cross, dot, norm, sub

ARGS = None
TIMINGS = {}


def run(command, *args, expect=0, env=None, timeout=300):
    return run_command(command, *args, expect=expect, timeout=timeout, env=env)


def dupin(*args, **kw):
    return run(ARGS.dupin, *args, **kw)


def xvfb(*args, **kw):
    """Runs a command under a virtual X display (Debian's VTK renders through GLX only)."""
    return run(*xvfb_prefix(ARGS.xvfb_run), *args, **kw)










def bernstein(t):
    return [(1 - t) ** 2, 2 * t * (1 - t), t * t]


# VTK_HEXAHEDRON corner order in parameter space (the order of volume.json cells[].vertices).
HEX_CORNERS = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]


def distance_to_cell(cell, x, nominal):
    """Distance from x to the exact cell near the parameters `nominal`: the coordinates that are 0
    or 1 (the point is on the cell's face, arc or corner there) stay fixed, the others are found by
    Gauss-Newton with central-difference derivatives."""
    free = [a for a in range(3) if 0.0 < nominal[a] < 1.0]
    p = list(nominal)
    h = 1e-6
    for _ in range(30):
        r = sub(cell.point(*p), x)
        if not free:
            break
        cols = []
        for a in free:
            lo, hi = list(p), list(p)
            lo[a] -= h
            hi[a] += h
            cols.append([(b - c) / (2 * h) for b, c in zip(cell.point(*hi), cell.point(*lo))])
        # normal equations (len(free) <= 3 unknowns), solved by Cramer / elimination
        n = len(cols)
        A = [[dot(cols[i], cols[j]) for j in range(n)] for i in range(n)]
        b = [-dot(cols[i], r) for i in range(n)]
        for i in range(n):  # Gaussian elimination, no pivoting needed (A is SPD)
            for j in range(i + 1, n):
                f = A[j][i] / A[i][i]
                for c in range(i, n):
                    A[j][c] -= f * A[i][c]
                b[j] -= f * b[i]
        step = [0.0] * n
        for i in reversed(range(n)):
            step[i] = (b[i] - sum(A[i][c] * step[c] for c in range(i + 1, n))) / A[i][i]
        for a, d in zip(free, step):
            p[a] += d
        if max(abs(d) for d in step) < 1e-13:
            break
    return norm(sub(cell.point(*p), x))


class Exact:
    """dupin's exact cell from volume.json (control points and weights in VTK_BEZIER_HEXAHEDRON
    point order), evaluated here with the rational triquadratic Bernstein formula."""

    def __init__(self, cell):
        import vtk
        self.x, self.w = cell["control_points"], cell["weights"]
        self.index = {(i, j, k): vtk.vtkHigherOrderHexahedron.PointIndexFromIJK(i, j, k, [2, 2, 2])
                      for i in range(3) for j in range(3) for k in range(3)}

    def point(self, u, v, s):
        bu, bv, bs = bernstein(u), bernstein(v), bernstein(s)
        num, den = [0.0, 0.0, 0.0], 0.0
        for (i, j, k), n in self.index.items():
            c = self.w[n] * bu[i] * bv[j] * bs[k]
            den += c
            for a in range(3):
                num[a] += c * self.x[n][a]
        return [x / den for x in num]

    def face_control_points(self, axis, value):
        return [self.x[n] for ijk, n in self.index.items() if ijk[axis] == 2 * value]


def vtk_point(cell, u, v, s=0.0):
    x = [0.0, 0.0, 0.0]
    import vtk
    cell.EvaluateLocation(vtk.reference(0), [u, v, s], x, [0.0] * cell.GetNumberOfPoints())
    return x


def cell_of(grid, cid):
    """A copy of cell cid (grid.GetCell(cid) returns one object that the next call overwrites)."""
    import vtk
    cell = vtk.vtkGenericCell()
    grid.GetCell(cid, cell)
    return cell


def read_vtu(path):
    import vtk
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def read_png(path):
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy
    r = vtk.vtkPNGReader()
    r.SetFileName(path)
    r.Update()
    img = r.GetOutput()
    dims = img.GetDimensions()
    pixels = vtk_to_numpy(img.GetPointData().GetScalars())
    return dims, pixels


def png_summary(path):
    """(width, height, distinct colours, fraction of pixels differing from the corner pixel)."""
    import numpy as np
    dims, px = read_png(path)
    px = px[:, :3]
    colours = len(np.unique(px.view([("", px.dtype)] * 3)))
    background = px[0]
    drawn = float(np.mean(np.any(px != background, axis=1)))
    return dims[0], dims[1], colours, drawn


class Structure:
    """Built once: dome -> CAS -> 2 constant layers -> VTK files."""
    tmp = None

    @classmethod
    def build(cls):
        if cls.tmp:
            return cls
        cls.tmp = tempfile.mkdtemp(prefix="dupin_viz_")
        net = os.path.join(cls.tmp, "roof.obj")
        dupin("generate", "dome", "--rows", 5, "--cols", 7, "--invert", "13,-21,17,25", "-o", net)
        cls.cas_dir = os.path.join(cls.tmp, "D")
        dupin("cas", net, "-o", cls.cas_dir)
        cls.vol_dir = os.path.join(cls.tmp, "V")
        dupin("volume", os.path.join(cls.cas_dir, "cas.json"), "--layers", 2, "--thickness", "0.3,0.2", "-o",
              cls.vol_dir)
        cls.volume_json = os.path.join(cls.vol_dir, "volume.json")
        with open(cls.volume_json) as f:
            cls.doc = json.load(f)
        cls.out = os.path.join(cls.tmp, "out")
        t0 = time.time()
        run(ARGS.write_viz, cls.volume_json, cls.out)
        TIMINGS["write cells.vtu + cells_linear.vtu + layers.vtm"] = time.time() - t0
        cls.diag = cls.doc["metrics"]["bounding_box_diagonal"]
        return cls

    @classmethod
    def clean(cls):
        if cls.tmp:
            shutil.rmtree(cls.tmp, ignore_errors=True)
            cls.tmp = None


CELL_ARRAYS = ("layer", "face", "volume", "orthogonality_error", "circularity_error", "thickness",
               "iso_curve_circularity", "umbilic")


class VizFiles(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        s = Structure.build()
        cls.s = s
        cls.doc, cls.diag = s.doc, s.diag
        cls.grid = read_vtu(os.path.join(s.out, "cells.vtu"))
        cls.exact = [Exact(c) for c in cls.doc["cells"]]

    def test_cells_are_rational_bezier_hexahedra_with_named_arrays(self):
        g, cells = self.grid, self.doc["cells"]
        self.assertEqual(g.GetNumberOfCells(), len(cells))
        self.assertEqual(len(cells), 2 * 5 * 7)
        self.assertEqual(g.GetPoints().GetDataType(), 11)  # VTK_DOUBLE
        weights = g.GetPointData().GetRationalWeights()
        degrees = g.GetCellData().GetHigherOrderDegrees()
        self.assertIsNotNone(weights, "RationalWeights must be set as the attribute")
        self.assertIsNotNone(degrees, "HigherOrderDegrees must be set as the attribute")
        for name in CELL_ARRAYS:
            self.assertIsNotNone(g.GetCellData().GetArray(name), name)
        keys = {"volume": "volume", "orthogonality_error": "orthogonality_error",
                "circularity_error": "circularity_error", "thickness": "thickness"}
        for cid, c in enumerate(cells):
            self.assertEqual(g.GetCellType(cid), 79)  # VTK_BEZIER_HEXAHEDRON
            self.assertEqual(degrees.GetTuple3(cid), (2.0, 2.0, 2.0))
            self.assertEqual(g.GetCellData().GetArray("layer").GetValue(cid), c["layer"])
            self.assertEqual(g.GetCellData().GetArray("face").GetValue(cid), c["face"])
            for array, key in keys.items():
                a, b = g.GetCellData().GetArray(array).GetValue(cid), c[key]
                self.assertLessEqual(abs(a - b), 1e-9 * max(1.0, abs(b)), (array, cid))
            # the 27 control points and weights are dupin's, in VTK order
            ids = g.GetCell(cid).GetPointIds()
            for n in range(27):
                pid = ids.GetId(n)
                self.assertLess(norm(sub(g.GetPoint(pid), c["control_points"][n])), 1e-13 * self.diag)
                self.assertAlmostEqual(weights.GetValue(pid), c["weights"][n], delta=1e-14 * abs(c["weights"][n]))

    def test_vtk_evaluation_matches_the_exact_cells_and_is_triply_orthogonal(self):
        rng = random.Random(11)
        worst, worst_cos = 0.0, 0.0
        for cid, exact in enumerate(self.exact):
            cell = cell_of(self.grid, cid)
            for k, uvs in enumerate(HEX_CORNERS):
                corner = self.doc["vertices"][self.doc["cells"][cid]["vertices"][k]]
                self.assertLess(norm(sub(vtk_point(cell, *uvs), corner)), 1e-9 * self.diag)
            for _ in range(4):
                uvs = [rng.random() for _ in range(3)]
                d = norm(sub(vtk_point(cell, *uvs), exact.point(*uvs)))
                worst = max(worst, d)
            u, v, s, h = rng.uniform(0.1, 0.9), rng.uniform(0.1, 0.9), rng.uniform(0.1, 0.9), 1e-5
            fu = sub(vtk_point(cell, u + h, v, s), vtk_point(cell, u - h, v, s))
            fv = sub(vtk_point(cell, u, v + h, s), vtk_point(cell, u, v - h, s))
            fs = sub(vtk_point(cell, u, v, s + h), vtk_point(cell, u, v, s - h))
            for a, b in ((fu, fv), (fu, fs), (fv, fs)):
                worst_cos = max(worst_cos, abs(dot(a, b)) / (norm(a) * norm(b)))
        self.assertLess(worst, 1e-9 * self.diag)
        self.assertLess(worst_cos, 1e-6)

    def test_linear_cells_form_a_conforming_mesh_of_exact_points(self):
        """cells_linear.vtu is one conforming hexahedral mesh (issue 13): no duplicate points, every
        quad shared by two hexahedra except those on the structure's boundary (k^2 per boundary face
        of the exact cells, counted here from volume.json), and every point lies on every exact cell
        that uses it (Gauss-Newton on the cell's rational Bernstein form, evaluated here from its
        control points); the points a cell reaches first are its exact points at (i/2, j/2, l/2)."""
        k = 2
        lin = read_vtu(os.path.join(self.s.out, "cells_linear.vtu"))
        cells = self.doc["cells"]
        n = len(cells)
        self.assertEqual(lin.GetNumberOfCells(), k ** 3 * n)
        for name in CELL_ARRAYS + ("cell",):
            self.assertIsNotNone(lin.GetCellData().GetArray(name), name)
        # No two points at the same place.
        keys = {tuple(round(x / (1e-9 * self.diag)) for x in lin.GetPoint(p)) for p in range(lin.GetNumberOfPoints())}
        self.assertEqual(len(keys), lin.GetNumberOfPoints())
        # Quads of the linear mesh: used once on the boundary, twice inside.
        quads = {}
        hex_faces = ((0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7))
        for q in range(lin.GetNumberOfCells()):
            ids = cell_of(lin, q).GetPointIds()
            for fc in hex_faces:
                key = tuple(sorted(ids.GetId(i) for i in fc))
                quads[key] = quads.get(key, 0) + 1
        self.assertLessEqual(max(quads.values()), 2)
        exact_faces = {}
        for c in cells:
            vid = c["vertices"]
            for fc in hex_faces:
                key = tuple(sorted(vid[i] for i in fc))
                exact_faces[key] = exact_faces.get(key, 0) + 1
        boundary = sum(1 for x in exact_faces.values() if x == 1)
        self.assertEqual(sum(1 for x in quads.values() if x == 1), k * k * boundary)
        # Every point on the exact cells that use it.
        parent = lin.GetCellData().GetArray("cell")
        worst_on_cell, worst_own, owned = 0.0, 0.0, 0
        seen = set()
        for q in range(lin.GetNumberOfCells()):
            c = parent.GetValue(q)
            self.assertEqual(c, q // k ** 3)
            self.assertEqual(lin.GetCellType(q), 12)  # VTK_HEXAHEDRON
            self.assertEqual(lin.GetCellData().GetArray("layer").GetValue(q), cells[c]["layer"])
            cell = cell_of(self.grid, c)
            sub_index = q % k ** 3
            i, j, l = sub_index % k, (sub_index // k) % k, sub_index // (k * k)
            ids = cell_of(lin, q).GetPointIds()
            for m, (dx, dy, dz) in enumerate(HEX_CORNERS):
                pid = ids.GetId(m)
                x = lin.GetPoint(pid)
                if pid not in seen:  # first reached by this cell: its own exact point
                    seen.add(pid)
                    owned += 1
                    uvs = ((i + dx) / k, (j + dy) / k, (l + dz) / k)
                    worst_own = max(worst_own, norm(sub(x, vtk_point(cell, *uvs))))
                nominal = [(i + dx) / k, (j + dy) / k, (l + dz) / k]
                worst_on_cell = max(worst_on_cell, distance_to_cell(Exact(cells[c]), x, nominal))
        self.assertEqual(owned, lin.GetNumberOfPoints())
        self.assertLess(worst_own, 1e-9 * self.diag)
        self.assertLess(worst_on_cell, 1e-8 * self.diag)

    def neighbours(self):
        """Pairs of cells sharing a face: (a, b, shared vertex ids)."""
        cells = self.doc["cells"]
        sets = [set(c["vertices"]) for c in cells]
        for a in range(len(cells)):
            for b in range(a + 1, len(cells)):
                common = sets[a] & sets[b]
                if len(common) == 4:
                    yield a, b, common

    def face_of(self, cid, common):
        """(axis, value, {vertex id: (p, q) face parameters}) of the face of cell cid on `common`."""
        verts = self.doc["cells"][cid]["vertices"]
        for axis in range(3):
            for value in (0, 1):
                corners = {verts[k]: tuple(x for a, x in enumerate(uvs) if a != axis)
                           for k, uvs in enumerate(HEX_CORNERS) if uvs[axis] == value}
                if set(corners) == common:
                    return axis, value, corners
        raise AssertionError(f"cell {cid} has no face on {common}")

    @staticmethod
    def lift(axis, value, p, q):
        x = [p, q]
        x.insert(axis, float(value))
        return x

    def project(self, cell, axis, value, target, start):
        """Gauss-Newton foot point of `target` on the face of a VTK cell; returns the distance."""
        p, q = start
        h = 1e-6
        for _ in range(30):
            x = vtk_point(cell, *self.lift(axis, value, p, q))
            r = sub(x, target)
            xp = sub(vtk_point(cell, *self.lift(axis, value, p + h, q)), x)
            xq = sub(vtk_point(cell, *self.lift(axis, value, p, q + h)), x)
            jp, jq = [c / h for c in xp], [c / h for c in xq]
            a11, a12, a22 = dot(jp, jp), dot(jp, jq), dot(jq, jq)
            b1, b2 = -dot(jp, r), -dot(jq, r)
            det = a11 * a22 - a12 * a12
            dp, dq = (a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det
            p, q = min(max(p + dp, -0.01), 1.01), min(max(q + dq, -0.01), 1.01)
            if abs(dp) + abs(dq) < 1e-14:
                break
        return norm(sub(vtk_point(cell, *self.lift(axis, value, p, q)), target))

    def test_shared_faces_of_neighbouring_cells_coincide(self):
        rng = random.Random(5)
        pairs = list(self.neighbours())
        # 35 vertical neighbours (one per face) and 58 horizontal per layer on the 5 x 7 grid
        self.assertEqual(len(pairs), 35 + 2 * (5 * 6 + 4 * 7))
        worst_geometry, worst_points = 0.0, 0.0
        for a, b, common in pairs:
            fa, fb = self.face_of(a, common), self.face_of(b, common)
            ca, cb = cell_of(self.grid, a), cell_of(self.grid, b)
            for _ in range(3):
                p, q = rng.random(), rng.random()
                x = vtk_point(ca, *self.lift(fa[0], fa[1], p, q))
                # start on b at the parameters of the bilinear map that matches the corners
                start = [0.0, 0.0]
                for vid, (cp, cq) in fa[2].items():
                    w = (p if cp else 1 - p) * (q if cq else 1 - q)
                    start = [start[0] + w * fb[2][vid][0], start[1] + w * fb[2][vid][1]]
                worst_geometry = max(worst_geometry, self.project(cb, fb[0], fb[1], x, start))
            # the same exact patch: the 9 control points coincide as sets (weights may differ by a
            # reparametrization)
            pa = self.exact[a].face_control_points(fa[0], fa[1])
            pb = self.exact[b].face_control_points(fb[0], fb[1])
            for x in pa:
                worst_points = max(worst_points, min(norm(sub(x, y)) for y in pb))
        self.assertLess(worst_geometry, 1e-9 * self.diag)
        self.assertLess(worst_points, 1e-9 * self.diag)

    def test_layers_vtm_has_named_blocks_with_exact_patches_arcs_and_frames(self):
        import vtk
        r = vtk.vtkXMLMultiBlockDataReader()
        r.SetFileName(os.path.join(self.s.out, "layers.vtm"))
        r.Update()
        root = r.GetOutput()
        L, F, N = self.doc["num_layers"], len(self.doc["faces"]), len(self.doc["layers"][0])
        self.assertEqual(root.GetNumberOfBlocks(), L + 2)
        name = lambda mb, i: mb.GetMetaData(i).Get(vtk.vtkCompositeDataSet.NAME())
        self.assertEqual([name(root, i) for i in range(L + 2)],
                         [f"layer_{k}" for k in range(L + 1)] + ["vertical_arcs"])
        rng = random.Random(2)
        for k in range(L + 1):
            layer = root.GetBlock(k)
            self.assertEqual([name(layer, i) for i in range(layer.GetNumberOfBlocks())], ["patches", "arcs", "nodes"])
            patches, arcs, nodes = (layer.GetBlock(i) for i in range(3))
            # patches: rational Bezier quads on the cells' bottom (layer 0) / top faces
            self.assertEqual(patches.GetNumberOfCells(), F)
            self.assertIsNotNone(patches.GetPointData().GetRationalWeights())
            self.assertIsNotNone(patches.GetCellData().GetHigherOrderDegrees())
            for a in ("face", "cell_below", "circularity", "umbilic"):
                self.assertIsNotNone(patches.GetCellData().GetArray(a), a)
            for f in range(0, F, 3):
                self.assertEqual(patches.GetCellType(f), 77)  # VTK_BEZIER_QUADRILATERAL
                cid = f if k == 0 else (k - 1) * F + f
                value = 0 if k == 0 else 1
                self.assertEqual(patches.GetCellData().GetArray("cell_below").GetValue(f), -1 if k == 0 else cid)
                for _ in range(2):
                    u, v = rng.random(), rng.random()
                    x = vtk_point(cell_of(patches, f), u, v)
                    self.assertLess(self.project(cell_of(self.grid, cid), 2, value, x, (u, v)),
                                    1e-9 * self.diag)
            # nodes: the layer's vertices with their frames
            self.assertEqual(nodes.GetNumberOfPoints(), N)
            for a in ("e1", "e2", "normal", "vertex"):
                self.assertIsNotNone(nodes.GetPointData().GetArray(a), a)
            for v in range(N):
                gid = self.doc["layers"][k][v]
                self.assertEqual(nodes.GetPointData().GetArray("vertex").GetValue(v), gid)
                self.assertLess(norm(sub(nodes.GetPoint(v), self.doc["vertices"][gid])), 1e-12 * self.diag)
                for axis, a in enumerate(("e1", "e2", "normal")):
                    self.assertLess(norm(sub(nodes.GetPointData().GetArray(a).GetTuple3(v),
                                             self.doc["frames"][gid][axis])), 1e-12)
            # arcs: rational Bezier curves between the layer's vertices, each on a patch boundary
            self.assertGreaterEqual(arcs.GetNumberOfCells(), len(self.doc["base_edges"]))
            self.assertIsNotNone(arcs.GetCellData().GetArray("edge"))
            self.assertIsNotNone(arcs.GetCellData().GetArray("radius"))
            ends = {}
            for c in range(arcs.GetNumberOfCells()):
                self.assertEqual(arcs.GetCellType(c), 75)  # VTK_BEZIER_CURVE
                e = arcs.GetCellData().GetArray("edge").GetValue(c)
                ends.setdefault(e, []).append(c)
            self.assertEqual(len(ends), len(self.doc["base_edges"]))
            for e, pieces in list(ends.items())[::4]:
                p0 = vtk_point(cell_of(arcs, pieces[0]), 0.0, 0)
                p1 = vtk_point(cell_of(arcs, pieces[-1]), 1.0, 0)
                be = self.doc["base_edges"][e]
                ends_ids = {self.doc["layers"][k][be["v"]], self.doc["layers"][k][be["w"]]}
                got = sorted(min(range(len(self.doc["vertices"])), key=lambda i: norm(sub(self.doc["vertices"][i], p)))
                             for p in (p0, p1))
                self.assertEqual(set(got), ends_ids)
                # the arc lies on the circle of the corresponding cell edge
                edge = self.edge_curve(k, ends_ids)
                probe = [edge(t) for t in (0.0, 0.5, 1.0)]
                dense = [edge(t / 20) for t in range(21)]
                chord = norm(sub(probe[0], probe[2]))
                for x in (vtk_point(cell_of(arcs, c), t, 0) for c in pieces for t in (0.3, 0.7)):
                    self.assertLess(circle_distance(*probe, x), 1e-9 * self.diag)
                    # on the edge's arc, not on the rest of its circle
                    self.assertLess(min(norm(sub(x, y)) for y in dense), 0.2 * chord)
        vertical = root.GetBlock(L + 1)
        self.assertGreaterEqual(vertical.GetNumberOfCells(), L * N)
        for a in ("vertex", "layer", "radius", "thickness"):
            self.assertIsNotNone(vertical.GetCellData().GetArray(a), a)
        for c in range(0, vertical.GetNumberOfCells(), 5):
            self.assertEqual(vertical.GetCellType(c), 75)
            v = vertical.GetCellData().GetArray("vertex").GetValue(c)
            k = vertical.GetCellData().GetArray("layer").GetValue(c)
            probe = self.vertical_circle(k, v)
            for t in (0.25, 0.5, 0.75):
                self.assertLess(circle_distance(*probe, vtk_point(cell_of(vertical, c), t, 0)), 1e-9 * self.diag)
            lay = self.doc["layers"]
            chord = norm(sub(self.doc["vertices"][lay[k][v]], self.doc["vertices"][lay[k - 1][v]]))
            self.assertAlmostEqual(vertical.GetCellData().GetArray("thickness").GetValue(c), chord, delta=1e-12)

    def edge_curve(self, k, ends_ids):
        """The cell edge between two vertices of vertex layer k, as t -> VTK's point of the cell."""
        for cid, c in enumerate(self.doc["cells"]):
            if c["layer"] not in (k, k + 1):  # layer k (1 .. L) lies between vertex layers k - 1 and k
                continue
            for a in range(8):
                for b in range(8):
                    if {c["vertices"][a], c["vertices"][b]} == ends_ids and a < b:
                        pa, pb = HEX_CORNERS[a], HEX_CORNERS[b]
                        if sum(x != y for x, y in zip(pa, pb)) != 1:
                            continue
                        cell = cell_of(self.grid, cid)
                        return lambda t: vtk_point(cell, *[x + t * (y - x) for x, y in zip(pa, pb)])
        raise AssertionError(f"no cell edge between {ends_ids}")

    def vertical_circle(self, k, v):
        """Three points of the vertical cell edge of layer k (1 .. L) at vertex v: from vertex layer
        k - 1 to vertex layer k."""
        lower = self.doc["layers"][k - 1][v]
        for cid, c in enumerate(self.doc["cells"]):
            if c["layer"] == k and lower in c["vertices"][:4]:
                pa = HEX_CORNERS[c["vertices"].index(lower)]
                cell = cell_of(self.grid, cid)
                return [vtk_point(cell, pa[0], pa[1], t) for t in (0.0, 0.5, 1.0)]
        raise AssertionError(f"no cell above vertex {v} of layer {k}")

    def test_layer_arrays_number_the_layers_from_one(self):
        """Layer k (1 .. L, as in the shell summary and the VDB grids layer_1 .. layer_L) lies between
        vertex layers k - 1 and k: checked on the corners VTK evaluates, against volume.json's
        vertex layers."""
        L, diag = self.doc["num_layers"], self.diag
        vertex_layer = {}
        for k, ids in enumerate(self.doc["layers"]):
            for i in ids:
                vertex_layer[i] = k

        def nearest_vertex_layer(x):
            i = min(range(len(self.doc["vertices"])), key=lambda j: norm(sub(self.doc["vertices"][j], x)))
            self.assertLess(norm(sub(self.doc["vertices"][i], x)), 1e-9 * diag)
            return vertex_layer[i]

        layer = self.grid.GetCellData().GetArray("layer")
        values = [layer.GetValue(c) for c in range(self.grid.GetNumberOfCells())]
        self.assertEqual(sorted(set(values)), list(range(1, L + 1)))
        self.assertEqual([c["layer"] for c in self.doc["cells"]], values)  # volume.json says the same
        for cid in range(0, self.grid.GetNumberOfCells(), 3):
            cell = cell_of(self.grid, cid)
            self.assertEqual(nearest_vertex_layer(vtk_point(cell, 0.0, 0.0, 0.0)), values[cid] - 1)
            self.assertEqual(nearest_vertex_layer(vtk_point(cell, 1.0, 1.0, 1.0)), values[cid])
        lin = read_vtu(os.path.join(self.s.out, "cells_linear.vtu"))
        parent, lin_layer = lin.GetCellData().GetArray("cell"), lin.GetCellData().GetArray("layer")
        for q in range(lin.GetNumberOfCells()):
            self.assertEqual(lin_layer.GetValue(q), values[parent.GetValue(q)])
        import vtk
        r = vtk.vtkXMLMultiBlockDataReader()
        r.SetFileName(os.path.join(self.s.out, "layers.vtm"))
        r.Update()
        vertical = r.GetOutput().GetBlock(L + 1).GetCellData().GetArray("layer")
        self.assertEqual(sorted({vertical.GetValue(c) for c in range(vertical.GetNumberOfTuples())}),
                         list(range(1, L + 1)))

    def test_vtm_is_written_atomically_over_an_old_one(self):
        out = self.s.out
        before = sorted(os.listdir(out))
        run(ARGS.write_viz, self.s.volume_json, out)  # again, over the existing files
        self.assertEqual(sorted(os.listdir(out)), before)  # no temporary or old folder left
        self.assertEqual(sorted(os.listdir(out)), ["cells.vtu", "cells_linear.vtu", "layers", "layers.vtm"])
        with open(os.path.join(out, "layers.vtm")) as f:
            text = f.read()
        for piece in sorted(os.listdir(os.path.join(out, "layers"))):
            self.assertIn(f'file="layers/{piece}"', text)


class VizRender(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not ARGS.xvfb_run:
            raise unittest.SkipTest("xvfb-run not found")
        cls.s = Structure.build()

    def render(self, source, png, *extra):
        t0 = time.time()
        p = xvfb(ARGS.dupin, "render", source, "-o", png, *extra)
        TIMINGS[f"render {os.path.basename(source)} {' '.join(extra)}".strip()] = time.time() - t0
        return p

    def check_picture(self, png, width, height, least=0.05):
        w, h, colours, drawn = png_summary(png)
        self.assertEqual((w, h), (width, height))
        self.assertGreater(colours, 50, "a blank or flat picture")
        self.assertGreater(drawn, least, "almost nothing drawn")
        self.assertLess(drawn, 0.95, "no background visible: camera too close?")

    def test_render_volume_json(self):
        png = os.path.join(self.s.tmp, "volume.png")
        p = self.render(self.s.volume_json, png, "--size", "800x600")
        self.assertIn("wrote", p.stdout)
        self.check_picture(png, 800, 600)
        png2 = os.path.join(self.s.tmp, "volume_orth.png")
        self.render(self.s.volume_json, png2, "--size", "640x480", "--metric", "orthogonality_error")
        self.check_picture(png2, 640, 480)

    def test_render_cas_json_and_vtk_files(self):
        for source in (os.path.join(self.s.cas_dir, "cas.json"), os.path.join(self.s.out, "cells.vtu"),
                       os.path.join(self.s.out, "cells_linear.vtu"), os.path.join(self.s.out, "layers.vtm"),
                       os.path.join(self.s.cas_dir, "cas_arcs.vtu")):
            with self.subTest(source=source):
                png = os.path.join(self.s.tmp, os.path.basename(source) + ".png")
                self.render(source, png, "--size", "640x480")
                self.check_picture(png, 640, 480, least=0.01 if source.endswith("arcs.vtu") else 0.05)

    def test_render_meshes_of_network_and_circularize(self):
        """The quad meshes dupin writes (OBJ; the same mesh as OFF and PLY, written here): the faces
        shaded and their edges drawn."""
        obj = os.path.join(self.s.tmp, "circular.obj")
        dupin("circularize", os.path.join(self.s.tmp, "roof.obj"), "-o", obj)
        vertices, faces = [], []
        with open(obj) as f:
            for line in f:
                t = line.split()
                if t and t[0] == "v":
                    vertices.append([float(x) for x in t[1:4]])
                elif t and t[0] == "f":
                    faces.append([int(x.split("/")[0]) - 1 for x in t[1:]])
        self.assertTrue(faces and all(len(q) == 4 for q in faces))
        off, ply = os.path.join(self.s.tmp, "circular.off"), os.path.join(self.s.tmp, "circular.PLY")
        with open(off, "w") as f:
            f.write(f"OFF\n{len(vertices)} {len(faces)} 0\n")
            f.writelines(" ".join(map(repr, v)) + "\n" for v in vertices)
            f.writelines(f"4 {' '.join(map(str, q))}\n" for q in faces)
        with open(ply, "w") as f:
            f.write(f"ply\nformat ascii 1.0\nelement vertex {len(vertices)}\nproperty double x\n"
                    f"property double y\nproperty double z\nelement face {len(faces)}\n"
                    "property list uchar int vertex_indices\nend_header\n")
            f.writelines(" ".join(map(repr, v)) + "\n" for v in vertices)
            f.writelines(f"4 {' '.join(map(str, q))}\n" for q in faces)
        import numpy as np
        for source, size in ((obj, (640, 480)), (off, (500, 400)), (ply, (320, 320))):
            with self.subTest(source=source):
                png = source + ".png"
                p = self.render(source, png, "--size", f"{size[0]}x{size[1]}")
                self.assertIn(f"{len(faces)} surface", p.stdout)
                self.check_picture(png, *size)
                # edges: pixels near the edge colour (41, 43, 56) among the drawn ones; the faces:
                # light shaded pixels (the surface colour is (204, 199, 184) before lighting)
                _, px = read_png(png)
                px = px[:, :3].astype(int)
                drawn = np.any(px != px[0], axis=1)
                edge = np.all(np.abs(px - [41, 43, 56]) < 40, axis=1) & drawn
                face = (px.sum(axis=1) > 300) & drawn & (np.abs(px[:, 0] - px[:, 2]) < 60)
                self.assertGreater(edge.sum(), 0.02 * drawn.sum(), "no edges drawn")
                self.assertGreater(face.sum(), 0.3 * drawn.sum(), "no shaded faces")
        png = os.path.join(self.s.tmp, "circular_metric.png")
        self.render(obj, png, "--size", "320x240", "--metric", "circularity", "--no-title")
        self.check_picture(png, 320, 240)
        p = xvfb(ARGS.dupin, "render", obj, "-o", png + "x", "--metric", "layer", expect=2)
        self.assertIn("sides", p.stderr)  # lists the mesh's metrics
        self.assertFalse(os.path.exists(png + "x"))

    def test_render_refuses_bad_meshes_naming_the_file(self):
        bad = {"truncated.off": "OFF\n4 1 0\n0 0 0\n1 0 0\n",
               "index.obj": "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 7\n",
               "nofaces.obj": "v 0 0 0\nv 1 0 0\nv 1 1 0\n",
               "notply.ply": "this is not a PLY file\n"}
        for name, text in bad.items():
            with self.subTest(name=name):
                path = os.path.join(self.s.tmp, name)
                with open(path, "w") as f:
                    f.write(text)
                png = path + ".png"
                p = xvfb(ARGS.dupin, "render", path, "-o", png, expect=2)
                self.assertIn(name, p.stderr)
                self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
                self.assertFalse(os.path.exists(png))
        self.assertEqual([f for f in os.listdir(self.s.tmp) if ".tmp-" in f], [])

    def test_render_refusals(self):
        png = os.path.join(self.s.tmp, "refused.png")
        env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
        p = dupin("render", self.s.volume_json, "-o", png, expect=3, env=env)
        self.assertIn("xvfb-run", p.stderr)
        p = xvfb(ARGS.dupin, "render", self.s.volume_json, "-o", png, "--metric", "nonsense", expect=2)
        self.assertIn("nonsense", p.stderr)
        self.assertIn("orthogonality_error", p.stderr)  # lists what is available
        p = dupin("render", self.s.volume_json, "-o", png, "--size", "12by4", expect=2)
        self.assertIn("--size", p.stderr)
        # (an OBJ was refused here before meshes could be rendered: now a file of no known kind)
        notes = os.path.join(self.s.tmp, "roof.txt")
        shutil.copy(os.path.join(self.s.tmp, "roof.obj"), notes)
        p = dupin("render", notes, "-o", png, expect=2)
        self.assertIn("roof.txt", p.stderr)
        self.assertFalse(os.path.exists(png))
        self.assertEqual([f for f in os.listdir(self.s.tmp) if ".tmp-" in f], [])


class LayerNumbering(unittest.TestCase):
    """One numbering of the layers, 1 .. L, in everything `dupin shell` shows: the summary, the VDB
    grids (pyopenvdb), the `layer` arrays of cells.vtu, cells_linear.vtu, tets.vtu and layers.vtm
    (python3-vtk9) and volume.json; tied together by geometry (the centre of a cell of layer k,
    evaluated here from volume.json's control points, lies inside grid layer_k only)."""

    @classmethod
    def setUpClass(cls):
        if not ARGS.xvfb_run:
            raise unittest.SkipTest("xvfb-run not found")
        cls.tmp = tempfile.mkdtemp(prefix="dupin_layers_")
        design = os.path.join(cls.tmp, "three.json")
        with open(design, "w") as f:
            json.dump({"base": {"generate": {"kind": "dome", "rows": 4, "cols": 5}},
                       "layers": [{"thickness": 0.5}, {"thickness": "0.4 + 0*h"}, {"thickness": 0.6}],
                       "outputs": {"vtk": {"subdivide": 2}, "vdb": {"voxel": 0.05}, "tets": True,
                                   "png": {"size": [400, 300]}}}, f)
        cls.out = os.path.join(cls.tmp, "out")
        cls.summary = xvfb(ARGS.dupin, "shell", design, "-o", cls.out).stdout
        with open(os.path.join(cls.out, "volume.json")) as f:
            cls.doc = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_the_same_layer_numbers_everywhere(self):
        import re
        import pyopenvdb
        L, F = self.doc["num_layers"], len(self.doc["faces"])
        self.assertEqual(L, 3)
        summary = [int(m) for m in re.findall(r"^\s*layer (\d+)\s", self.summary, re.M)]
        self.assertEqual(summary, [1, 2, 3], self.summary)
        grids, _ = pyopenvdb.readAll(os.path.join(self.out, "shell.vdb"))
        by_name = {g.name: g for g in grids}
        self.assertEqual(sorted(by_name), ["layer_1", "layer_2", "layer_3", "shell"])
        for name, g in by_name.items():
            first, last = (1, L) if name == "shell" else (int(name[6:]),) * 2
            self.assertEqual((g["dupin_first_layer"], g["dupin_last_layer"]), (first, last), name)
        cells = read_vtu(os.path.join(self.out, "cells.vtu"))
        layer = [cells.GetCellData().GetArray("layer").GetValue(c) for c in range(cells.GetNumberOfCells())]
        self.assertEqual(layer, [c // F + 1 for c in range(L * F)])
        self.assertEqual([c["layer"] for c in self.doc["cells"]], layer)
        voxel = 0.05
        for cid, c in enumerate(self.doc["cells"]):
            centre = Exact(c).point(0.5, 0.5, 0.5)
            for k in range(1, L + 1):
                g = by_name[f"layer_{k}"]
                ijk = [round(x) for x in g.transform.worldToIndex(tuple(centre))]
                phi = g.getConstAccessor().getValue(tuple(ijk))
                if k == layer[cid]:
                    self.assertLess(phi, -voxel, (cid, k))
                else:
                    self.assertGreater(phi, voxel, (cid, k))
        lin = read_vtu(os.path.join(self.out, "cells_linear.vtu"))
        parent = lin.GetCellData().GetArray("cell")
        for q in range(lin.GetNumberOfCells()):
            self.assertEqual(lin.GetCellData().GetArray("layer").GetValue(q), layer[parent.GetValue(q)])
        tets = read_vtu(os.path.join(self.out, "tets.vtu"))
        tet_layer, tet_cell = tets.GetCellData().GetArray("layer"), tets.GetCellData().GetArray("cell")
        self.assertGreater(tets.GetNumberOfCells(), L * F)
        for t in range(tets.GetNumberOfCells()):
            self.assertEqual(tet_layer.GetValue(t), layer[tet_cell.GetValue(t)])
        self.assertEqual(sorted({tet_layer.GetValue(t) for t in range(tets.GetNumberOfCells())}), [1, 2, 3])
        # dupin info: layer k with the chords between vertex layers k - 1 and k, measured here
        info = dupin("info", os.path.join(self.out, "volume.json")).stdout
        rows = re.findall(r"^\s*layer (\d+): thickness (\S+) \.\. (\S+)$", info, re.M)
        self.assertEqual([int(r[0]) for r in rows], [1, 2, 3], info)
        V, lay = self.doc["vertices"], self.doc["layers"]
        for k, lo, hi in rows:
            k = int(k)
            chords = [norm(sub(V[a], V[b])) for a, b in zip(lay[k], lay[k - 1])]
            self.assertAlmostEqual(float(lo), min(chords), delta=2e-3 * min(chords))
            self.assertAlmostEqual(float(hi), max(chords), delta=2e-3 * max(chords))
        w, h, _, drawn = png_summary(os.path.join(self.out, "shell.png"))  # legend: the same array
        self.assertEqual((w, h), (400, 300))
        self.assertGreater(drawn, 0.05)


PV_SCRIPT = r'''
import json, sys
from paraview.simple import *
from paraview import servermanager
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet
cells_path, layers_path, png, volume_json = sys.argv[1:5]
cells = XMLUnstructuredGridReader(FileName=[cells_path])
layers = XMLMultiBlockDataReader(FileName=[layers_path])
view = CreateView("RenderView")
view.ViewSize = [800, 600]
view.OrientationAxesVisibility = 0
d1 = Show(cells, view)
d1.NonlinearSubdivisionLevel = 2
ColorBy(d1, ("CELLS", "layer"))
d2 = Show(layers, view)
d2.NonlinearSubdivisionLevel = 2
view.ResetCamera()
Render(view)
SaveScreenshot(png, view, ImageResolution=[800, 600])
grid = servermanager.Fetch(cells)
mb = servermanager.Fetch(layers)
doc = json.load(open(volume_json))
def bern(t): return [(1 - t) ** 2, 2 * t * (1 - t), t * t]
from vtkmodules.vtkCommonDataModel import vtkHigherOrderHexahedron
from vtkmodules.vtkCommonCore import reference
worst = 0.0
for cid in range(0, grid.GetNumberOfCells(), 7):
    c = doc["cells"][cid]
    cell = grid.GetCell(cid)
    for uvs in ((0.3, 0.6, 0.2), (0.9, 0.1, 0.5)):
        num, den = [0.0] * 3, 0.0
        for i in range(3):
            for j in range(3):
                for k in range(3):
                    n = vtkHigherOrderHexahedron.PointIndexFromIJK(i, j, k, [2, 2, 2])
                    w = c["weights"][n] * bern(uvs[0])[i] * bern(uvs[1])[j] * bern(uvs[2])[k]
                    den += w
                    num = [a + w * b for a, b in zip(num, c["control_points"][n])]
        x = [0.0] * 3
        cell.EvaluateLocation(reference(0), list(uvs), x, [0.0] * 27)
        worst = max(worst, sum((a - b / den) ** 2 for a, b in zip(x, num)) ** 0.5)
print("RESULT " + json.dumps({
    "cells": grid.GetNumberOfCells(),
    "types": sorted({grid.GetCellType(i) for i in range(grid.GetNumberOfCells())}),
    "arrays": [grid.GetCellData().GetArrayName(i) for i in range(grid.GetCellData().GetNumberOfArrays())],
    "blocks": [mb.GetMetaData(i).Get(vtkCompositeDataSet.NAME()) for i in range(mb.GetNumberOfBlocks())],
    "worst": worst,
}))
'''


class ParaViewRender(unittest.TestCase):
    """ParaView 5.11 (pvbatch, offscreen under xvfb-run) opens cells.vtu and layers.vtm and renders them."""

    @classmethod
    def setUpClass(cls):
        if not (ARGS.pvbatch and ARGS.xvfb_run and ARGS.paraview_python):
            raise unittest.SkipTest("pvbatch, ParaView's Python modules or xvfb-run not found")
        cls.s = Structure.build()

    def test_pvbatch_opens_and_renders_the_files(self):
        script = os.path.join(self.s.tmp, "pv_render.py")
        with open(script, "w") as f:
            f.write(PV_SCRIPT)
        png = os.path.join(self.s.tmp, "paraview.png")
        env = dict(os.environ)
        env["PYTHONPATH"] = ARGS.paraview_python + (":" + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        t0 = time.time()
        p = xvfb(ARGS.pvbatch, script, os.path.join(self.s.out, "cells.vtu"), os.path.join(self.s.out, "layers.vtm"),
                 png, self.s.volume_json, env=env, timeout=280)
        TIMINGS["pvbatch open + render"] = time.time() - t0
        lines = [l for l in p.stdout.splitlines() if l.startswith("RESULT ")]
        self.assertEqual(len(lines), 1, p.stdout + p.stderr)
        r = json.loads(lines[0][len("RESULT "):])
        self.assertEqual(r["cells"], 70)
        self.assertEqual(r["types"], [79])
        for name in CELL_ARRAYS:
            self.assertIn(name, r["arrays"])
        self.assertEqual(r["blocks"], ["layer_0", "layer_1", "layer_2", "vertical_arcs"])
        self.assertLess(r["worst"], 1e-9 * self.s.diag)  # ParaView's VTK evaluates the exact cells
        w, h, colours, drawn = png_summary(png)
        self.assertEqual((w, h), (800, 600))
        self.assertGreater(colours, 50)
        self.assertGreater(drawn, 0.05)


# 5-point Gauss-Legendre nodes and weights on [0, 1]
GAUSS5 = [((x + 1) / 2, w / 2) for x, w in ((-0.9061798459386640, 0.2369268850561891),
                                             (-0.5384693101056831, 0.4786286704993665),
                                             (0.0, 0.5688888888888889),
                                             (0.5384693101056831, 0.4786286704993665),
                                             (0.9061798459386640, 0.2369268850561891))]


class Isosurfaces(unittest.TestCase):
    """dupin shell --isosurfaces: isosurface_GRID.vtp next to shell.vdb, read with python3-vtk9 and
    compared with the exact cells of volume.json (boundary area by quadrature, cell volumes)."""

    VOXEL = 0.06

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_iso_")
        cls.design = os.path.join(cls.tmp, "iso.json")
        with open(cls.design, "w") as f:
            json.dump({"base": {"generate": {"kind": "dome", "rows": 4, "cols": 6, "invert": [13, -21, 17, 25]}},
                       "layers": [{"thickness": 0.3}, {"thickness": 0.25}],
                       "outputs": {"vtk": True, "vdb": {"voxel": cls.VOXEL}, "png": False, "tets": False}}, f)
        cls.out = os.path.join(cls.tmp, "out")
        t0 = time.time()
        cls.stdout = dupin("shell", cls.design, "-o", cls.out, "--isosurfaces").stdout
        TIMINGS["shell --isosurfaces (4x6 dome, 2 layers, voxel 0.06)"] = time.time() - t0
        with open(os.path.join(cls.out, "volume.json")) as f:
            cls.doc = json.load(f)
        cls.exact = [Exact(c) for c in cls.doc["cells"]]

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def face_area(self, cid, axis, value):
        """Area of a face of an exact cell: Gauss quadrature of |x_p x x_q| (central differences)."""
        e, h, area = self.exact[cid], 1e-6, 0.0
        def at(p, q):
            x = [p, q]
            x.insert(axis, float(value))
            return e.point(*x)
        for p, wp in GAUSS5:
            for q, wq in GAUSS5:
                dp, dq = sub(at(p + h, q), at(p - h, q)), sub(at(p, q + h), at(p, q - h))
                area += wp * wq * norm(cross(dp, dq)) / (4 * h * h)
        return area

    def boundary_area(self, cells):
        """Area of the boundary of a set of exact cells: the faces not shared by two of them."""
        faces, count = [], {}
        for c in cells:
            verts = self.doc["cells"][c]["vertices"]
            for axis in range(3):
                for value in (0, 1):
                    key = frozenset(verts[k] for k, uvs in enumerate(HEX_CORNERS) if uvs[axis] == value)
                    count[key] = count.get(key, 0) + 1
                    faces.append((key, c, axis, value))
        return sum(self.face_area(c, axis, value) for key, c, axis, value in faces if count[key] == 1)

    def test_each_level_set_has_a_closed_isosurface_with_the_cells_volume_and_area(self):
        import vtk
        cells = self.doc["cells"]
        first = min(c["layer"] for c in cells)
        layers = self.doc["num_layers"]
        grids = [("shell", list(range(len(cells))))]
        grids += [(f"layer_{k + 1}", [i for i, c in enumerate(cells) if c["layer"] - first == k]) for k in range(layers)]
        self.assertEqual(sorted(n for n in os.listdir(self.out) if n.endswith(".vtp")),
                         sorted(f"isosurface_{g}.vtp" for g, _ in grids))
        for g, members in grids:
            with self.subTest(grid=g):
                path = os.path.join(self.out, f"isosurface_{g}.vtp")
                self.assertIn(path, self.stdout)  # listed with the files
                r = vtk.vtkXMLPolyDataReader()
                r.SetFileName(path)
                r.Update()
                surface = r.GetOutput()
                self.assertGreater(surface.GetNumberOfPolys(), 1000)
                # closed: no boundary and no non-manifold edges, one piece
                edges = vtk.vtkFeatureEdges()
                edges.SetInputData(surface)
                edges.BoundaryEdgesOn()
                edges.NonManifoldEdgesOn()
                edges.FeatureEdgesOff()
                edges.ManifoldEdgesOff()
                edges.Update()
                self.assertEqual(edges.GetOutput().GetNumberOfLines(), 0)
                pieces = vtk.vtkPolyDataConnectivityFilter()
                pieces.SetInputData(surface)
                pieces.SetExtractionModeToAllRegions()
                pieces.Update()
                self.assertEqual(pieces.GetNumberOfExtractedRegions(), 1)
                triangles = vtk.vtkTriangleFilter()
                triangles.SetInputData(surface)
                mass = vtk.vtkMassProperties()
                mass.SetInputConnection(triangles.GetOutputPort())
                mass.Update()
                area, volume = mass.GetSurfaceArea(), mass.GetVolume()
                exact_volume = sum(cells[i]["volume"] for i in members)
                exact_area = self.boundary_area(members)
                # within voxel error: the volume off by less than a tenth of a voxel times the area
                # (measured 0.005-0.01), the area by less than 2% (measured 0.6%)
                self.assertLess(abs(volume - exact_volume), 0.1 * self.VOXEL * exact_area, (volume, exact_volume))
                self.assertLess(abs(area - exact_area), 0.02 * exact_area, (area, exact_area))
                print(f"{g}: volume {volume:.4f} (cells {exact_volume:.4f}), area {area:.3f} (exact {exact_area:.3f})")

    def test_the_design_key_and_its_refusal(self):
        with open(self.design) as f:
            doc = json.load(f)
        doc["outputs"]["vdb"]["isosurfaces"] = "yes"
        bad = os.path.join(self.tmp, "bad.json")
        with open(bad, "w") as f:
            json.dump(doc, f)
        p = dupin("shell", bad, "-o", os.path.join(self.tmp, "bad"), expect=2)
        self.assertIn("outputs.vdb.isosurfaces", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "bad")))
        # isosurfaces without level sets are refused, not silently left out
        p = dupin("shell", self.design, "-o", os.path.join(self.tmp, "bad"), "--isosurfaces", "--no-vdb", expect=2)
        self.assertIn("--isosurfaces", p.stderr)
        doc["outputs"]["vdb"] = False
        with open(bad, "w") as f:
            json.dump(doc, f)
        p = dupin("shell", bad, "-o", os.path.join(self.tmp, "bad"), "--isosurfaces", expect=2)
        self.assertIn("bad.json", p.stderr)
        self.assertIn("--isosurfaces needs the level sets", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "bad")))


class XServer:
    """One virtual X display for many runs, on a random free high display number, with -noreset:
    by default Xvfb resets when its last client disconnects and drops the connections that arrive
    meanwhile, and pvbatch connects more than once (measured: 25-30% of back-to-back connections
    to a plain Xvfb failed, "bad X server connection"; none of 300 with -noreset). Without Xvfb,
    every run goes through xvfb-run -a."""

    def __init__(self):
        self.proc, self.name = None, None
        import subprocess
        xvfb_bin = shutil.which("Xvfb")
        if not xvfb_bin:
            return
        rng = random.Random()
        for _ in range(20):
            number = rng.randrange(2000, 30000)
            if os.path.exists(f"/tmp/.X{number}-lock"):
                continue
            proc = subprocess.Popen([xvfb_bin, f":{number}", "-noreset", "-screen", "0", "1280x1024x24",
                                     "-nolisten", "tcp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for _ in range(100):  # the socket appears when the server is ready
                if proc.poll() is not None or os.path.exists(f"/tmp/.X11-unix/X{number}"):
                    break
                time.sleep(0.1)
            if proc.poll() is None and os.path.exists(f"/tmp/.X11-unix/X{number}"):
                self.proc, self.name = proc, f":{number}"
                return
            proc.kill()
            proc.wait()
        raise AssertionError("could not start Xvfb on a free display")

    def run(self, *args, env, timeout):
        if not self.name:
            return xvfb(*args, env=env, timeout=timeout)
        return run(*args, env=dict(env, DISPLAY=self.name), timeout=timeout)

    def stop(self):
        if self.proc:
            self.proc.terminate()
            self.proc.wait(timeout=30)
            self.proc, self.name = None, None


# Runs a folder's open_in_paraview.py inside pvbatch and reports what ParaView holds afterwards.
# mode "file": as `pvbatch SCRIPT --screenshot PNG` (runpy sets __file__; the script saves the
# picture); modes "gui" and "gui-positional": as the paraview GUI runs `paraview --script=SCRIPT`
# or `paraview SCRIPT` (the text without __file__; the process has the --script=SCRIPT argument,
# or only SCRIPT as a positional one), the picture saved here.
PV_INSPECT = r"""
import json, os, runpy, sys
mode, png = sys.argv[1:3]
script = os.environ["DUPIN_SCRIPT_UNDER_TEST"]  # in the process's arguments only as the GUI would have it
if mode == "file":
    sys.argv = [script, "--screenshot", png, "--size", "800x600"]
    runpy.run_path(script, run_name="__main__")
else:
    sys.argv = [""]
    with open(script) as f:
        exec(compile(f.read(), "<script>", "exec"), {"__name__": "__main__"})
from paraview.simple import Clip, GetActiveView, GetColorTransferFunction, GetSources, SaveScreenshot
from paraview import servermanager
from vtkmodules.util.numpy_support import vtk_to_numpy
view = GetActiveView()
if mode != "file":
    view.ViewSize = [800, 600]
    SaveScreenshot(png, view, ImageResolution=[800, 600])
out = {}
for (name, _), proxy in GetSources().items():
    rep = servermanager.GetRepresentation(proxy, view)  # None if the script never showed it
    e = {"visible": bool(rep and rep.Visibility), "colour": list(rep.ColorArrayName) if rep else None,
         "subdivision": rep.NonlinearSubdivisionLevel if rep else None}
    data = servermanager.Fetch(proxy)
    if data.IsA("vtkDataSet"):
        e["cells"] = data.GetNumberOfCells()
        e["types"] = sorted({data.GetCellType(i) for i in range(data.GetNumberOfCells())})
        e["bounds"] = list(data.GetBounds())
        if data.GetCellData().GetArray("layer"):
            e["layer"] = [float(v) for v in vtk_to_numpy(data.GetCellData().GetArray("layer"))]
            e["layer_range"] = list(proxy.CellData["layer"].GetRange())  # as ParaView reports it
        if data.GetPoints():
            e["points"] = vtk_to_numpy(data.GetPoints().GetData()).tolist()
        if data.GetPointData().GetArray("normal"):
            e["normal"] = vtk_to_numpy(data.GetPointData().GetArray("normal")).tolist()
    if "ScaleFactor" in proxy.ListProperties():
        e["scale"] = proxy.ScaleFactor
    if "ClipType" in proxy.ListProperties():
        e["clip"] = {"origin": list(proxy.ClipType.Origin), "normal": list(proxy.ClipType.Normal),
                     "invert": proxy.Invert, "crinkle": proxy.Crinkleclip}
    out[name] = e
lut = GetColorTransferFunction("layer")
result = {"sources": out, "annotations": list(lut.Annotations), "categorical": lut.InterpretValuesAsCategories}
# The upstream bug the script works around: a plain Clip of the Bezier cells (same plane).
cut = [p for (n, _), p in GetSources().items() if n.startswith("cut-away")]
cells = [p for (n, _), p in GetSources().items() if n == "cells.vtu"]
if cut and cells:
    plain = Clip(Input=cells[0])
    plain.ClipType = "Plane"
    plain.ClipType.Origin = cut[0].ClipType.Origin
    plain.ClipType.Normal = cut[0].ClipType.Normal
    data = servermanager.Fetch(plain)
    result["plain_clip_layer"] = [float(v) for v in vtk_to_numpy(data.GetCellData().GetArray("layer"))]
print("RESULT " + json.dumps(result))
"""


class ParaViewScript(unittest.TestCase):
    """open_in_paraview.py, written by dupin shell and dupin cas, run by ParaView 5.11's pvbatch from a
    moved folder: the pipeline it builds, the layer numbers ParaView sees, the cut-away, the picture."""

    LAYERS, ROWS, COLS = 3, 5, 7

    @classmethod
    def setUpClass(cls):
        if not (ARGS.pvbatch and ARGS.xvfb_run and ARGS.paraview_python):
            raise unittest.SkipTest("pvbatch, ParaView's Python modules or xvfb-run not found")
        cls.tmp = tempfile.mkdtemp(prefix="dupin_pvscript_")
        cls.display = XServer()
        cls.inspect = os.path.join(cls.tmp, "pv_inspect_folder.py")  # not inspect.py: the stdlib module
        with open(cls.inspect, "w") as f:
            f.write(PV_INSPECT)
        cls.shell = cls.shell_folder("with linear cells", 2)
        cls.crinkle = cls.shell_folder("without linear cells", 0)
        net = os.path.join(cls.tmp, "roof.obj")
        dupin("generate", "dome", "--rows", cls.ROWS, "--cols", cls.COLS, "--invert", "13,-21,17,25", "-o", net)
        dupin("cas", net, "-o", os.path.join(cls.tmp, "cas-written"))
        cls.cas = os.path.join(cls.tmp, "cas moved")
        os.rename(os.path.join(cls.tmp, "cas-written"), cls.cas)

    @classmethod
    def tearDownClass(cls):
        cls.display.stop()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    @classmethod
    def shell_folder(cls, name, subdivide):
        """dupin shell on a small dome with 3 layers, the output folder then renamed to NAME."""
        design = os.path.join(cls.tmp, f"design{subdivide}.json")
        with open(design, "w") as f:
            json.dump({"base": {"generate": {"kind": "dome", "rows": cls.ROWS, "cols": cls.COLS,
                                             "invert": [13, -21, 17, 25]}},
                       "layers": [{"thickness": 0.3}, {"thickness": 0.2}, {"thickness": 0.1}],
                       "outputs": {"vtk": {"subdivide": subdivide}, "vdb": False, "png": False, "tets": False}}, f)
        written = os.path.join(cls.tmp, f"written{subdivide}")
        p = dupin("shell", design, "-o", written)
        self_listed = os.path.join(written, "open_in_paraview.py")
        assert self_listed in p.stdout, p.stdout  # listed with the files
        folder = os.path.join(cls.tmp, name)
        os.rename(written, folder)
        return folder

    def pvbatch(self, *args, script=None):
        env = dict(os.environ)
        if script:
            env["DUPIN_SCRIPT_UNDER_TEST"] = script
        env["PYTHONPATH"] = ARGS.paraview_python + (":" + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
        t0 = time.time()
        # from another folder (this test's): the script must find its files by its own location
        p = self.display.run(ARGS.pvbatch, *args, env=env, timeout=280)
        TIMINGS[f"pvbatch {' '.join(os.path.basename(str(a)) for a in args)}"] = time.time() - t0
        return p

    def inspect_folder(self, folder, mode):
        script = os.path.join(folder, "open_in_paraview.py")
        png = os.path.join(self.tmp, f"{os.path.basename(folder)}-{mode}.png")
        extra = {"file": [], "gui": [f"--script={script}"], "gui-positional": [script]}[mode]
        p = self.pvbatch(self.inspect, mode, png, *extra, script=script)
        lines = [l for l in p.stdout.splitlines() if l.startswith("RESULT ")]
        self.assertEqual(len(lines), 1, p.stdout + p.stderr)
        self.assertIn("open_in_paraview.py: opened " + folder, p.stdout)
        return json.loads(lines[0][len("RESULT "):]), png

    def check_picture(self, png):
        w, h, colours, drawn = png_summary(png)
        self.assertEqual((w, h), (800, 600))
        self.assertGreater(colours, 50, "a blank or flat picture")
        self.assertGreater(drawn, 0.03, "almost nothing drawn")
        self.assertLess(drawn, 0.95, "no background visible")

    def volume(self, folder):
        with open(os.path.join(folder, "volume.json")) as f:
            return json.load(f)

    def check_layers(self, r, folder):
        """ParaView's layer array of cells.vtu: one value per layer of volume.json, consecutive
        integers, cell by cell the layer of volume.json (up to the first number)."""
        doc = self.volume(folder)
        cells = r["sources"]["cells.vtu"]
        self.assertEqual(cells["cells"], len(doc["cells"]))
        self.assertEqual(cells["types"], [79])  # VTK_BEZIER_HEXAHEDRON
        self.assertEqual(cells["subdivision"], 2)
        lo, hi = cells["layer_range"]
        self.assertEqual(hi - lo + 1, doc["num_layers"])
        self.assertEqual(doc["num_layers"], self.LAYERS)
        values = sorted(set(cells["layer"]))
        self.assertEqual(values, [lo + k for k in range(doc["num_layers"])])
        first = min(c["layer"] for c in doc["cells"])
        for c, v in zip(doc["cells"], cells["layer"]):
            self.assertEqual(v - lo, c["layer"] - first)
        self.assertEqual(r["categorical"], 1)
        self.assertEqual(r["annotations"][1::2], [f"layer {int(v)}" for v in values])  # the legend
        return values

    def check_cut(self, r, name, values, crinkle):
        cut = r["sources"][name]
        self.assertTrue(cut["visible"])
        self.assertEqual(cut["colour"], ["CELLS", "layer"])
        self.assertGreater(cut["cells"], 0)
        # every layer number is a real layer (no garbage), and the cut through the centre shows all
        self.assertEqual(sorted(set(cut["layer"])), values)
        clip = cut["clip"]
        self.assertEqual(clip["crinkle"], 1 if crinkle else 0)
        diag = math.dist(r["sources"]["cells.vtu"]["bounds"][0::2], r["sources"]["cells.vtu"]["bounds"][1::2])
        side = [dot(sub(p, clip["origin"]), clip["normal"]) * (1 if clip["invert"] else -1) for p in cut["points"]]
        if crinkle:  # whole cells: some points beyond the plane, but the cells are a part of the shell
            self.assertEqual(cut["types"], [79])
            self.assertLess(cut["cells"], len(r["sources"]["cells.vtu"]["layer"]))
            self.assertLess(min(side), -0.1 * diag)
        else:  # a plane cut: nothing beyond the plane, and the cut face reaches it
            self.assertLess(max(side), 1e-9 * diag)
            self.assertGreater(max(side), -1e-9 * diag)
            self.assertLess(min(side), -0.1 * diag)

    def test_shell_folder_moved_opens_under_pvbatch_and_as_the_gui_runs_it(self):
        for mode in ("file", "gui", "gui-positional"):
            with self.subTest(mode=mode):
                r, png = self.inspect_folder(self.shell, mode)
                cut = "cut-away (Clip of cells_linear.vtu)"
                self.assertEqual(sorted(r["sources"]), sorted(["cells.vtu", "cells_linear.vtu", "layers.vtm", cut]))
                self.assertEqual([n for n, e in r["sources"].items() if e["visible"]], [cut])
                self.assertEqual(r["sources"]["layers.vtm"]["subdivision"], 2)
                values = self.check_layers(r, self.shell)
                self.assertEqual(r["sources"]["cells_linear.vtu"]["types"], [12])  # VTK_HEXAHEDRON
                self.check_cut(r, cut, values, crinkle=False)
                self.check_picture(png)
                # what the workaround avoids (README): a plain Clip of cells.vtu gives layer values
                # that are no layer (if this fails, ParaView fixed it: update README and the script)
                garbage = [v for v in r["plain_clip_layer"] if v not in values]
                self.assertGreater(len(garbage), 0)
                print(f"plain Clip of cells.vtu: {len(garbage)} of {len(r['plain_clip_layer'])} cells with "
                      f"layer values that are no layer, from {min(garbage):.3g} to {max(garbage):.3g}")

    def test_without_linear_cells_the_cut_is_a_crinkle_clip_of_the_exact_cells(self):
        with open(os.path.join(self.crinkle, "open_in_paraview.py")) as f:
            self.assertIn("CELLS_LINEAR = None  # not written by this run", f.read())
        self.assertFalse(os.path.exists(os.path.join(self.crinkle, "cells_linear.vtu")))
        r, png = self.inspect_folder(self.crinkle, "file")
        cut = "cut-away (Crinkle clip of cells.vtu)"
        self.assertEqual(sorted(r["sources"]), sorted(["cells.vtu", "layers.vtm", cut]))
        values = self.check_layers(r, self.crinkle)
        self.check_cut(r, cut, values, crinkle=True)
        self.check_picture(png)

    def test_plain_pvbatch_run_saves_the_picture(self):
        """Exactly as documented: pvbatch FOLDER/open_in_paraview.py --screenshot PNG --size WxH."""
        png = os.path.join(self.tmp, "plain.png")
        p = self.pvbatch(os.path.join(self.shell, "open_in_paraview.py"), "--screenshot", png, "--size", "800x600")
        self.assertIn("wrote " + png, p.stdout)
        self.check_picture(png)

    def test_cas_folder_shows_patches_arcs_and_frames(self):
        r, png = self.inspect_folder(self.cas, "file")
        frames = "frames of cas_nodes.vtu"
        names = ["cas_patches.vtu", "cas_arcs.vtu", "cas_nodes.vtu", frames]
        self.assertEqual(sorted(r["sources"]), sorted(names))
        self.assertEqual(sorted(n for n, e in r["sources"].items() if e["visible"]),
                         sorted(["cas_patches.vtu", "cas_arcs.vtu", frames]))  # the nodes as arrows
        patches = r["sources"]["cas_patches.vtu"]
        self.assertEqual(patches["cells"], self.ROWS * self.COLS)
        self.assertEqual(patches["types"], [77])  # VTK_BEZIER_QUADRILATERAL
        self.assertEqual(patches["colour"], ["CELLS", "circularity"])
        self.assertEqual(patches["subdivision"], 2)
        # an arrow from every node along its frame normal: the glyph has points at the node and at
        # the tip node + scale * normal (ParaView's arrow runs from 0 to 1 along its axis)
        nodes, arrows = r["sources"]["cas_nodes.vtu"], r["sources"][frames]
        self.assertEqual(nodes["cells"], (self.ROWS + 1) * (self.COLS + 1))
        scale = arrows["scale"]
        self.assertGreater(scale, 0)
        for x, n in zip(nodes["points"], nodes["normal"]):
            tip = [a + scale * b for a, b in zip(x, n)]
            # ParaView's glyph points are single precision: a few ulps of the coordinates
            self.assertLess(min(norm(sub(p, tip)) for p in arrows["points"]), 1e-6 * max(scale, norm(tip)))
            self.assertLess(min(norm(sub(p, x)) for p in arrows["points"]), 0.1 * scale)
        self.check_picture(png)


def main():
    global ARGS
    parser = argparse.ArgumentParser()
    parser.add_argument("--dupin", required=True)
    parser.add_argument("--write-viz", required=True)
    parser.add_argument("--xvfb-run", default="")
    parser.add_argument("--pvbatch", default="")
    parser.add_argument("--paraview-python", default="")
    parser.add_argument("tests", nargs="*")
    ARGS = parser.parse_args()
    for attr in ("xvfb_run", "pvbatch"):
        value = getattr(ARGS, attr)
        if value and not os.path.exists(value):
            setattr(ARGS, attr, "")
    if ARGS.paraview_python and not os.path.exists(os.path.join(ARGS.paraview_python, "paraview", "simple.py")):
        ARGS.paraview_python = ""
    paraview_only = ARGS.tests and all(t.startswith("ParaView") for t in ARGS.tests)
    if paraview_only and not (ARGS.pvbatch and ARGS.paraview_python and ARGS.xvfb_run):
        print("FAILED: pvbatch, ParaView's Python modules (paraview.simple) or xvfb-run missing; "
              "tools/scripts/install-deps.sh provides them")
        return 1
    try:
        program = unittest.main(argv=[sys.argv[0], "-v", *ARGS.tests], exit=False)
    finally:
        Structure.clean()
        for what, secs in TIMINGS.items():
            print(f"timing: {what}: {secs:.2f} s")
    if program.result.skipped:
        # A skipped class here means a missing tool (xvfb-run, pvbatch); the suite must not pass
        # without the renders it claims to check (issue 19).
        for test, reason in program.result.skipped:
            print(f"FAILED: {test} was skipped ({reason}); tools/scripts/install-deps.sh provides the tools")
        return 1
    return 0 if program.result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
