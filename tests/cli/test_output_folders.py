#!/usr/bin/python3
"""Output folders, units and honest messages (issue 12), through the dupin program.

The output-folder rule (docs/output-folders.md): dupin lists what it wrote in
OUTDIR/.dupin-manifest.json, replaces or removes only those files, refuses a folder with other
files unless --force, and a failed run leaves the folder as it was. Checked here on the file
system itself (hashes of every file before and after).
Usage: test_output_folders.py DUPIN_EXECUTABLE DATA_DIR"""
import hashlib
import json
import math
import os
import re
import shutil
import sys
import tempfile
import unittest

from command import run_command
from geometry_oracles import norm, sub, vtk_bezier_hex_grid, vtk_cell_jacobians

DUPIN = None
DATA = None
MANIFEST = ".dupin-manifest.json"


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=300)


def snapshot(folder):
    """Relative path -> sha256 of every file under `folder`."""
    out = {}
    for root, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            with open(path, "rb") as f:
                out[os.path.relpath(path, folder)] = hashlib.sha256(f.read()).hexdigest()
    return out


def vertical_lines(vol, n=4):
    """(cell, i, j, bottom, top) for the vertical coordinate line at (u, v) = (i/n, j/n) of every
    cell of a volume.json, its ends evaluated by VTK's own rational Bezier hexahedron."""
    import vtk

    grid = vtk_bezier_hex_grid(vol["cells"])
    for cid, c in enumerate(vol["cells"]):
        cell = grid.GetCell(cid)
        for i in range(n + 1):
            for j in range(n + 1):
                ends = []
                for s in (0.0, 1.0):
                    x = [0.0, 0.0, 0.0]
                    cell.EvaluateLocation(vtk.reference(0), [i / n, j / n, s], x, [0.0] * 27)
                    ends.append(x)
                yield c, i, j, ends[0], ends[1]


def manifest(folder):
    with open(os.path.join(folder, MANIFEST)) as f:
        return sorted(entry["path"] for entry in json.load(f)["files"])


def small_design(path, **outputs):
    doc = {
        "name": "small dome",
        "base": {"generate": {"kind": "dome", "rows": 4, "cols": 6, "radius": 10, "height": 6,
                              "polar": [15, 75], "azimuth": [0, 120]}},
        "layers": [{"thickness": 0.3}, {"thickness": 0.2}],
        "outputs": {"vdb": {"voxel": 0.1}, "tets": True, "png": False, **outputs},
    }
    with open(path, "w") as f:
        json.dump(doc, f)
    return path


class ShellOutputFolder(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="dupin_outdir_")
        self.design = small_design(os.path.join(self.tmp, "design.json"))
        self.out = os.path.join(self.tmp, "out")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_the_manifest_lists_exactly_the_files_of_the_run(self):
        run("shell", self.design, "-o", self.out)
        files = set(snapshot(self.out)) - {MANIFEST}
        self.assertEqual(set(manifest(self.out)), files)
        for name in ("shell.vdb", "tets.vtu", "cells.vtu", "layers.vtm", "volume.json"):
            self.assertIn(name, files)
        self.assertTrue(any(f.startswith("layers" + os.sep) for f in files))

    def test_a_rerun_with_fewer_outputs_does_not_keep_stale_files(self):
        run("shell", self.design, "-o", self.out)
        first = snapshot(self.out)
        self.assertIn("shell.vdb", first)
        run("shell", self.design, "-o", self.out, "--no-vdb", "--no-tets")
        second = snapshot(self.out)
        self.assertNotIn("shell.vdb", second, "a file of the earlier run would mix two runs")
        self.assertNotIn("tets.vtu", second)
        self.assertEqual(set(manifest(self.out)), set(second) - {MANIFEST})
        self.assertEqual(first["volume.json"], second["volume.json"], "the same job gives the same file")

    def test_a_folder_with_a_users_file_is_refused_and_forced_keeps_the_file(self):
        run("shell", self.design, "-o", self.out)
        mine = os.path.join(self.out, "layers", "mine.txt")
        with open(mine, "w") as f:
            f.write("my notes")
        before = snapshot(self.out)
        p = run("shell", self.design, "-o", self.out, expect=2)
        self.assertIn("mine.txt", p.stderr)
        self.assertIn("--force", p.stderr)
        self.assertEqual(snapshot(self.out), before, "a refused run changes nothing")
        run("shell", self.design, "-o", self.out, "--force", "--no-vdb")
        with open(mine) as f:
            self.assertEqual(f.read(), "my notes")
        self.assertNotIn("shell.vdb", snapshot(self.out))
        self.assertNotIn(os.path.join("layers", "mine.txt"), manifest(self.out))
        # The user's file is still foreign: the next run without --force is refused again.
        run("shell", self.design, "-o", self.out, expect=2)

    def test_a_failed_run_leaves_the_previous_outputs_untouched(self):
        run("shell", self.design, "-o", self.out, "--no-tets")
        before = snapshot(self.out)
        bad = os.path.join(self.tmp, "bad.json")
        with open(self.design) as f:
            doc = json.load(f)
        doc["layers"][1] = {"thickness": "0.2 - 0.1 * h"}  # negative above h = 2: refused mid-run
        with open(bad, "w") as f:
            json.dump(doc, f)
        p = run("shell", bad, "-o", self.out, expect=2)
        self.assertIn("bad.json", p.stderr)
        self.assertEqual(snapshot(self.out), before)
        self.assertFalse([n for n in os.listdir(self.out) if n.startswith(".dupin-staging")])

    def test_a_new_folder_of_a_failed_run_is_removed(self):
        out = os.path.join(self.tmp, "new", "deeper")
        bad = os.path.join(self.tmp, "bad.json")
        with open(bad, "w") as f:
            json.dump({"base": {"generate": {"kind": "dome"}}, "layers": [{"thickness": -1}]}, f)
        run("shell", bad, "-o", out, expect=2)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "new")))


