#!/usr/bin/python3
"""dupin panels end to end (issue 16, planar glass panels), judged with this file's own geometry:
- planarity: every face of cyclidic CAS built from generated nets (a cyclide, an inverted dome) and
  of every vertex layer of volume.json files from `dupin volume` and `dupin shell` lies in its
  least-squares plane (numpy SVD) to 1e-12 of the bounding-box diagonal;
- panels.svg (xml.etree): every outline's four edges and two diagonals equal the 3D ones of the
  structure's face (from cas.json / volume.json) to 1e-9 relative, no two outlines overlap
  (separating axes), every panel is labelled with its layer and face, the label inside its outline;
- panels.obj: read by VTK's vtkOBJReader, one polygon of 4 points per panel, a group per layer, and
  the vertex coordinates (parsed here) exactly those of the structure;
- the gap of every CAS panel against the patch sampled here (the rational Bezier formula of
  geometry_oracles.patch_point) and this file's own point-to-quad distance; the gap of every panel
  of a volume.json against the cells' faces evaluated by VTK's rational Bezier hexahedron;
- refusals: garbage and non-cyclidic JSON exit 2 with one line naming the file and nothing written;
  a hand-edited vertex makes its faces non-planar: exit 3 naming them and --max-planarity; crossed
  quads (tests/data/three_peaks_circular.obj) exit 3 naming --allow-crossed.
Usage: test_panels.py DUPIN_EXECUTABLE DATA_DIR [CLASS] (DATA_DIR: tests/data; CLASS: PanelFiles, Refusals,
CrossedQuads)"""
import json
import math
import os
import re
import shutil
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET

import numpy as np

from command import load_json as load
from command import run_command
from geometry_oracles import bbox_diagonal as diagonal
from geometry_oracles import patch_point, vtk_bezier_hex_grid

DUPIN = None
DATA = None
SVG = "{http://www.w3.org/2000/svg}"


def run(*args, expect=0):
    return run_command(DUPIN, *args, expect=expect, timeout=120)




def plane_distance(quad):
    """Largest distance of the four points from their least-squares plane."""
    q = np.asarray(quad)
    c = q - q.mean(axis=0)
    normal = np.linalg.svd(c)[2][2]
    return float(np.abs(c @ normal).max())


def structure_faces(path):
    """{(layer, face): four 3D corners} of a cas.json (layer 0) or volume.json (every vertex layer),
    and the structure's vertices."""
    doc = load(path)
    x = doc["vertices"]
    layers = doc["layers"] if doc["format"] == "dupin.volume" else [list(range(len(x)))]
    faces = {(k, f): [x[ids[v]] for v in face] for k, ids in enumerate(layers) for f, face in enumerate(doc["faces"])}
    return faces, x, doc


def convex_overlap(a, b):
    """Interiors of the convex polygons a, b intersect: no separating axis among their edge normals."""
    for poly in (a, b):
        for i in range(len(poly)):
            e = np.subtract(poly[(i + 1) % len(poly)], poly[i])
            axis = (-e[1], e[0])
            pa, pb = [np.dot(p, axis) for p in a], [np.dot(p, axis) for p in b]
            if max(pa) <= min(pb) or max(pb) <= min(pa):
                return False
    return True


def inside(poly, s):
    """s inside the convex polygon (either orientation)."""
    signs = [np.cross(np.subtract(poly[(i + 1) % 4], poly[i]), np.subtract(s, poly[i])) for i in range(4)]
    return all(t > 0 for t in signs) or all(t < 0 for t in signs)


def quad_distances(quad, points):
    """Distances from points (k x 3) to the planar convex quad (interior included), in 3D: the
    height over the plane where the foot is inside all four edges, else the nearest edge segment."""
    q = np.asarray(quad)
    n = sum(np.cross(q[i], q[(i + 1) % 4]) for i in range(4))
    n /= np.linalg.norm(n)
    h = (points - q[0]) @ n
    foot = points - np.outer(h, n)
    inside_all = np.all([np.cross(q[(i + 1) % 4] - q[i], foot - q[i]) @ n >= 0 for i in range(4)], axis=0)
    edge = np.full(len(points), np.inf)
    for i in range(4):
        a, ab = q[i], q[(i + 1) % 4] - q[i]
        t = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
        edge = np.minimum(edge, np.linalg.norm(points - a - np.outer(t, ab), axis=1))
    return np.where(inside_all, np.abs(h), edge)


