#!/usr/bin/python3
"""dupin sweep end to end (issue 18): a study as a Snakemake workflow, judged by separate runs.
- a sweep of 2 layer counts x 2 thicknesses x 2 mesh sizes over a tiny dome runs through snakemake;
  every row of results.csv equals what this test gets from its own `dupin shell` run of the design it
  builds itself from the base design and the row's parameters (sizes, volumes per layer summed here
  from the cells of volume.json, thickness errors, residuals), and the parameters reached the design
  (faces = rows x 4, layer count, the first layer's thickness as measured in volume.json);
- a second run executes nothing: snakemake says so and no case's result.json, nor results.csv, is
  rewritten (mtimes);
- a case that fails on purpose (a thickness no circular layer can follow: exit 3) is a row with the
  exit code and the message that a single run of it prints; the study still exits 0 and lists it;
- a dof sweep over grids: the d.o.f. of the next layer equals 3 + m + n (this file's formula);
- refusals: bad manifests exit 2 naming the field, without creating the folder; a non-empty folder
  that is no sweep, or a sweep of another manifest, is refused (exit 2) and its files kept; a
  snakemake that fails (a profile that does not exist) gives exit 3.
Usage: test_sweep.py DUPIN_EXECUTABLE DATA_DIR [CLASS] (CLASS: Study, FailedCase, DofGrids, Refusals, BundledManifests)"""
import copy
import csv
import json
import math
import os
import shutil
import sys
import tempfile
import unittest

from command import run_command

DUPIN = None
DATA = None


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=300)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def close(a, b, rel=1e-12):
    return abs(float(a) - float(b)) <= rel * max(1.0, abs(float(a)), abs(float(b)))