class OtherCommandsFollowTheSameRule(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_outdir_cmds_")
        cls.net = os.path.join(cls.tmp, "net.obj")
        run("generate", "dome", "--rows", 4, "--cols", 5, "-o", cls.net)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_cas_into_the_folder_of_its_input_needs_force(self):
        folder = os.path.join(self.tmp, "work")
        os.makedirs(folder, exist_ok=True)
        mesh = os.path.join(folder, "net.obj")
        shutil.copy(self.net, mesh)
        p = run("cas", mesh, "-o", folder, expect=2)
        self.assertIn("net.obj", p.stderr)
        self.assertEqual(os.listdir(folder), ["net.obj"])
        run("cas", mesh, "-o", folder, "--force")
        self.assertIn("cas.json", manifest(folder))
        self.assertNotIn("net.obj", manifest(folder))
        with open(mesh, "rb") as a, open(self.net, "rb") as b:
            self.assertEqual(a.read(), b.read(), "the input is kept")
        run("cas", mesh, "-o", folder, "--force", "--no-vtk")
        self.assertFalse(os.path.exists(os.path.join(folder, "cas_patches.vtu")), "stale VTK file removed")

    def test_volume_and_fit_refuse_a_foreign_file_before_the_work(self):
        cas_dir = os.path.join(self.tmp, "cas")
        run("cas", self.net, "-o", cas_dir)
        vol_dir = os.path.join(self.tmp, "vol")
        os.makedirs(vol_dir, exist_ok=True)
        with open(os.path.join(vol_dir, "readme.txt"), "w") as f:
            f.write("x")
        cas_json = os.path.join(cas_dir, "cas.json")
        p = run("volume", cas_json, "--thickness", 0.2, "-o", vol_dir, expect=2)
        self.assertIn("readme.txt", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(vol_dir, "volume.json")))
        run("volume", cas_json, "--thickness", 0.2, "-o", vol_dir, "--force")
        self.assertEqual(manifest(vol_dir), ["volume.json"])
        surface = os.path.join(self.tmp, "saddle.obj")
        run("surface", "saddle", "--resolution", 12, "-o", surface)
        fit_dir = os.path.join(self.tmp, "fit")
        os.makedirs(fit_dir, exist_ok=True)
        with open(os.path.join(fit_dir, "keep.txt"), "w") as f:
            f.write("x")
        p = run("fit", surface, "--type", "hex", "--count", 60, "--no-png", "-o", fit_dir, expect=2)
        self.assertIn("keep.txt", p.stderr)
        self.assertNotIn("initial", p.stdout, "refused before any work")


