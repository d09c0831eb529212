#!/usr/bin/python3
"""End-to-end tests of the dupin program, reading its outputs back with independent readers
(Python's json, python3-vtk9). Usage: test_cli.py DUPIN_EXECUTABLE DATA_DIR"""
import json
import math
import os
import random
import shutil
import subprocess
import sys
import tempfile
import unittest

from command import run_command
from geometry_oracles import circle_distance, cross, dot, norm, sub, vtk_bezier_hex_grid
from geometry_oracles import patch_point as eval_patch

DUPIN = None
DATA = None


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=300)


class DupinCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_cli_")
        cls.net = os.path.join(cls.tmp, "roof.obj")
        run("generate", "dome", "--rows", 6, "--cols", 8, "--invert", "13,-21,17,25", "-o", cls.net)
        cls.out = os.path.join(cls.tmp, "out")
        cls.result = run("cas", cls.net, "-o", cls.out, "--offsets", "0.2")
        with open(os.path.join(cls.out, "cas.json")) as f:
            cls.doc = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_help_and_version(self):
        for cmd in ([], ["cas"], ["generate"], ["info"]):
            p = run(*cmd, "--help")
            self.assertIn("Usage", p.stdout)
        self.assertIn("dupin", run("--version").stdout)
        p = run("info", "--libraries")
        for lib in ("Eigen", "Ceres", "CGAL", "OpenVDB", "TetGen", "VTK"):
            self.assertIn(lib, p.stdout)

    def test_cas_json_structure(self):
        d = self.doc
        nv, nf = len(d["vertices"]), len(d["faces"])
        self.assertEqual(nv, 7 * 9)
        self.assertEqual(nf, 6 * 8)
        self.assertEqual(len(d["frames"]), nv)
        self.assertEqual(len(d["patches"]), nf)
        self.assertEqual(len(d["edges"]), 6 * 9 + 7 * 8)
        diag = d["metrics"]["bounding_box_diagonal"]
        self.assertLess(d["metrics"]["max_face_circularity"], 1e-12)
        for fr in d["frames"]:  # orthonormal
            for a in range(3):
                for b in range(3):
                    self.assertAlmostEqual(dot(fr[a], fr[b]), 1.0 if a == b else 0.0, delta=1e-12)
        # every arc rebuilt from the file passes through both vertices with the stored tangents:
        # a_wv is the reflection of a_vw in the bisector plane of v and w
        for e in d["edges"]:
            v, w = d["vertices"][e["v"]], d["vertices"][e["w"]]
            dd = sub(v, w)
            a = e["a_vw"]
            refl = [a[k] - 2 * dot(dd, a) / dot(dd, dd) * dd[k] for k in range(3)]
            self.assertLess(norm(sub(refl, e["a_wv"])), 1e-12)
        # patches: corners at the face's vertices, [0][0] first and [2][0] second
        for p in d["patches"]:
            face = d["faces"][p["face"]]
            corners = {(0, 0): 0, (1, 0): 1, (1, 1): 2, (0, 1): 3}
            for (u, v), k in corners.items():
                self.assertLess(norm(sub(eval_patch(p, u, v), d["vertices"][face[k]])), 1e-11 * diag)

    def test_patch_iso_curves_are_circles_and_orthogonal(self):
        rng = random.Random(5)
        diag = self.doc["metrics"]["bounding_box_diagonal"]
        for p in self.doc["patches"][::5]:
            for _ in range(3):
                u = rng.random()
                pts = [eval_patch(p, u, t) for t in (0.0, 0.3, 0.6, 1.0)]
                self.assertLess(circle_distance(*pts), 1e-10 * diag)
                u, v, h = rng.uniform(0.1, 0.9), rng.uniform(0.1, 0.9), 1e-5
                fu = sub(eval_patch(p, u + h, v), eval_patch(p, u - h, v))
                fv = sub(eval_patch(p, u, v + h), eval_patch(p, u, v - h))
                self.assertLess(abs(dot(fu, fv)) / (norm(fu) * norm(fv)), 1e-6)

    def test_vtk_reads_the_exact_patches_and_arcs(self):
        import vtk
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(os.path.join(self.out, "cas_patches.vtu"))
        reader.Update()
        grid = reader.GetOutput()
        self.assertEqual(grid.GetNumberOfCells(), len(self.doc["patches"]))
        for name in ("face", "circularity", "umbilic"):
            self.assertIsNotNone(grid.GetCellData().GetArray(name), name)
        diag = self.doc["metrics"]["bounding_box_diagonal"]
        rng = random.Random(7)
        for cid in range(grid.GetNumberOfCells()):
            cell = grid.GetCell(cid)
            self.assertEqual(cell.GetCellType(), 77)  # VTK_BEZIER_QUADRILATERAL
            for _ in range(3):
                u, v = rng.random(), rng.random()
                x = [0.0, 0.0, 0.0]
                weights = [0.0] * cell.GetNumberOfPoints()
                cell.EvaluateLocation(vtk.reference(0), [u, v, 0.0], x, weights)
                mine = eval_patch(self.doc["patches"][cid], u, v)
                self.assertLess(norm(sub(x, mine)), 1e-9 * diag)
        reader = vtk.vtkXMLUnstructuredGridReader()
        reader.SetFileName(os.path.join(self.out, "cas_arcs.vtu"))
        reader.Update()
        arcs = reader.GetOutput()
        self.assertGreaterEqual(arcs.GetNumberOfCells(), len(self.doc["edges"]))
        for cid in range(0, arcs.GetNumberOfCells(), 3):
            cell = arcs.GetCell(cid)
            self.assertEqual(cell.GetCellType(), 75)  # VTK_BEZIER_CURVE
            pts = []
            for t in (0.0, 0.35, 0.7, 1.0):
                x = [0.0, 0.0, 0.0]
                cell.EvaluateLocation(vtk.reference(0), [t, 0.0, 0.0], x, [0.0] * 3)
                pts.append(x)
            self.assertLess(circle_distance(*pts), 1e-9 * diag)

    def test_offset_is_circular(self):
        with open(os.path.join(self.out, "cas_offset1.json")) as f:
            off = json.load(f)
        self.assertLess(off["metrics"]["max_face_circularity"], 1e-12)
        for a, b, fr in zip(off["vertices"], self.doc["vertices"], self.doc["frames"]):
            self.assertLess(norm(sub(sub(a, b), [0.2 * x for x in fr[2]])), 1e-12 * 100)

    def test_info_reads_back_what_cas_wrote(self):
        p = run("info", os.path.join(self.out, "cas.json"))
        self.assertIn("cyclidic CAS", p.stdout)
        p = run("info", self.net)
        self.assertIn("Euler characteristic 1", p.stdout)

    def test_runs_are_byte_identical(self):
        out2 = os.path.join(self.tmp, "out2")
        run("cas", self.net, "-o", out2, "--offsets", "0.2")
        for name in ("cas.json", "cas.obj", "cas_patches.vtu", "cas_arcs.vtu", "cas_nodes.vtu"):
            with open(os.path.join(self.out, name), "rb") as a, open(os.path.join(out2, name), "rb") as b:
                self.assertEqual(a.read(), b.read(), name)

    def check_refused(self, args, keyword, outdir=None):
        p = run(*args, expect=2)
        lines = [l for l in p.stderr.splitlines() if l.strip() and not l.startswith("Run with --help")]
        self.assertEqual(len(lines), 1, p.stderr)  # one line naming the problem
        self.assertIn(keyword, lines[0])
        if outdir and os.path.isdir(outdir):
            self.assertEqual([f for f in os.listdir(outdir) if not f.startswith(".")], [],
                             "no partial output may be left")

    def write(self, name, text):
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def test_bad_inputs_are_refused_with_exit_code_2(self):
        with open(self.net) as f:
            lines = f.read().splitlines()
        bumpy = []
        moved = False
        for line in lines:
            if line.startswith("v ") and not moved and len(bumpy) > 20:
                x, y, z = map(float, line.split()[1:4])
                line = f"v {x + 0.05} {y} {z + 0.05}"
                moved = True
            bumpy.append(line)
        cases = [
            (["cas", os.path.join(self.tmp, "missing.obj"), "-o", "x"], "missing.obj"),
            (["cas", self.write("bumpy.obj", "\n".join(bumpy) + "\n"), "-o", os.path.join(self.tmp, "o1")],
             "not circular"),
            (["cas", self.write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"), "-o", os.path.join(self.tmp, "o2")],
             "tri.obj"),
            (["cas", self.write("nan.obj", "v 0 0 0\nv 1 0 0\nv 1 1 nan\nv 0 1 0\nf 1 2 3 4\n"), "-o",
              os.path.join(self.tmp, "o3")], "nan.obj"),
            (["cas", self.write("garbage.obj", "\x01\x02 garbage\x7f\n"), "-o", os.path.join(self.tmp, "o4")],
             "garbage.obj"),
            (["cas", self.write("range.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 9\n"), "-o",
              os.path.join(self.tmp, "o5")], "range.obj"),
            (["cas", self.write("empty.obj", ""), "-o", os.path.join(self.tmp, "o6")], "empty.obj"),
            (["info", self.write("bad.json", "{\"format\": \"dupin.cas\", \"version\": 1}")], "bad.json"),
            (["cas", self.net, "-o", "/proc/dupin_cannot_write_here"], "/proc/dupin_cannot_write_here"),
            (["cas", self.net, "-o", os.path.join(self.tmp, "o7"), "--tolerance", "-1"], "tolerance"),
            (["generate", "dome", "--rows", "0", "-o", os.path.join(self.tmp, "g.obj")], "rows"),
        ]
        for args, keyword in cases:
            with self.subTest(args=args):
                outdir = args[args.index("-o") + 1] if "-o" in args else None
                self.check_refused(args, keyword, outdir)


class DupinVolumeCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_vol_")
        net = os.path.join(cls.tmp, "roof.obj")
        run("generate", "dome", "--rows", 5, "--cols", 7, "--invert", "13,-21,17,25", "-o", net)
        run("cas", net, "-o", os.path.join(cls.tmp, "cas"), "--no-vtk")
        cls.cas = os.path.join(cls.tmp, "cas", "cas.json")
        cls.design = os.path.join(cls.tmp, "design.json")
        with open(cls.design, "w") as f:
            json.dump({"layers": [{"thickness": "0.25 + 0.02*h"}, {"min": 0.2, "max": 0.3}, {"thickness": 0.15}]}, f)
        cls.out = os.path.join(cls.tmp, "vol")
        run("volume", cls.cas, "--design", cls.design, "-o", cls.out)
        with open(os.path.join(cls.out, "volume.json")) as f:
            cls.doc = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_structure_and_metrics(self):
        d = self.doc
        nv = 6 * 8
        self.assertEqual(d["num_layers"], 3)
        self.assertEqual(len(d["vertices"]), 4 * nv)
        self.assertEqual(len(d["layers"]), 4)
        self.assertEqual(len(d["cells"]), 3 * 5 * 7)
        self.assertEqual(len(d["frames"]), 4 * nv)
        m = d["metrics"]
        self.assertLess(m["max_face_circularity"], 1e-10)
        self.assertLess(m["max_cell_orthogonality_error"], 1e-9)
        for c in d["cells"]:
            self.assertEqual(len(c["vertices"]), 8)
            self.assertEqual(len(c["control_points"]), 27)
            self.assertEqual(len(c["weights"]), 27)
        # the bounds layer lies within its bounds, the constant layer is exact
        lay = d["layers"]
        for v in range(nv):
            t2 = norm(sub(d["vertices"][lay[2][v]], d["vertices"][lay[1][v]]))
            self.assertGreaterEqual(t2, 0.2 - 1e-9)
            self.assertLessEqual(t2, 0.3 + 1e-9)
            t3 = norm(sub(d["vertices"][lay[3][v]], d["vertices"][lay[2][v]]))
            self.assertAlmostEqual(t3, 0.15, delta=1e-12)
        # every face of every cell is circular (independent check)
        quads = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
        diag = m["bounding_box_diagonal"]
        for c in d["cells"]:
            p = [d["vertices"][i] for i in c["vertices"]]
            for q in quads:
                self.assertLess(circle_distance(p[q[0]], p[q[1]], p[q[2]], p[q[3]]), 1e-10 * diag)

    def test_vtk_bezier_hexahedra_from_the_file_are_triply_orthogonal(self):
        import vtk
        cells = self.doc["cells"][::7]
        grid = vtk_bezier_hex_grid(cells)
        rng = random.Random(3)
        diag = self.doc["metrics"]["bounding_box_diagonal"]
        for cid, c in enumerate(cells):
            cell = grid.GetCell(cid)
            def at(u, v, s):
                x = [0.0, 0.0, 0.0]
                cell.EvaluateLocation(vtk.reference(0), [u, v, s], x, [0.0] * 27)
                return x
            # corners are the cell's vertices in VTK hexahedron order
            corners = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1)]
            for k, uvs in enumerate(corners):
                self.assertLess(norm(sub(at(*uvs), self.doc["vertices"][c["vertices"][k]])), 1e-9 * diag)
            for _ in range(3):
                u, v, s, h = rng.uniform(0.2, 0.8), rng.uniform(0.2, 0.8), rng.uniform(0.2, 0.8), 1e-5
                fu = sub(at(u + h, v, s), at(u - h, v, s))
                fv = sub(at(u, v + h, s), at(u, v - h, s))
                fs = sub(at(u, v, s + h), at(u, v, s - h))
                for a, b in ((fu, fv), (fu, fs), (fv, fs)):
                    self.assertLess(abs(dot(a, b)) / (norm(a) * norm(b)), 1e-6)
                # coordinate lines are circles
                pts = [at(u, v, t) for t in (0.0, 0.3, 0.6, 1.0)]
                self.assertLess(circle_distance(*pts), 1e-9 * diag)

    def test_constant_layers_and_round_trip_through_info(self):
        out = os.path.join(self.tmp, "const")
        run("volume", self.cas, "--layers", 2, "--thickness", "0.3,0.2", "-o", out)
        with open(os.path.join(out, "volume.json")) as f:
            d = json.load(f)
        self.assertLess(d["metrics"]["max_thickness_error"], 1e-12)
        p = run("info", os.path.join(out, "volume.json"))
        self.assertIn("3D cyclidic structure", p.stdout)

    def test_same_run_twice_is_byte_identical(self):
        out2 = os.path.join(self.tmp, "vol2")
        run("volume", self.cas, "--design", self.design, "-o", out2)
        with open(os.path.join(self.out, "volume.json"), "rb") as a, open(os.path.join(out2, "volume.json"), "rb") as b:
            self.assertEqual(a.read(), b.read())

    def test_bad_volume_inputs(self):
        def bad(args, keyword):
            p = run(*args, expect=2)
            lines = [l for l in p.stderr.splitlines() if l.strip() and not l.startswith("Run with --help")]
            self.assertEqual(len(lines), 1, p.stderr)
            self.assertIn(keyword, lines[0])
        def write(name, text):
            path = os.path.join(self.tmp, name)
            with open(path, "w") as f:
                f.write(text)
            return path
        o = os.path.join(self.tmp, "bad_out")
        bad(["volume", self.cas, "-o", o], "thickness")
        bad(["volume", self.cas, "--thickness", "-0.1", "-o", o], "positive")
        bad(["volume", self.cas, "--layers", 3, "--thickness", "0.1,0.2", "-o", o], "one per layer")
        bad(["volume", self.cas, "--design", write("d1.json", '{"layers": [{"thikness": 0.1}]}'), "-o", o], "thikness")
        bad(["volume", self.cas, "--design", write("d2.json", '{"layers": [{"thickness": "0.1 + q"}]}'), "-o", o], "q")
        bad(["volume", self.cas, "--design", write("d3.json", '{"layers": [{"thickness": "0.1 - 0.1*h"}]}'), "-o", o],
            "non-positive")
        bad(["volume", self.cas, "--design", write("d4.json", "[1, 2"), "-o", o], "d4.json")
        bad(["volume", self.cas, "--thickness-field", write("f.txt", "0.1\n0.2\n"), "-o", o], "expected 48 values")
        bad(["volume", write("notcas.json", '{"format": "x"}'), "--thickness", "0.1", "-o", o], "format")
        self.assertFalse(os.path.exists(os.path.join(o, "volume.json")))