def patch_grid(patch, n):
    """The rational biquadratic patch of a cas.json entry on the (n+1)^2 grid (i/n, j/n), j fastest
    (the formula of geometry_oracles.patch_point, vectorized)."""
    t = np.linspace(0.0, 1.0, n + 1)
    b = np.stack([(1 - t) ** 2, 2 * t * (1 - t), t * t], axis=1)
    w = np.asarray(patch["weights"])
    x = np.asarray(patch["control_points"])
    num = np.einsum("ai,bj,ij,ijk->abk", b, b, w, x)
    den = np.einsum("ai,bj,ij->ab", b, b, w)
    return (num / den[..., None]).reshape(-1, 3)


def read_svg(path):
    """{(layer, face): (outline [4 x (x, y)], label text, label position)} and the headings."""
    root = ET.parse(path).getroot()
    panels = {}
    for g in root.iter(SVG + "g"):
        if g.get("class") != "panel":
            continue
        m = re.fullmatch(r"panel-L(\d+)-F(\d+)", g.get("id"))
        polygon = g.find(SVG + "polygon")
        outline = [tuple(float(t) for t in pt.split(",")) for pt in polygon.get("points").split()]
        label = g.find(SVG + "text")
        panels[(int(m.group(1)), int(m.group(2)))] = (outline, label.text,
                                                      (float(label.get("x")), float(label.get("y"))))
    headings = [t.text for t in root.iter(SVG + "text") if t.get("class") == "heading"]
    return panels, headings, [float(v) for v in root.get("viewBox").split()]


def read_obj(path):
    """Vertices and faces of an OBJ, parsed here."""
    vertices, faces = [], []
    with open(path) as f:
        lines = f.readlines()
    for line in lines:
        t = line.split()
        if t and t[0] == "v":
            vertices.append([float(v) for v in t[1:4]])
        elif t and t[0] == "f":
            faces.append([int(v) - 1 for v in t[1:]])
    return vertices, faces


