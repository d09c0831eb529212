#!/usr/bin/python3
"""The quality gate of a cyclidic CAS end to end (issue 14): a wild CAS (tests/data/
three_peaks_circular.obj: arcs of 180 degrees or more, crossed quads, folded patches) is refused by
`dupin cas`, `dupin volume` and `dupin shell` with exit 3, a message naming the worst edges and
faces and the flag (or design key) that relaxes the limit, and nothing written; the flag lets it
through; a fair CAS (a generated dome against the sphere it lies on) passes. The VTK arrays are
checked against this file's own computation from the VTK geometry, evaluated by VTK's own rational
Bézier cells (python3-vtk9): turning angles from the arcs' control points, Jacobian ratios and
distances to the reference from the patches.
Usage: test_quality.py DUPIN_EXECUTABLE TESTS_DATA_DIR"""
import json
import math
import os
import re
import shutil
import sys
import tempfile
import unittest

from command import run_command
from geometry_oracles import cross, dot, norm, sub

DUPIN = None
DATA = None


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=300)


def angle_deg(a, b):
    return math.degrees(math.atan2(norm(cross(a, b)), dot(a, b)))


def read_vtu(path):
    import vtk

    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(path)
    r.Update()
    return r.GetOutput()


def cell_array(grid, name):
    a = grid.GetCellData().GetArray(name)
    assert a is not None, name
    return [a.GetValue(i) for i in range(a.GetNumberOfTuples())]


def read_off(path):
    with open(path) as f:
        tokens = [t for line in f for t in line.split("#")[0].split()]
    assert tokens[0] == "OFF"
    nv, nf = int(tokens[1]), int(tokens[2])
    vals = tokens[4:]
    verts = [[float(vals[3 * i + k]) for k in range(3)] for i in range(nv)]
    faces, pos = [], 3 * nv
    for _ in range(nf):
        k = int(vals[pos])
        faces.append([int(x) for x in vals[pos + 1:pos + 1 + k]])
        pos += 1 + k
    return verts, faces


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            p = line.split()
            if p and p[0] == "v":
                verts.append([float(x) for x in p[1:4]])
            elif p and p[0] == "f":
                faces.append([int(x.split("/")[0]) - 1 for x in p[1:]])
    return verts, faces


def diagonal(verts):
    return math.dist([min(p[i] for p in verts) for i in range(3)], [max(p[i] for p in verts) for i in range(3)])


def triangle_area(verts, faces):
    total = 0.0
    for f in faces:
        for k in range(1, len(f) - 1):
            total += 0.5 * norm(cross(sub(verts[f[k]], verts[f[0]]), sub(verts[f[k + 1]], verts[f[0]])))
    return total


class PatchEvaluator:
    """Points and derivatives of the patches of a cas_patches.vtu by VTK's own rational Bézier
    quadrilateral (central differences, one-sided at the sides)."""

    def __init__(self, grid):
        self.grid = grid

    def point(self, cid, u, v):
        cell = self.grid.GetCell(cid)
        x = [0.0, 0.0, 0.0]
        w = [0.0] * cell.GetNumberOfPoints()
        import vtk

        cell.EvaluateLocation(vtk.reference(0), [u, v, 0.0], x, w)
        return x

    def jacobian(self, cid, u, v, h=1e-6):
        u0, u1 = max(u - h, 0.0), min(u + h, 1.0)
        v0, v1 = max(v - h, 0.0), min(v + h, 1.0)
        fu = [(a - b) / (u1 - u0) for a, b in zip(self.point(cid, u1, v), self.point(cid, u0, v))]
        fv = [(a - b) / (v1 - v0) for a, b in zip(self.point(cid, u, v1), self.point(cid, u, v0))]
        return cross(fu, fv)

    def corners(self, cid):
        pts = self.grid.GetCell(cid).GetPoints()
        return [list(pts.GetPoint(k)) for k in range(4)]  # VTK order: (0,0), (1,0), (1,1), (0,1)