class SweepCase(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin-sweep-")
        with open(os.path.join(DATA, "sweeps", "dome_small.json")) as f:
            cls.base = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def write_manifest(self, name, doc):
        path = os.path.join(self.tmp, name)
        with open(path, "w") as f:
            json.dump(doc, f)
        return path

    def single_run(self, design, name):
        """The test's own `dupin shell` run of `design`: (exit code, stderr, volume.json, cas.json)."""
        path = os.path.join(self.tmp, name + ".json")
        with open(path, "w") as f:
            json.dump(design, f)
        out = os.path.join(self.tmp, name)
        p = run("shell", path, "-o", out, expect=None)
        if p.returncode != 0:
            return p.returncode, p.stderr, None, None
        with open(os.path.join(out, "volume.json")) as f:
            volume = json.load(f)
        with open(os.path.join(out, "cas.json")) as f:
            cas = json.load(f)
        return 0, p.stderr, volume, cas


class Study(SweepCase):
    def test_study_and_rerun(self):
        manifest = os.path.join(DATA, "sweeps", "thickness_layers_mesh.json")
        out = os.path.join(self.tmp, "study")
        p = run("sweep", manifest, "-o", out, "--cores", "2")
        self.assertIn("8 cases: 8 ok, 0 failed", p.stdout)
        rows = read_csv(os.path.join(out, "results.csv"))
        self.assertEqual(len(rows), 8)
        combos = {(r["layers"], r["thickness"], r["rows"]) for r in rows}
        self.assertEqual(combos, {(l, t, m) for l in ("1", "2") for t in ("0.25", "0.4") for m in ("3", "4")})
        png = os.path.join(out, "summary.png")
        with open(png, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        for row in rows:
            layers, thickness, m = int(row["layers"]), float(row["thickness"]), int(row["rows"])
            design = copy.deepcopy(self.base)
            design["layers"] = [{"thickness": 0.2} for _ in range(layers)]
            design["layers"][0]["thickness"] = thickness
            design["base"]["generate"]["rows"] = m
            code, _, volume, cas = self.single_run(design, "single_" + row["case"])
            self.assertEqual(code, 0)
            self.assertEqual(row["status"], "ok")
            self.assertEqual(row["exit_code"], "0")
            vm, cm = volume["metrics"], cas["metrics"]
            # the parameters reached the design
            self.assertEqual(cm["num_faces"], m * 4)
            self.assertEqual(vm["num_layers"], layers)
            self.assertTrue(close(vm["layer_thickness_min"][0], thickness, 1e-9))
            self.assertTrue(close(vm["layer_thickness_max"][0], thickness, 1e-9))
            # the row holds the single run's numbers
            self.assertEqual(int(row["num_vertices"]), cm["num_vertices"])
            self.assertEqual(int(row["num_faces"]), m * 4)
            self.assertEqual(int(row["num_cells"]), len(volume["cells"]))
            self.assertEqual(int(row["cells"]), len(volume["cells"]))
            for key in ("total_volume", "max_thickness_error", "rms_thickness_error", "max_face_circularity"):
                self.assertTrue(close(row[key], vm[key]), (row["case"], key, row[key], vm[key]))
            self.assertTrue(close(row["cas_s_cons"], cm["s_cons"]))
            self.assertTrue(close(row["holonomy"], cm["holonomy_face"]))
            for k in range(1, layers + 1):
                own = sum(c["volume"] for c in volume["cells"] if c["layer"] == k)
                self.assertTrue(close(row[f"layer{k}_volume"], own), (row["case"], k))
                solve = volume["solve"][k - 1]
                self.assertTrue(close(row[f"layer{k}_max_thickness_error"], solve["max_thickness_error"]))
            self.assertGreater(float(row["seconds"]), 0.0)

        # A rerun executes nothing.
        results = [os.path.join(out, "cases", r["case"], "result.json") for r in rows]
        before = {f: os.stat(f).st_mtime_ns for f in results + [os.path.join(out, "results.csv")]}
        p = run("sweep", manifest, "-o", out, "--cores", "2")
        self.assertIn("Nothing to be done", p.stdout)
        self.assertEqual(before, {f: os.stat(f).st_mtime_ns for f in before})
        with open(os.path.join(out, "snakemake.log")) as f:
            self.assertNotIn("rule case:", f.read())

        # Another manifest into this folder is refused, and nothing in it is touched.
        other = self.write_manifest("other.json", {"command": "shell", "design": self.base, "parameters": [
            {"name": "rows", "path": "/base/generate/rows", "values": [3]}]})
        p = run("sweep", other, "-o", out, expect=2)
        self.assertIn("another manifest", p.stderr)
        self.assertEqual(before, {f: os.stat(f).st_mtime_ns for f in before})


class FailedCase(SweepCase):
    def test_failed_case_is_a_row(self):
        bad_thickness = "0.2 + 0.5 * abs(sin(3*x))"
        manifest = self.write_manifest("fail.json", {
            "name": "one case fails", "command": "shell", "design": os.path.join(DATA, "sweeps", "dome_small.json"),
            "parameters": [{"name": "thickness", "path": "/layers/0/thickness", "values": [0.25, bad_thickness]}]})
        out = os.path.join(self.tmp, "fail")
        p = run("sweep", manifest, "-o", out, "--cores", "2")
        self.assertIn("2 cases: 1 ok, 1 failed", p.stdout)
        rows = {r["thickness"]: r for r in read_csv(os.path.join(out, "results.csv"))}
        design = copy.deepcopy(self.base)
        design["layers"][0]["thickness"] = bad_thickness
        code, stderr, _, _ = self.single_run(design, "single_fail")
        self.assertEqual(code, 3)
        message = [l for l in stderr.splitlines() if l.startswith("dupin: failed")][0]
        row = rows[bad_thickness]
        self.assertEqual((row["status"], row["exit_code"]), ("failed", "3"))
        self.assertEqual(row["message"], message.strip())
        self.assertIn("off its thickness", row["message"])
        self.assertIn(row["case"], p.stdout)
        self.assertEqual(rows["0.25"]["status"], "ok")


class DofGrids(SweepCase):
    def test_dof_grids(self):
        manifest = self.write_manifest("dof.json", {
            "command": "dof", "mesh": {"generate": {"kind": "cyclide", "rows": 2, "cols": 2}}, "options": {"layers": 1},
            "parameters": [{"name": "m", "path": "/mesh/generate/rows", "values": [1, 3]},
                           {"name": "n", "path": "/mesh/generate/cols", "values": [2]}]})
        out = os.path.join(self.tmp, "dof")
        run("sweep", manifest, "-o", out, "--cores", "2")
        rows = read_csv(os.path.join(out, "results.csv"))
        self.assertEqual(len(rows), 2)
        for r in rows:
            m, n = int(r["m"]), int(r["n"])
            self.assertEqual(int(r["layers_dof"]), 3 + m + n, r)
            self.assertEqual(int(r["layers_unknowns"]), 3 * (m + 1) * (n + 1))


class Refusals(SweepCase):
    def test_refusals(self):
        design = os.path.join(DATA, "sweeps", "dome_small.json")
        cases = [
            ({"command": "shell", "design": design}, "parameters"),
            ({"command": "shel", "design": design, "parameters": []}, "command"),
            ({"command": "shell", "design": design, "parameters": [{"name": "t", "path": "/nothere/x", "values": [1]}]},
             "parameters[0].path"),
            ({"command": "shell", "design": design, "parameters": [{"name": "t", "path": "/layers/5/thickness",
                                                                   "values": [1]}]}, "parameters[0].path"),
            ({"command": "shell", "design": design, "parameters": [{"name": "t", "path": "/layers/0/thickness",
                                                                   "values": []}]}, "parameters[0].values"),
            ({"command": "shell", "design": design, "parameters": [{"name": "t", "path": "/layers/0/thickness",
                                                                   "range": {"from": 1, "to": 0, "step": 1}}]},
             "parameters[0].range"),
            ({"command": "shell", "design": design, "colour": 1, "parameters": []}, "colour"),
            ({"command": "shell", "design": "missing.json", "parameters": []}, "design"),
            ({"command": "dof", "mesh": {}, "parameters": []}, "mesh"),
        ]
        for i, (doc, field) in enumerate(cases):
            manifest = self.write_manifest(f"bad{i}.json", doc)
            out = os.path.join(self.tmp, f"bad{i}")
            p = run("sweep", manifest, "-o", out, expect=2)
            self.assertIn(f"field '{field}'", p.stderr, doc)
            self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
            self.assertFalse(os.path.exists(out))
        good = self.write_manifest("good.json", {"command": "shell", "design": design, "parameters": [
            {"name": "rows", "path": "/base/generate/rows", "values": [3]}]})
        foreign = os.path.join(self.tmp, "foreign")
        os.makedirs(foreign)
        with open(os.path.join(foreign, "notes.txt"), "w") as f:
            f.write("mine")
        p = run("sweep", good, "-o", foreign, expect=2)
        self.assertIn("not a dupin sweep (notes.txt)", p.stderr)
        self.assertEqual(os.listdir(foreign), ["notes.txt"])
        p = run("sweep", good, "-o", os.path.join(self.tmp, "noprofile"), "--profile",
                os.path.join(self.tmp, "no-such-profile"), expect=3)
        self.assertIn("snakemake exited", p.stderr)


class BundledManifests(SweepCase):
    def test_every_bundled_manifest_is_valid(self):
        """data/sweeps/**.json manifests (those with a "command"): --no-run writes the workflow with one
        case.json per combination of values (counted here from the manifest)."""
        found = 0
        for root, _, files in os.walk(os.path.join(DATA, "sweeps")):
            for name in sorted(files):
                with open(os.path.join(root, name)) as f:
                    doc = json.load(f)
                if "command" not in doc:
                    continue  # a base design
                found += 1
                count = 1
                for p in doc["parameters"]:
                    if "values" in p:
                        count *= len(p["values"])
                    else:
                        r = p["range"]
                        count *= int(math.floor((r["to"] - r["from"]) / r["step"] + 1e-9)) + 1
                out = os.path.join(self.tmp, "bundled_" + name)
                p = run("sweep", os.path.join(root, name), "-o", out, "--no-run")
                self.assertIn(f"{count} cases", p.stdout)
                self.assertEqual(len(os.listdir(os.path.join(out, "cases"))), count, name)
                for case in os.listdir(os.path.join(out, "cases")):
                    with open(os.path.join(out, "cases", case, "case.json")) as f:
                        c = json.load(f)
                    self.assertEqual(set(c["parameters"]), {p["name"] for p in doc["parameters"]})
                    if c["command"] == "dof" and "file" in c["spec"]["mesh"]:
                        self.assertTrue(os.path.isfile(c["spec"]["mesh"]["file"]), c["spec"]["mesh"]["file"])
        self.assertGreaterEqual(found, 7)


if __name__ == "__main__":
    DUPIN, DATA = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0]] + sys.argv[3:], verbosity=2)