class PanelFiles(unittest.TestCase):
    """The three files of dupin panels on two CAS and two 3D structures."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin-panels-")
        t = cls.tmp
        cls.cases = {}  # name -> (structure json, output folder)
        for name, args in (("cyclide", ["cyclide", "--rows", 4, "--cols", 5]),
                           ("dome", ["dome", "--rows", 4, "--cols", 6, "--height", 7, "--polar", "12,84",
                                     "--invert", "13,-21,17,25"])):
            mesh = os.path.join(t, name + ".obj")
            run("generate", *args, "-o", mesh)
            out = os.path.join(t, name)
            run("cas", mesh, "--no-vtk", "-o", out)
            run("panels", os.path.join(out, "cas.json"), "-o", out)  # beside the files of dupin cas
            cls.cases[name] = (os.path.join(out, "cas.json"), out)
        vol = os.path.join(t, "volume")
        run("volume", os.path.join(t, "cyclide", "cas.json"), "--thickness", "0.4,0.3", "-o", vol)
        run("panels", os.path.join(vol, "volume.json"), "-o", vol, "--units", "m")
        cls.cases["volume"] = (os.path.join(vol, "volume.json"), vol)
        design = os.path.join(t, "small.json")
        with open(design, "w") as f:
            json.dump({"base": {"generate": {"kind": "dome", "rows": 5, "cols": 6, "radius": 12, "height": 7,
                                             "polar": [12, 84], "azimuth": [0, 200], "invert": [13, -21, 17, 25]}},
                       "layers": [{"thickness": "0.30 + 0.012 * h"}, {"min": 0.15, "max": 0.22}],
                       "outputs": {"cas": True, "vtk": False, "vdb": False, "tets": False, "png": False}}, f)
        shell = os.path.join(t, "shell")
        run("shell", design, "-o", shell)
        panels_out = os.path.join(t, "shell_panels")
        run("panels", os.path.join(shell, "volume.json"), "-o", panels_out)
        cls.cases["shell"] = (os.path.join(shell, "volume.json"), panels_out)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_every_face_of_every_layer_is_planar_to_1e12(self):
        for name, (source, out) in self.cases.items():
            faces, x, _ = structure_faces(source)
            d = diagonal(x)
            worst = max(plane_distance(q) for q in faces.values()) / d
            self.assertLessEqual(worst, 1e-12, name)
            doc = load(os.path.join(out, "panels.json"))
            self.assertEqual(len(doc["panels"]), len(faces), name)
            self.assertLessEqual(doc["summary"]["max_planarity"], 1e-12, name)
            self.assertAlmostEqual(doc["summary"]["bounding_box_diagonal"], d, delta=1e-12 * d)
            for p in doc["panels"]:
                self.assertEqual(p["vertices"], faces[(p["layer"], p["face"])], name)

    def test_sheet_outlines_keep_the_3d_lengths_do_not_overlap_and_are_labelled(self):
        for name, (source, out) in self.cases.items():
            faces, x, doc = structure_faces(source)
            panels, headings, box = read_svg(os.path.join(out, "panels.svg"))
            self.assertEqual(set(panels), set(faces), name)  # one outline per face of every layer
            layers = len(doc["layers"]) if "layers" in doc else 1
            self.assertEqual(len(headings), layers, name)
            for key, (outline, label, where) in panels.items():
                self.assertEqual(len(outline), 4)
                q = faces[key]
                for i, j in ((0, 1), (1, 2), (2, 3), (3, 0), (0, 2), (1, 3)):
                    d3 = math.dist(q[i], q[j])
                    self.assertAlmostEqual(math.dist(outline[i], outline[j]), d3, delta=1e-9 * d3,
                                           msg=f"{name} {key} {i}-{j}")
                self.assertEqual(label, f"L{key[0]} F{key[1]}")
                self.assertTrue(inside(outline, where), f"{name} {key}: label outside its panel")
                for px, py in outline:
                    self.assertTrue(box[0] <= px <= box[0] + box[2] and box[1] <= py <= box[1] + box[3])
            keys = sorted(panels)
            boxes = {k: (np.min(panels[k][0], axis=0), np.max(panels[k][0], axis=0)) for k in keys}
            for a in range(len(keys)):
                for b in range(a):
                    (alo, ahi), (blo, bhi) = boxes[keys[a]], boxes[keys[b]]
                    if np.all(alo < bhi) and np.all(blo < ahi):
                        self.assertFalse(convex_overlap(panels[keys[a]][0], panels[keys[b]][0]),
                                         f"{name}: {keys[a]} overlaps {keys[b]}")

    def test_obj_has_one_planar_polygon_per_panel_at_the_exact_vertices(self):
        import vtk

        for name, (source, out) in self.cases.items():
            faces, x, _ = structure_faces(source)
            path = os.path.join(out, "panels.obj")
            reader = vtk.vtkOBJReader()
            reader.SetFileName(path)
            reader.Update()
            poly = reader.GetOutput()
            doc = load(os.path.join(out, "panels.json"))
            self.assertEqual(poly.GetNumberOfPolys(), len(faces), name)
            self.assertEqual(poly.GetNumberOfCells(), len(faces), name)
            groups = poly.GetCellData().GetArray("GroupIds")
            d = diagonal(x)
            for i, p in enumerate(doc["panels"]):
                cell = poly.GetCell(i)
                self.assertEqual(cell.GetNumberOfPoints(), 4)
                self.assertEqual(int(groups.GetValue(i)), p["layer"])  # groups in layer order
                for c in range(4):  # VTK reads single precision
                    got = poly.GetPoint(cell.GetPointId(c))
                    self.assertLess(math.dist(got, faces[(p["layer"], p["face"])][c]), 1e-6 * d)
            vertices, obj_faces = read_obj(path)
            self.assertEqual(len(obj_faces), len(faces))
            for p, f in zip(doc["panels"], obj_faces):
                self.assertEqual([vertices[v] for v in f], faces[(p["layer"], p["face"])], name)

    def test_gap_and_sag_match_the_patch_sampled_here(self):
        for name in ("cyclide", "dome"):
            source, out = self.cases[name]
            faces, x, cas = structure_faces(source)
            patches = {p["face"]: p for p in cas["patches"]}
            doc = load(os.path.join(out, "panels.json"))
            for p in doc["panels"]:
                q = faces[(0, p["face"])]
                samples = patch_grid(patches[p["face"]], 32)
                # Sample 1, (u, v) = (0, 1/32), checks the vectorized evaluation against the shared oracle.
                self.assertLess(math.dist(samples[1], patch_point(patches[p["face"]], 0, 1 / 32)), 1e-12 * diagonal(x))
                gap = float(quad_distances(q, samples).max())
                c = np.mean(q, axis=0)
                normal = np.linalg.svd(np.asarray(q) - c)[2][2]
                sag = float(np.abs((samples - c) @ normal).max())
                # dupin refines its samples: at least what is sampled here, and close to it.
                self.assertLessEqual(gap, p["gap"] * (1 + 1e-9), f"{name} face {p['face']}")
                self.assertAlmostEqual(p["gap"], gap, delta=2e-3 * gap, msg=f"{name} face {p['face']}")
                self.assertLessEqual(sag, p["sag"] * (1 + 1e-9))
                self.assertAlmostEqual(p["sag"], sag, delta=2e-3 * sag)
            self.assertEqual(doc["summary"]["max_gap"], max(p["gap"] for p in doc["panels"]))

    def test_volume_gaps_match_the_cells_faces_evaluated_by_vtk(self):
        """Layer k >= 1 against the top faces (s = 1) of the cells of layer k, layer 0 against the bottom
        faces of layer 1 (the CAS patches), both evaluated by VTK's rational Bezier hexahedron."""
        import vtk

        source, out = self.cases["volume"]
        faces, x, vol = structure_faces(source)
        grid = vtk_bezier_hex_grid(vol["cells"])
        cell_of = {(c["layer"], c["face"]): i for i, c in enumerate(vol["cells"])}
        doc = load(os.path.join(out, "panels.json"))
        n = 16
        for p in doc["panels"]:
            k, f = p["layer"], p["face"]
            cell = grid.GetCell(cell_of[(max(k, 1), f)])
            s = 1.0 if k >= 1 else 0.0
            samples = []
            for i in range(n + 1):
                for j in range(n + 1):
                    point = [0.0, 0.0, 0.0]
                    cell.EvaluateLocation(vtk.reference(0), [i / n, j / n, s], point, [0.0] * 27)
                    samples.append(point)
            gap = float(quad_distances(faces[(k, f)], np.asarray(samples)).max())
            self.assertGreater(gap, 0.0)
            self.assertLessEqual(gap, p["gap"] * (1 + 1e-9), f"L{k} F{f}")
            self.assertAlmostEqual(p["gap"], gap, delta=1e-2 * gap, msg=f"L{k} F{f}")
        # Layer 0 of the structure is the CAS it was built on: the same gaps as its own panels.
        cas_panels = load(os.path.join(self.cases["cyclide"][1], "panels.json"))["panels"]
        for a, b in zip(cas_panels, doc["panels"]):
            self.assertEqual(b["layer"], 0)
            self.assertAlmostEqual(a["gap"], b["gap"], delta=1e-9 * a["gap"])