class WildCas(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_quality_")
        cls.mesh = os.path.join(DATA, "three_peaks_circular.obj")
        cls.surface = os.path.join(DATA, "three_peaks.off")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def out(self, name):
        return os.path.join(self.tmp, name)

    def test_refused_naming_edges_faces_and_flags(self):
        p = run("cas", self.mesh, "-o", self.out("refused"), expect=3)
        err = p.stderr
        self.assertIn("is not a fair CAS", err)
        self.assertRegex(err, r"\d+ arc\(s\) of 180 degrees or more \(edges, central angle: \d+ \([0-9.]+ deg\)")
        self.assertIn("[relax: --allow-long-arcs]", err)
        self.assertRegex(err, r"self-crossing quad\(s\) \(faces \d+")
        self.assertRegex(err, r"folded patch\(es\) \(faces, min Jacobian ratio: \d+ \(-[0-9.]+\)")
        self.assertIn("[relax: --allow-folds]", err)
        self.assertIn("--accept keeps it anyway", err)
        self.assertEqual(len(err.strip().splitlines()[-1:]), 1)
        self.assertFalse(os.path.exists(self.out("refused")))
        # Only relaxing both limits lets it through.
        run("cas", self.mesh, "-o", self.out("half"), "--allow-long-arcs", expect=3)
        self.assertFalse(os.path.exists(self.out("half")))

    def test_with_reference_the_reference_limits_are_named_too(self):
        p = run("cas", self.mesh, "--reference", self.surface, "-o", self.out("ref_refused"), expect=3)
        for flag in ("--max-turning DEG", "--max-normal-deviation DEG", "--max-patch-distance FRACTION"):
            self.assertIn(f"[relax: {flag}]", p.stderr)
        self.assertFalse(os.path.exists(self.out("ref_refused")))

    def test_relaxed_run_writes_arrays_that_agree_with_the_geometry(self):
        out = self.out("relaxed")
        p = run("cas", self.mesh, "-o", out, "--allow-long-arcs", "--allow-folds", "--allow-torn-edges")
        self.assertRegex(p.stdout, r"arcs of 180 deg or more\s+\d+\s+allowed")
        with open(os.path.join(out, "cas.json")) as f:
            metrics = json.load(f)["metrics"]
        self.assertGreater(metrics["num_long_arcs"], 0)
        self.assertGreater(metrics["num_folded_patches"], 0)
        self.assertIsNone(metrics["max_patch_distance_ref"])

        # Arcs: the turning angle from the first piece's control polygon and the edge's chord.
        arcs = read_vtu(os.path.join(out, "cas_arcs.vtu"))
        edge, turning, long_arc = (cell_array(arcs, k) for k in ("edge", "turning_deg", "long_arc"))
        first, last = {}, {}
        for c, e in enumerate(edge):
            first.setdefault(e, c)
            last[e] = c
        own = {}
        for e in first:
            # VTK's degree-2 curve order is P0, P2, P1 (GetCell reuses one object: copy at once).
            a = arcs.GetCell(first[e]).GetPoints()
            p0, p1 = a.GetPoint(0), a.GetPoint(2)
            end = arcs.GetCell(last[e]).GetPoints().GetPoint(1)
            own[e] = angle_deg(sub(p1, p0), sub(end, p0))
        for c, e in enumerate(edge):
            self.assertAlmostEqual(turning[c], own[e], delta=1e-7)
            self.assertEqual(long_arc[c], 1 if own[e] >= 90 else 0)
        self.assertEqual(sum(1 for e in own if own[e] >= 90), metrics["num_long_arcs"])
        self.assertAlmostEqual(max(own.values()), metrics["max_turning_deg"], delta=1e-7)

        # Patches: the Jacobian ratio on the 9 x 9 grid against the blend of the corner normals.
        patches = read_vtu(os.path.join(out, "cas_patches.vtu"))
        nodes = read_vtu(os.path.join(out, "cas_nodes.vtu"))
        node_pts = [nodes.GetPoint(i) for i in range(nodes.GetNumberOfPoints())]
        normals = nodes.GetPointData().GetArray("normal")

        def node_normal(x):
            i = min(range(len(node_pts)), key=lambda k: math.dist(node_pts[k], x))
            self.assertLess(math.dist(node_pts[i], x), 1e-9)
            return normals.GetTuple3(i)

        ev = PatchEvaluator(patches)
        ratio, folded, crossed = (cell_array(patches, k) for k in ("min_jacobian_ratio", "folded", "crossed"))
        n = 9
        for cid in range(patches.GetNumberOfCells()):
            corners = ev.corners(cid)
            cn = [node_normal(x) for x in corners]
            vals, mags = [], []
            for j in range(n):
                for i in range(n):
                    u, v = i / (n - 1), j / (n - 1)
                    jac = ev.jacobian(cid, u, v)
                    blend = [(1 - u) * (1 - v) * cn[0][k] + u * (1 - v) * cn[1][k] + u * v * cn[2][k] +
                             (1 - u) * v * cn[3][k] for k in range(3)]
                    vals.append(dot(jac, blend) / norm(blend))
                    mags.append(norm(jac))
            mine = min(vals) / (sum(mags) / len(mags))
            self.assertAlmostEqual(ratio[cid], mine, delta=1e-4 * max(1.0, abs(mine)))
            self.assertEqual(folded[cid], 1 if mine <= 0 else 0, cid)
            turns = [cross(sub(corners[(k + 1) % 4], corners[k]), sub(corners[(k + 2) % 4], corners[(k + 1) % 4]))
                     for k in range(4)]
            mine_crossed = any(dot(turns[a], turns[b]) < 0 for a in range(4) for b in range(a + 1, 4))
            self.assertEqual(crossed[cid], 1 if mine_crossed else 0, cid)
        self.assertEqual(sum(folded), metrics["num_folded_patches"])
        self.assertEqual(sum(crossed), metrics["num_crossed_quads"])

    def test_accepted_with_reference_distances_agree_with_a_vtk_locator(self):
        import vtk

        out = self.out("accepted")
        p = run("cas", self.mesh, "--reference", self.surface, "-o", out, "--accept")
        self.assertIn("kept anyway (--accept)", p.stderr)
        verts, faces = read_off(self.surface)
        poly = vtk.vtkPolyData()
        pts = vtk.vtkPoints()
        pts.SetDataTypeToDouble()
        for x in verts:
            pts.InsertNextPoint(x)
        tris = vtk.vtkCellArray()
        for f in faces:
            for k in range(1, len(f) - 1):
                tris.InsertNextCell(3, [f[0], f[k], f[k + 1]])
        poly.SetPoints(pts)
        poly.SetPolys(tris)
        locator = vtk.vtkCellLocator()
        locator.SetDataSet(poly)
        locator.BuildLocator()
        diag = diagonal(verts)

        def distance(x):
            closest, cell, subid, d2 = [0.0, 0.0, 0.0], vtk.mutable(0), vtk.mutable(0), vtk.mutable(0.0)
            locator.FindClosestPoint(x, closest, cell, subid, d2)
            return math.sqrt(d2)

        patches = read_vtu(os.path.join(out, "cas_patches.vtu"))
        ev = PatchEvaluator(patches)
        dist = cell_array(patches, "distance_ref")
        n = 9
        for cid in range(patches.GetNumberOfCells()):
            mine = max(distance(ev.point(cid, i / (n - 1), j / (n - 1))) for i in range(n) for j in range(n)) / diag
            self.assertAlmostEqual(dist[cid], mine, delta=1e-9 + 1e-7 * mine)
        nodes = read_vtu(os.path.join(out, "cas_nodes.vtu"))
        nd = nodes.GetPointData().GetArray("distance_ref")
        for i in range(nodes.GetNumberOfPoints()):
            self.assertAlmostEqual(nd.GetValue(i), distance(nodes.GetPoint(i)) / diag, delta=1e-9)
        with open(os.path.join(out, "cas.json")) as f:
            metrics = json.load(f)["metrics"]
        self.assertAlmostEqual(metrics["max_patch_distance_ref"], max(dist), delta=1e-12)
        self.assertGreater(metrics["max_patch_distance_ref"], 0.01)
        self.assertAlmostEqual(metrics["reference_area"], triangle_area(verts, faces), delta=1e-9 * metrics["reference_area"])
        self.assertTrue(metrics["reference_surface"].endswith("three_peaks.off"))

    def test_volume_and_shell_name_the_cas(self):
        kept = self.out("kept")
        run("cas", self.mesh, "-o", kept, "--accept")
        p = run("volume", os.path.join(kept, "cas.json"), "--layers", 1, "--thickness", 0.05, "-o", self.out("vol"),
                expect=3)
        self.assertIn("the cyclidic CAS of", p.stderr)
        self.assertIn("[relax: --allow-long-arcs]", p.stderr)
        self.assertNotIn("thinner", p.stderr)
        self.assertNotIn("--accept", p.stderr)  # dupin volume has no --accept
        self.assertFalse(os.path.exists(self.out("vol")))
        design = self.out("design.json")
        doc = {"base": {"mesh": self.mesh}, "layers": [{"thickness": 0.05}],
               "outputs": {"vdb": False, "png": False}}
        with open(design, "w") as f:
            json.dump(doc, f)
        p = run("shell", design, "-o", self.out("shell"), expect=3)
        self.assertIn("is not a fair CAS", p.stderr)
        self.assertIn('[relax: "cas": {"allow_long_arcs": true} in the design]', p.stderr)
        self.assertIn('[relax: "cas": {"allow_folds": true} in the design]', p.stderr)
        self.assertFalse(os.path.exists(self.out("shell")))
        # Relaxed in the design: the CAS passes its gate, and is still refused before any layer: its
        # patches run along the other arcs of 17 edges (torn, issue 13), which no layer can mend.
        doc["cas"] = {"allow_long_arcs": True, "allow_folds": True}
        with open(design, "w") as f:
            json.dump(doc, f)
        p = run("shell", design, "-o", self.out("shell"), expect=3)
        self.assertNotIn("is not a fair CAS", p.stderr)
        self.assertIn("edges are torn", p.stderr)
        self.assertNotIn("thinner", p.stderr)
        self.assertFalse(os.path.exists(self.out("shell")))
        doc["cas"] = {"max_turning_deg": 200}
        with open(design, "w") as f:
            json.dump(doc, f)
        p = run("shell", design, "-o", self.out("shell"), expect=2)
        self.assertIn("cas.max_turning_deg", p.stderr)


class FairCas(unittest.TestCase):
    def test_generated_dome_passes_against_its_sphere(self):
        tmp = tempfile.mkdtemp(prefix="dupin_quality_fair_")
        try:
            dome, cap = os.path.join(tmp, "dome.obj"), os.path.join(tmp, "cap.obj")
            run("generate", "dome", "-o", dome)  # radius 10, polar 15..90 deg, half the azimuth
            run("surface", "ellipsoid-cap", "--axes", "10,10,10", "--angle", 95, "--resolution", 40, "-o", cap)
            out = os.path.join(tmp, "out")
            p = run("cas", dome, "--reference", cap, "-o", out)
            self.assertRegex(p.stdout, r"normals vs reference \(deg\)\s+[0-9.e-]+\s+.*ok \(max 5\)")
            with open(os.path.join(out, "cas.json")) as f:
                m = json.load(f)["metrics"]
            self.assertEqual(m["num_long_arcs"], 0)
            self.assertEqual(m["num_crossed_quads"], 0)
            self.assertEqual(m["num_folded_patches"], 0)
            self.assertLessEqual(m["max_turning_deg"], 15)
            self.assertLess(m["max_patch_distance_ref"], 1e-3)
            # The dome covers the band 15..90 deg of half the sphere: pi R^2 cos 15 deg; the
            # reference's area from its triangles.
            cv, cf = read_obj(cap)
            ratio = math.pi * 100 * math.cos(math.radians(15)) / triangle_area(cv, cf)
            self.assertAlmostEqual(m["area_ratio"], ratio, delta=2e-3 * ratio)
            # Node normals against the exact sphere normal (radial), within the reference mesh's
            # own normal error.
            nodes = read_vtu(os.path.join(out, "cas_nodes.vtu"))
            dev = nodes.GetPointData().GetArray("normal_deviation_ref_deg")
            nrm = nodes.GetPointData().GetArray("normal")
            for i in range(nodes.GetNumberOfPoints()):
                exact = angle_deg(nrm.GetTuple3(i), nodes.GetPoint(i))
                self.assertLess(exact, 1.0)
                self.assertAlmostEqual(dev.GetValue(i), exact, delta=0.5)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    DUPIN, DATA = sys.argv[1], os.path.abspath(sys.argv[2])
    unittest.main(argv=sys.argv[:1], verbosity=2)