class DupinShellCli(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_shell_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def design(self, name, doc):
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            json.dump(doc, f)
        return path

    def test_small_design_end_to_end(self):
        d = self.design("small.json", {
            "base": {"generate": {"kind": "cyclide", "rows": 4, "cols": 6}},
            "layers": [{"min": 0.28, "max": 0.34}, {"thickness": 0.2}],
            "outputs": {"vdb": False, "png": False, "tets": False}})
        out = os.path.join(self.tmp, "small")
        p = run("shell", d, "-o", out)
        self.assertIn("summary", p.stdout)
        with open(os.path.join(out, "volume.json")) as f:
            vol = json.load(f)
        self.assertEqual(len(vol["cells"]), 2 * 4 * 6)
        self.assertLess(vol["metrics"]["max_face_circularity"], 1e-10)
        with open(os.path.join(out, "cas.json")) as f:
            cas = json.load(f)
        self.assertEqual(len(cas["faces"]), 24)
        # The expression "0.3 + 0.01*h" over this coarse cyclide was once met at the vertices by a
        # layer 0.057 .. 0.66 thick across its cells (issue 13); now the cells are as thick inside
        # as at their corners.
        d = self.design("pinch.json", {
            "base": {"generate": {"kind": "cyclide", "rows": 4, "cols": 6}},
            "layers": [{"thickness": "0.3 + 0.01*h"}, {"thickness": 0.2}],
            "outputs": {"vdb": False, "png": False, "tets": False}})
        run("shell", d, "-o", os.path.join(self.tmp, "pinch"))
        with open(os.path.join(self.tmp, "pinch", "volume.json")) as f:
            vol = json.load(f)
        for c in vol["cells"]:
            self.assertGreater(c["min_thickness"], 0.9 * c["thickness"])

    def test_same_design_twice_gives_identical_files(self):
        d = self.design("twice.json", {
            "base": {"generate": {"kind": "dome", "rows": 4, "cols": 5, "height": 6, "invert": [13, -21, 17, 25]}},
            "layers": [{"thickness": "0.3 + 0.01*h"}, {"min": 0.1, "max": 0.2}],
            "outputs": {"vtk": {"subdivide": 2}, "vdb": False, "png": False}})
        outs = [os.path.join(self.tmp, "twice_a"), os.path.join(self.tmp, "twice_b")]
        for out in outs:
            run("shell", d, "-o", out)
        names = ["cas.json", "volume.json", "cells.vtu", "cells_linear.vtu", "layers.vtm", "cas_patches.vtu"]
        names += [os.path.join("layers", f) for f in sorted(os.listdir(os.path.join(outs[0], "layers")))]
        self.assertGreater(len(names), 6)
        for name in names:
            with open(os.path.join(outs[0], name), "rb") as a, open(os.path.join(outs[1], name), "rb") as b:
                self.assertEqual(a.read(), b.read(), name)

    def test_base_mesh_from_file_relative_to_the_design(self):
        run("generate", "sphere", "--rows", 3, "--cols", 4, "-o", os.path.join(self.tmp, "ball.obj"))
        d = self.design("from_file.json", {"base": {"mesh": "ball.obj"}, "layers": [{"min": 0.2, "max": 0.4}],
                                           "outputs": {"vdb": False, "png": False}})
        run("shell", d, "-o", os.path.join(self.tmp, "ff"))
        self.assertTrue(os.path.exists(os.path.join(self.tmp, "ff", "volume.json")))

    def test_picture_without_a_display_is_refused_before_any_work(self):
        d = self.design("png.json", {"base": {"generate": {"kind": "dome", "rows": 2, "cols": 3}},
                                     "layers": [{"thickness": 0.1}], "outputs": {"vdb": False}})
        out = os.path.join(self.tmp, "png_out")
        env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
        p = subprocess.run([DUPIN, "shell", d, "-o", out], capture_output=True, text=True, env=env, timeout=60)
        self.assertEqual(p.returncode, 2, p.stderr)
        self.assertIn("xvfb-run", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "volume.json")))

    def test_bad_designs_name_the_key(self):
        cases = [
            ({"base": {"generate": {"kind": "dome"}}, "layers": [{"thickness": 0.1}], "output": {}}, "output"),
            ({"base": {"generate": {"kind": "blob"}}, "layers": [{"thickness": 0.1}]}, "base.generate.kind"),
            ({"base": {"generate": {"kind": "dome", "rows": "8"}}, "layers": [{"thickness": 0.1}]}, "rows"),
            ({"base": {"mesh": "missing.obj"}, "layers": [{"thickness": 0.1}]}, "missing.obj"),
            ({"base": {"generate": {"kind": "dome"}}, "layers": []}, "layers"),
            ({"base": {"generate": {"kind": "dome"}}, "layers": [{"thickness": -1}]}, "layers[0].thickness"),
            ({"layers": [{"thickness": 0.1}]}, "base"),
            ({"base": {"generate": {"kind": "dome"}}, "layers": [{"thickness": 0.1}], "outputs": {"png": {"size": [1, 2]}}},
             "outputs.png.size"),
        ]
        for i, (doc, keyword) in enumerate(cases):
            with self.subTest(keyword=keyword):
                out = os.path.join(self.tmp, f"bad{i}")
                p = run("shell", self.design(f"bad{i}.json", doc), "-o", out, "--no-png", expect=2)
                lines = [l for l in p.stderr.splitlines() if l.strip()]
                self.assertEqual(len(lines), 1, p.stderr)
                self.assertIn(keyword, lines[0])
                self.assertFalse(os.path.exists(os.path.join(out, "volume.json")))


if __name__ == "__main__":
    DUPIN, DATA = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