class Refusals(unittest.TestCase):
    """Bad input, a hand-edited file and crossed quads: nothing written, the right exit code and message."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin-panels-refusals-")
        mesh = os.path.join(cls.tmp, "cyclide.obj")
        run("generate", "cyclide", "--rows", 4, "--cols", 5, "-o", mesh)
        cls.out = os.path.join(cls.tmp, "cyclide")
        run("cas", mesh, "--no-vtk", "-o", cls.out)
        cls.cas = os.path.join(cls.out, "cas.json")
        run("panels", cls.cas, "-o", cls.out)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_bad_input_exits_2_naming_the_file_and_writes_nothing(self):
        t = self.tmp
        cas = load(self.cas)
        no_frames = dict(cas)
        del no_frames["frames"]
        inputs = {
            "garbage.json": "{ this is not JSON",
            "other.json": json.dumps({"format": "dupin.panels", "version": 1}),
            "general.json": json.dumps({"format": "dupin.cas", "version": 1, "kind": "general", "type": "quad",
                                        "vertices": [], "faces": []}),
            "no_frames.json": json.dumps(no_frames),
        }
        for file, text in inputs.items():
            path = os.path.join(t, file)
            with open(path, "w") as f:
                f.write(text)
            out = os.path.join(t, "bad_out")
            p = run("panels", path, "-o", out, expect=2)
            self.assertEqual(len(p.stderr.strip().splitlines()), 1, p.stderr)
            self.assertIn(path, p.stderr)
            self.assertFalse(os.path.exists(out), file)
            if file == "general.json":
                self.assertIn("general CAS", p.stderr)
        p = run("panels", os.path.join(t, "missing.json"), "-o", os.path.join(t, "bad_out"), expect=2)
        self.assertIn("missing.json", p.stderr)
        # A folder with earlier panels: a failed run leaves it as it was; a foreign file is refused.
        out = self.out

        def contents():
            result = {}
            for name in os.listdir(out):
                with open(os.path.join(out, name), "rb") as f:
                    result[name] = f.read()
            return result

        before = contents()
        run("panels", os.path.join(t, "garbage.json"), "-o", out, expect=2)
        self.assertEqual(contents(), before)
        mine = os.path.join(t, "mine")
        os.makedirs(mine)
        with open(os.path.join(mine, "notes.txt"), "w") as f:
            f.write("mine")
        p = run("panels", self.cas, "-o", mine, expect=2)
        self.assertIn("notes.txt", p.stderr)
        self.assertEqual(sorted(os.listdir(mine)), ["notes.txt"])

    def test_an_edited_vertex_makes_its_faces_non_planar_and_is_refused(self):
        cas = load(self.cas)
        x = cas["vertices"]
        d = diagonal(x)
        # An interior vertex (in four faces) moved along its normal by 1e-6 of the diagonal.
        count = {}
        for face in cas["faces"]:
            for v in face:
                count[v] = count.get(v, 0) + 1
        v = next(v for v, c in sorted(count.items()) if c == 4)
        x[v] = [x[v][k] + 1e-6 * d * cas["frames"][v][2][k] for k in range(3)]
        path = os.path.join(self.tmp, "edited.json")
        with open(path, "w") as f:
            json.dump(cas, f)
        touched = sorted(f for f, face in enumerate(cas["faces"]) if v in face)
        out = os.path.join(self.tmp, "edited")
        p = run("panels", path, "-o", out, expect=3)
        self.assertIn(path, p.stderr)
        self.assertIn("--max-planarity", p.stderr)
        named = sorted(int(f) for f in re.findall(r"L0 F(\d+)", p.stderr))
        self.assertEqual(named, touched)
        self.assertFalse(os.path.exists(out))
        run("panels", path, "-o", out, "--max-planarity", 1e-3)
        doc = load(os.path.join(out, "panels.json"))
        for panel in doc["panels"]:
            mine = plane_distance([x[i] for i in cas["faces"][panel["face"]]]) / d
            if panel["face"] in touched:
                self.assertGreater(mine, 1e-8)
                self.assertAlmostEqual(panel["planarity"], mine, delta=1e-6 * mine)
            else:
                self.assertLessEqual(panel["planarity"], 1e-12)

class CrossedQuads(unittest.TestCase):
    """A wild CAS (kept by dupin cas --accept) whose quads cross: refused, or written with the flag."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="dupin-panels-crossed-")

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def test_crossed_quads_are_refused_unless_allowed(self):
        out = os.path.join(self.tmp, "peaks")
        run("cas", os.path.join(DATA, "three_peaks_circular.obj"), "--accept", "--no-vtk", "-o", out)
        p = run("panels", os.path.join(out, "cas.json"), "-o", out, expect=3)
        self.assertIn("--allow-crossed", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(out, "panels.json")))
        run("panels", os.path.join(out, "cas.json"), "-o", out, "--allow-crossed")
        cas = load(os.path.join(out, "cas.json"))
        doc = load(os.path.join(out, "panels.json"))
        x = cas["vertices"]

        def crossed(face):  # the turns at the corners do not all agree
            q = [np.asarray(x[v]) for v in face]
            turns = [np.cross(q[(i + 1) % 4] - q[i], q[(i + 2) % 4] - q[(i + 1) % 4]) for i in range(4)]
            return any(np.dot(turns[a], turns[b]) < 0 for a in range(4) for b in range(a + 1, 4))

        mine = {f for f, face in enumerate(cas["faces"]) if crossed(face)}
        self.assertEqual({p["face"] for p in doc["panels"] if p["crossed"]}, mine)
        self.assertEqual(len(mine), cas["metrics"]["num_crossed_quads"])
        self.assertEqual(doc["summary"]["num_crossed"], len(mine))


if __name__ == "__main__":
    DUPIN = sys.argv.pop(1)
    DATA = sys.argv.pop(1)
    unittest.main()