class VolumeNamesTheRealCause(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_cause_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_a_folded_cas_is_blamed_not_the_thickness(self):
        # One circular quad whose vertices go round the circle out of order: a crossed face. Its
        # patch folds, so every cell over it is inverted at any thickness.
        mesh = os.path.join(self.tmp, "crossed.obj")
        with open(mesh, "w") as f:
            for a in (0, 170, 50, 250):
                f.write(f"v {math.cos(math.radians(a))} {math.sin(math.radians(a))} 0\n")
            f.write("f 1 2 3 4\n")
        # dupin cas refuses it: it crosses itself (the quality gate, issue 14) and its patch runs
        # along the other arcs of its sides (torn, issue 13). Written only when both are allowed, to
        # check that `dupin volume` blames the CAS too.
        p = run("cas", mesh, "-o", os.path.join(self.tmp, "refused"), expect=3)
        self.assertIn("1 self-crossing quad(s) (faces 0)", p.stderr)
        self.assertIn("[relax: --allow-folds]", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "refused")))
        p = run("cas", mesh, "-o", os.path.join(self.tmp, "refused"), "--allow-folds", expect=3)
        self.assertIn("torn", p.stderr)
        self.assertIn("--allow-torn-edges", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "refused")))
        run("cas", mesh, "-o", os.path.join(self.tmp, "crossed"), "--allow-torn-edges", "--allow-folds")
        cas_json = os.path.join(self.tmp, "crossed", "cas.json")
        for t in (0.001, 0.1):
            with self.subTest(thickness=t):
                out = os.path.join(self.tmp, f"v{t}")
                # Refused first by the gate of `dupin volume`, then (folds allowed) by the cells.
                p = run("volume", cas_json, "--thickness", t, "-o", out, expect=3)
                self.assertIn(f"the cyclidic CAS of {cas_json} is not a fair CAS", p.stderr)
                self.assertIn("[relax: --allow-folds]", p.stderr)
                self.assertNotIn("thinner", p.stderr)
                self.assertFalse(os.path.exists(out))
                p = run("volume", cas_json, "--thickness", t, "-o", out, "--allow-folds", expect=3)
                self.assertIn(cas_json, p.stderr)
                self.assertIn("torn", p.stderr)
                self.assertNotIn("thinner", p.stderr)
                self.assertFalse(os.path.exists(out))

    def test_solved_layers_are_valid_inside_or_refused(self):
        # Issue 13: a nearly constant expression layer (0.2 .. 0.26) over a small dome was once met
        # at the vertices by a layer folding between them (Jacobian < 0 inside, 0.016 thick at
        # mid-edge). Now it is accepted only as a valid layer: VTK's own evaluation of the written
        # cells finds no fold, and the cells are as thick inside as the wish.
        design = os.path.join(self.tmp, "fold.json")
        with open(design, "w") as f:
            json.dump({"base": {"generate": {"kind": "dome", "rows": 4, "cols": 6, "radius": 10, "height": 6,
                                             "polar": [15, 75], "azimuth": [0, 120]}},
                       "layers": [{"thickness": 0.3}, {"thickness": "0.2 + 0.01 * h"}],
                       "outputs": {"vdb": False, "png": False}}, f)
        out = os.path.join(self.tmp, "fold_out")
        run("shell", design, "-o", out)
        with open(os.path.join(out, "volume.json")) as f:
            vol = json.load(f)
        self.assertEqual(vol["metrics"]["num_folded_cells"], 0)
        self.assertGreater(min(min(d) / max(d) for d in vtk_cell_jacobians(vol["cells"], n=2)), 0.0)
        top = [c for c in vol["cells"] if c["vertices"][4] >= len(vol["vertices"]) * 2 // 3]
        self.assertTrue(top)
        self.assertGreater(min(c["min_thickness"] for c in top), 0.19)
        # A wish no circular layer over this coarse cyclide can follow (0.05 .. 1.8 across it) is met
        # at the vertices only by cells that fold or pinch inside: refused, exit 3, naming the cells
        # and what to change, nothing written.
        with open(design, "w") as f:
            json.dump({"base": {"generate": {"kind": "cyclide", "rows": 4, "cols": 6}},
                       "layers": [{"thickness": "0.05 + 0.3*h"}, {"thickness": 0.2}],
                       "outputs": {"vdb": False, "png": False}}, f)
        out = os.path.join(self.tmp, "pinch_out")
        p = run("shell", design, "-o", out, expect=3)
        self.assertRegex(p.stderr, r"layer 1: the cells over face\(s\) [0-9, .()a-z]+ (pinch|fold inside)")
        self.assertIn("smoother", p.stderr)
        self.assertFalse(os.path.exists(out))

    def test_a_layer_off_its_thickness_is_refused(self):
        # A circular grid layer has 3 + m + n parameters: over a cyclide it cannot follow
        # 0.3 + 0.01 sin(x), and the solve misses it at some vertex by over 5 %. Refused (exit 3)
        # naming the option; accepted with it, the written cells show here, measured from the
        # control points by VTK's own evaluation, that the refusal was right. A wish it can follow
        # (a ring with 0.4 + 0.002 h) passes, and the same measurement finds every vertical chord
        # within 5 % of the wish at its cell's corners.
        def worst_ratio(vol, layer, wish):
            V = vol["vertices"]
            worst = 1.0
            for c, _, _, bottom, top in vertical_lines(vol):
                if c["layer"] != layer:
                    continue
                targets = [wish(V[v]) for v in c["vertices"][:4]]
                t = norm(sub(top, bottom))
                worst = max(worst, min(targets) / t, t / max(targets))
            return worst

        def vertex_errors(vol, wish):
            # |chord - wish| / wish at every vertex of layer 1 (vertices are stored layer by layer)
            V = vol["vertices"]
            n = len(V) // (vol["num_layers"] + 1)
            return [abs(norm(sub(V[n + v], V[v])) - wish(V[v])) / wish(V[v]) for v in range(n)]

        design = os.path.join(self.tmp, "off.json")
        with open(design, "w") as f:
            json.dump({"base": {"generate": {"kind": "cyclide"}},
                       "layers": [{"thickness": "0.3 + 0.01*sin(x)"}],
                       "outputs": {"vdb": False, "png": False}}, f)
        out = os.path.join(self.tmp, "off_out")
        p = run("shell", design, "-o", out, expect=3)
        self.assertIn("layer 1 is off its thickness", p.stderr)
        self.assertIn("--thickness-tolerance", p.stderr)
        self.assertFalse(os.path.exists(out))
        run("shell", design, "-o", out, "--thickness-tolerance", 1)
        with open(os.path.join(out, "volume.json")) as f:
            vol = json.load(f)
        wish = lambda x: 0.3 + 0.01 * math.sin(x[0])
        self.assertGreater(max(vertex_errors(vol, wish)), 0.05)

        with open(design, "w") as f:
            json.dump({"base": {"generate": {"kind": "hyperboloid", "rows": 2, "cols": 8, "closed": True}},
                       "layers": [{"thickness": "0.4 + 0.002*h"}],
                       "outputs": {"vdb": False, "png": False}}, f)
        out = os.path.join(self.tmp, "ring_out")
        run("shell", design, "-o", out)
        with open(os.path.join(out, "volume.json")) as f:
            vol = json.load(f)
        zmin = min(x[2] for x in vol["vertices"])
        wish = lambda x: 0.4 + 0.002 * (x[2] - zmin)
        self.assertLessEqual(max(vertex_errors(vol, wish)), 0.05)
        self.assertLessEqual(worst_ratio(vol, 1, wish), 1.05)

    def test_an_expression_layer_holds_inside_its_cells(self):
        # Issue 13: thickness is a property of the cell. Over a closed dome ring the circular layer
        # that meets 0.3 + 0.05 h at its vertices alone is 0.026 off it inside the cells; the solve
        # now fits the cells' mid-edges and centres too. Measured here by VTK's own evaluation of the
        # written cells on a 5 x 5 grid of each cell's (u, v): the chord of every vertical line
        # against the wish where the line leaves the CAS.
        design = os.path.join(self.tmp, "inside.json")
        with open(design, "w") as f:
            json.dump({"base": {"generate": {"kind": "dome", "rows": 3, "cols": 8, "closed": True}},
                       "layers": [{"thickness": "0.3 + 0.05*h"}],
                       "outputs": {"vdb": False, "png": False}}, f)
        out = os.path.join(self.tmp, "inside_out")
        run("shell", design, "-o", out)
        with open(os.path.join(out, "volume.json")) as f:
            vol = json.load(f)
        V = vol["vertices"]
        n = len(V) // (vol["num_layers"] + 1)
        zmin = min(x[2] for x in V[:n])
        wish = lambda x: 0.3 + 0.05 * (x[2] - zmin)
        worst_inside = worst_corner = 0.0
        for _, i, j, bottom, top in vertical_lines(vol):
            err = abs(norm(sub(top, bottom)) - wish(bottom))
            if i % 4 == 0 and j % 4 == 0:
                worst_corner = max(worst_corner, err)
            else:
                worst_inside = max(worst_inside, err)
        self.assertLess(worst_corner, 2e-4)
        self.assertLess(worst_inside, 2e-4)
        self.assertLess(vol["solve"][0]["max_interior_thickness_error"], 2e-4)

    def test_a_fold_of_the_thickness_names_the_option_not_arguments(self):
        net = os.path.join(self.tmp, "torus.obj")
        run("generate", "torus", "--rows", 4, "--cols", 6, "-o", net)
        run("cas", net, "-o", os.path.join(self.tmp, "torus"))
        p = run("volume", os.path.join(self.tmp, "torus", "cas.json"), "--thickness", 15, "-o",
                os.path.join(self.tmp, "tv"), expect=2)
        self.assertIn("--thickness: layer 1", p.stderr)
        self.assertIn("inverted", p.stderr)
        self.assertNotIn("<arguments>", p.stderr)


class Units(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_units_")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def design(self, name, radius, thickness, units=None, voxel=None):
        doc = {"base": {"generate": {"kind": "dome", "rows": 4, "cols": 6, "radius": radius, "height": radius,
                                     "polar": [15, 75], "azimuth": [0, 120]}},
               "layers": [{"thickness": thickness}],
               "outputs": {"vdb": {"voxel": voxel} if voxel else False, "png": False}}
        if units:
            doc["units"] = units
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            json.dump(doc, f)
        return path

    def test_a_millimetre_model_with_metre_layers_is_warned_about(self):
        # A dome of 12 m modelled in millimetres, with a 0.3 "m" layer: 1.4e-5 of the diagonal.
        path = self.design("mm.json", 12000, 0.3, units="mm")
        p = run("shell", path, "-o", os.path.join(self.tmp, "mm"))
        self.assertRegex(p.stderr, r"warning: layer 1: a thickness of 0\.3 mm is [0-9.e-]+ of the size")
        self.assertIn("mm^3", p.stdout)
        self.assertNotIn("m^3 ", p.stdout.replace("mm^3", ""))
        # The diagonal is printed with its unit; the thickness 0.3 mm with its own.
        self.assertRegex(p.stdout, r"thickness 0\.3 mm \.\. 0\.3 mm")

    def test_without_units_the_warning_asks_for_them(self):
        path = self.design("nounits.json", 12000, 0.3)
        p = run("shell", path, "-o", os.path.join(self.tmp, "nounits"))
        self.assertIn("\"units\"", p.stderr)
        self.assertIn("cubic model units", p.stdout)

    def test_a_fitting_thickness_is_not_warned_about_and_units_come_from_the_flag(self):
        path = self.design("fine.json", 12, 0.3)
        p = run("shell", path, "-o", os.path.join(self.tmp, "fine"), "--units", "m")
        self.assertNotIn("warning", p.stderr)
        self.assertRegex(p.stdout, r"volume\s+[0-9.e+]+ m\^3")

    def test_a_layer_thicker_than_a_fifth_of_the_model_is_warned_about(self):
        path = self.design("thick.json", 1, 0.45, units="m")
        p = run("shell", path, "-o", os.path.join(self.tmp, "thick"), expect=None)
        self.assertIn("a thickness of 0.45 m is", p.stderr)

    def test_bad_units_name_the_key(self):
        path = self.design("badunits.json", 12, 0.3, units="meters")
        p = run("shell", path, "-o", os.path.join(self.tmp, "badunits"), expect=2)
        self.assertIn("badunits.json", p.stderr)
        self.assertIn("units", p.stderr)
        run("shell", self.design("ok.json", 12, 0.3), "-o", os.path.join(self.tmp, "x"), "--units", "yards",
            expect=2)

    def test_volume_prints_units(self):
        net = os.path.join(self.tmp, "net.obj")
        run("generate", "dome", "--rows", 4, "--cols", 5, "-o", net)
        run("cas", net, "-o", os.path.join(self.tmp, "cas"))
        p = run("volume", os.path.join(self.tmp, "cas", "cas.json"), "--thickness", 0.2, "--units", "ft", "-o",
                os.path.join(self.tmp, "vol"))
        self.assertRegex(p.stdout, r"total volume\s+[0-9.e+]+ ft\^3")

    def test_the_voxel_warning_states_the_ratio(self):
        # Layer 0.05 at voxel 0.1: half a voxel.
        path = self.design("voxel.json", 12, 0.05, units="m", voxel=0.1)
        p = run("shell", path, "-o", os.path.join(self.tmp, "voxel"))
        m = re.search(r"thinnest layer \(([0-9.e-]+)\) is only ([0-9.e-]+) voxels thick", p.stderr)
        self.assertIsNotNone(m, p.stderr)
        self.assertAlmostEqual(float(m.group(2)), float(m.group(1)) / 0.1, delta=0.01)
        self.assertAlmostEqual(float(m.group(2)), 0.5, delta=0.01)

    def test_the_demo_design_prints_no_warning(self):
        p = run("shell", os.path.join(DATA, "designs", "default.json"), "-o", os.path.join(self.tmp, "demo"),
                "--no-png", "--no-tets", "--no-step")
        self.assertNotIn("warning", p.stderr)


if __name__ == "__main__":
    DUPIN, DATA = sys.argv[1], sys.argv[2]
    unittest.main(argv=sys.argv[:1] + sys.argv[3:], verbosity=2)
