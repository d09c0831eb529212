#!/usr/bin/python3
"""Bad input through the dupin program (issue 7). Every case must be refused with exit code 2, one
line on stderr that names the file and the problem, nothing new on disk (no output file, no
temporary file, no empty output folder) and no crash (no signal, no sanitizer report).
Usage: test_bad_input.py DUPIN_EXECUTABLE DATA_DIR"""
import copy
import json
import os
import random
import shutil
import struct
import subprocess
import sys
import tempfile
import unittest

DUPIN = None
DATA = None

SANITIZER_MARKS = ("AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer", "runtime error:", "SUMMARY:")

# A planar unit square is circular; strips of them make small valid quad meshes.
SQUARE = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]


def listing(folder):
    """Every file and folder below `folder` (what a refused run must leave unchanged)."""
    found = set()
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            found.add(os.path.relpath(os.path.join(root, name), folder))
    return found


def obj_text(vertices, faces, one_based=True):
    lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in vertices]
    lines += ["f " + " ".join(str(i + (1 if one_based else 0)) for i in f) for f in faces]
    return "\n".join(lines) + "\n"


def off_text(vertices, faces, counts=None):
    nv, nf = counts or (len(vertices), len(faces))
    lines = ["OFF", f"{nv} {nf} 0"] + [f"{x!r} {y!r} {z!r}" for x, y, z in vertices]
    lines += [f"{len(f)} " + " ".join(map(str, f)) for f in faces]
    return "\n".join(lines) + "\n"


def ply_bytes(vertices, faces, binary=True, big_endian=False, vertex_count=None, face_count=None):
    fmt = ("binary_big_endian" if big_endian else "binary_little_endian") if binary else "ascii"
    nv = len(vertices) if vertex_count is None else vertex_count
    nf = len(faces) if face_count is None else face_count
    header = (f"ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\nproperty float z\n"
              f"element face {nf}\nproperty list uchar int vertex_indices\nend_header\n").encode()
    if not binary:
        body = "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in vertices)
        body += "".join(f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in faces)
        return header + body.encode()
    e = ">" if big_endian else "<"
    body = b"".join(struct.pack(e + "3f", *v) for v in vertices)
    body += b"".join(struct.pack(e + "B", len(f)) + struct.pack(e + f"{len(f)}i", *f) for f in faces)
    return header + body


def stl_ascii(triangles):
    out = ["solid bad"]
    for t in triangles:
        out += ["  facet normal 0 0 1", "    outer loop"] + [f"      vertex {x} {y} {z}" for x, y, z in t]
        out += ["    endloop", "  endfacet"]
    return "\n".join(out + ["endsolid bad"]) + "\n"


def stl_binary(triangles, count=None):
    data = b"\0" * 80 + struct.pack("<I", len(triangles) if count is None else count)
    for t in triangles:
        data += struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *p) for p in t) + b"\0\0"
    return data


class BadInput(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="dupin_bad_")
        cls.fixtures = os.path.join(cls.tmp, "fixtures")
        os.mkdir(cls.fixtures)
        cls.good_obj = os.path.join(cls.fixtures, "dome.obj")
        subprocess.run([DUPIN, "-q", "generate", "dome", "--rows", "3", "--cols", "4", "-o", cls.good_obj], check=True)
        # The fixtures folder holds the input mesh too: --force (docs/output-folders.md).
        subprocess.run([DUPIN, "-q", "cas", cls.good_obj, "-o", cls.fixtures, "--no-vtk", "--force"], check=True)
        cls.cas_json = os.path.join(cls.fixtures, "cas.json")
        subprocess.run([DUPIN, "-q", "volume", cls.cas_json, "--thickness", "0.2", "-o", cls.fixtures, "--force"],
                       check=True)
        with open(cls.cas_json) as f:
            cls.cas = json.load(f)
        with open(os.path.join(cls.fixtures, "volume.json")) as f:
            cls.volume = json.load(f)
        with open(cls.good_obj) as f:
            cls.dome_text = f.read()
        cls.triangle = os.path.join(cls.fixtures, "triangle.stl")
        with open(cls.triangle, "w") as f:
            f.write(stl_ascii([[(0, 0, 0), (1, 0, 0), (0, 1, 0)]]))
        cls.counter = 0

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    # -- helpers ---------------------------------------------------------------------------------

    def path(self, name):
        """A path for a new file in a folder of its own (so file names can repeat across cases)."""
        BadInput.counter += 1
        folder = os.path.join(self.tmp, f"case{BadInput.counter}")
        os.makedirs(folder, exist_ok=True)
        return os.path.join(folder, name)

    def write(self, name, content):
        path = self.path(name)
        with open(path, "wb" if isinstance(content, bytes) else "w") as f:
            f.write(content)
        return path

    def run_dupin(self, args):
        return subprocess.run([DUPIN, *map(str, args)], capture_output=True, timeout=300)

    def refuse(self, args, file, problem, loud=False):
        """dupin --quiet ARGS must exit with 2 and print one line naming `file` and `problem`
        (case-insensitive); with `loud` also without --quiet (progress first, the same error last)."""
        before = listing(self.tmp)
        quiet = self.run_dupin(["--quiet", *args])
        err = quiet.stderr.decode(errors="replace")
        context = f"dupin {' '.join(map(str, args))}\nexit {quiet.returncode}\nstderr: {err}"
        self.assertGreaterEqual(quiet.returncode, 0, "killed by a signal: " + context)
        for mark in SANITIZER_MARKS:
            self.assertNotIn(mark, err, context)
        self.assertEqual(quiet.returncode, 2, context)
        # Warnings that came before the refusal (e.g. a layer thick for the model's size) may precede it.
        lines = [l for l in err.splitlines() if not l.startswith("dupin: warning: ")]
        self.assertEqual(len(lines), 1, "one error line on stderr: " + context)
        self.assertTrue(err.splitlines()[-1] == lines[0], "the error is the last line: " + context)
        line = lines[0]
        self.assertTrue(line.startswith("dupin: error: "), context)
        self.assertIn(str(file), line, "the message names the file: " + context)
        self.assertIn(problem.lower(), line.lower(), "the message names the problem: " + context)
        self.assertGreater(len(line.split(str(file), 1)[1].strip(": ")), 8, "a reason follows the file: " + context)
        self.assertEqual(quiet.stdout, b"", context)
        self.assertEqual(listing(self.tmp), before, "nothing may be left behind: " + context)
        if not loud:
            return
        # Without --quiet progress lines may come first; the error is the same last line.
        loud = self.run_dupin(args)
        loud_err = loud.stderr.decode(errors="replace")
        self.assertEqual(loud.returncode, 2, loud_err)
        for mark in SANITIZER_MARKS:
            self.assertNotIn(mark, loud_err)
        self.assertEqual(loud_err.splitlines()[-1], line)
        self.assertEqual(listing(self.tmp), before, "nothing may be left behind: " + loud_err)

    def refuse_mesh(self, name, content, problem, commands=("cas", "info")):
        """A bad mesh file, refused by every command that reads meshes."""
        path = self.write(name, content)
        for command in commands:
            with self.subTest(file=name, command=command):
                out = os.path.join(os.path.dirname(path), "out")
                args = {"cas": ["cas", path, "-o", out], "info": ["info", path], "dof": ["dof", path],
                        "circularize": ["circularize", path, "-o", os.path.join(os.path.dirname(path), "c.obj")]}
                self.refuse(args[command], path, problem, loud=command == "cas")

    def refuse_reference(self, name, content, problem):
        """A bad reference surface for circularize (the STL reader and friends)."""
        path = self.write(name, content)
        with self.subTest(file=name):
            self.refuse(["circularize", self.good_obj, "--reference", path, "-o", self.path("c.obj")], path, problem)

    def design(self, doc, name="design.json"):
        return self.write(name, doc if isinstance(doc, str) else json.dumps(doc))

    def refuse_design(self, doc, problem, name="design.json"):
        path = self.design(doc, name)
        with self.subTest(design=str(doc)[:120]):
            self.refuse(["shell", path, "-o", os.path.join(os.path.dirname(path), "out"), "--no-png"], path, problem,
                        loud=True)
        return path

    @staticmethod
    def small_design(**layers):
        return {"base": {"generate": {"kind": "dome", "rows": 3, "cols": 4}},
                "layers": layers.get("layers", [{"thickness": 0.1}]),
                "outputs": {"vdb": False, "png": False, "tets": False}}

    # -- the cases -------------------------------------------------------------------------------

    def test_empty_files(self):
        for ext in ("obj", "off", "ply"):
            self.refuse_mesh(f"empty.{ext}", "", "empty")
        self.refuse_reference("empty.stl", "", "STL")
        self.refuse(["info", self.write("cas.json", "")], "cas.json", "invalid JSON")
        self.refuse(["info", self.write("volume.json", "")], "volume.json", "invalid JSON")
        self.refuse_design("", "invalid JSON")

    def test_binary_garbage(self):
        garbage = random.Random(7).randbytes(3000)
        self.refuse_mesh("garbage.obj", garbage, "")
        self.refuse_mesh("garbage.off", garbage, "not an OFF file")
        self.refuse_mesh("garbage.ply", garbage, "not a PLY file")
        self.refuse_reference("garbage.stl", garbage, "STL")
        self.refuse(["info", self.write("cas.json", garbage)], "cas.json", "invalid JSON")
        self.refuse(["volume", self.write("cas.json", garbage), "--thickness", "0.1", "-o", self.path("out")],
                    "cas.json", "invalid JSON")
        self.refuse_design(garbage.decode("latin-1"), "invalid JSON")
        # A PLY header followed by garbage where the numbers should be.
        header = ply_bytes(SQUARE, [(0, 1, 2, 3)], binary=False).split(b"end_header\n")[0] + b"end_header\n"
        self.refuse_mesh("body.ply", header + b"0 0 0\n1 0 0\n\x01\x02 \xff y\n0 1 0\n4 0 1 2 3\n", "malformed")

    def test_truncated_files(self):
        lines = self.dome_text.splitlines()
        vertex = [i for i, l in enumerate(lines) if l.startswith("v ")][5]
        cut = "\n".join(lines[:vertex]) + "\n" + " ".join(lines[vertex].split()[:3])  # "v x y", no z
        self.refuse_mesh("cut.obj", cut, "coordinates")
        face = [i for i, l in enumerate(lines) if l.startswith("f ")][2]
        self.refuse_mesh("cut_face.obj", "\n".join(lines[:face]) + "\nf 1 2", "at least 3")
        verts = [(0.1 * i, 0.2 * i, 0.0) for i in range(20)]
        off = off_text(verts, [])
        self.refuse_mesh("cut.off", off[:len(off) // 2], "truncated")
        ply = ply_bytes(SQUARE * 3, [(0, 1, 2, 3)] * 3, binary=False)
        self.refuse_mesh("cut_ascii.ply", ply[:-12], "truncated")
        ply = ply_bytes(SQUARE, [(0, 1, 2, 3)])
        self.refuse_mesh("cut_binary.ply", ply[:-7], "truncated")
        self.refuse_mesh("cut_big_endian.ply", ply_bytes(SQUARE, [(0, 1, 2, 3)], big_endian=True)[:-1], "truncated")
        stl = stl_ascii([[(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(1, 0, 0), (1, 1, 0), (0, 1, 0)]])
        self.refuse_reference("cut_ascii.stl", stl[:stl.rindex("endloop")], "truncated")
        stl = stl_binary([[(0, 0, 0), (1, 0, 0), (0, 1, 0)], [(1, 0, 0), (1, 1, 0), (0, 1, 0)]])
        self.refuse_reference("cut_binary.stl", stl[:-20], "truncated")
        text = json.dumps(self.cas)
        self.refuse(["info", self.write("cas.json", text[:len(text) // 2])], "cas.json", "invalid JSON")
        text = json.dumps(self.volume)
        self.refuse(["info", self.write("volume.json", text[:-1])], "volume.json", "invalid JSON")
        self.refuse_design(json.dumps(self.small_design())[:-5], "invalid JSON")

    def test_nan_and_inf_coordinates(self):
        self.refuse_mesh("nan.obj", obj_text(SQUARE[:3] + [(0, float("nan"), 0)], [(0, 1, 2, 3)]), "NaN")
        self.refuse_mesh("inf.obj", obj_text(SQUARE[:3] + [(0, 1, float("-inf"))], [(0, 1, 2, 3)]), "infinite")
        self.refuse_mesh("overflow.obj", "v 0 0 0\nv 1e999 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n", "infinite")
        self.refuse_mesh("nan.off", off_text([(0, 0, 0), (1, 0, 0), (1, float("inf"), 0), (0, 1, 0)], [(0, 1, 2, 3)]),
                         "infinite")
        self.refuse_mesh("nan.ply", ply_bytes([(0, 0, 0), (1, 0, 0), (1, float("nan"), 0), (0, 1, 0)], [(0, 1, 2, 3)]),
                         "NaN")
        self.refuse_mesh("inf.ply", ply_bytes([(0, 0, 0), (float("inf"), 0, 0), (1, 1, 0), (0, 1, 0)], [(0, 1, 2, 3)],
                                              binary=False), "infinite")
        self.refuse_reference("nan.stl", stl_ascii([[(0, 0, 0), (1, float("nan"), 0), (0, 1, 0)]]), "non-finite")
        self.refuse_reference("inf.stl", stl_binary([[(0, 0, 0), (1, 0, float("inf")), (0, 1, 0)]]), "non-finite")
        # JSON has no NaN; a number beyond double is the nearest thing.
        text = json.dumps(self.cas).replace(repr(self.cas["vertices"][1][0]), "1e999", 1)
        self.refuse(["info", self.write("cas.json", text)], "cas.json", "1e999")

    def test_duplicate_vertices(self):
        # Two strips side by side whose touching corners are separate copies (an unwelded seam).
        left = SQUARE
        right = [(x + 1, y, z) for x, y, z in SQUARE]
        self.refuse_mesh("seam.obj", obj_text(left + right, [(0, 1, 2, 3), (4, 5, 6, 7)]), "same position",
                         commands=("cas", "info", "dof", "circularize"))
        # The same point twice inside one strip: an edge of zero length.
        verts = SQUARE + [(2, 0, 0), (2, 1, 0), (1, 0, 0)]
        self.refuse_mesh("twice.off", off_text(verts, [(0, 1, 2, 3), (1, 6, 4, 2)]), "zero length")
        cas = copy.deepcopy(self.cas)
        cas["vertices"][1] = list(cas["vertices"][7])
        self.refuse(["info", self.write("cas.json", json.dumps(cas))], "cas.json", "")

    def test_zero_area_and_degenerate_faces(self):
        line = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (3, 0, 0)]
        self.refuse_mesh("collinear.obj", obj_text(line, [(0, 1, 2, 3)]), "zero area",
                         commands=("cas", "info", "dof", "circularize"))
        bowtie = [(0, 0, 0), (1, 1, 0), (1, 0, 0), (0, 1, 0)]
        self.refuse_mesh("bowtie.ply", ply_bytes(bowtie, [(0, 1, 2, 3)]), "zero area")
        self.refuse_mesh("repeated.obj", obj_text(SQUARE, [(0, 1, 1, 3)]), "twice")
        self.refuse_mesh("point.off", off_text([(5, 5, 5)] * 4, [(0, 1, 2, 3)]), "zero length")
        # Two faces on the same four vertices (the second reversed): closed, manifold, and no surface.
        self.refuse_mesh("pillow.obj", obj_text(SQUARE, [(0, 1, 2, 3), (0, 3, 2, 1)]), "duplicate face")
        self.refuse_reference("sliver.stl", stl_ascii([[(0, 0, 0), (1, 0, 0), (2, 0, 0)]]), "degenerate")

    def test_non_manifold_meshes(self):
        fin = SQUARE + [(0, 0, 1), (1, 0, 1), (0, 0, -1), (1, 0, -1)]
        self.refuse_mesh("fin.obj", obj_text(fin, [(0, 1, 2, 3), (1, 0, 4, 5), (0, 1, 7, 6)]), "non-manifold",
                         commands=("cas", "info", "dof", "circularize"))
        bowtie = SQUARE + [(2, 1, 0), (2, 2, 0), (1, 2, 0)]
        self.refuse_mesh("bowtie_vertex.off", off_text(bowtie, [(0, 1, 2, 3), (2, 4, 5, 6)]), "non-manifold")

    def test_faces_of_the_wrong_size(self):
        self.refuse_mesh("triangles.obj", obj_text(SQUARE, [(0, 1, 2), (0, 2, 3)]), "quad mesh is required",
                         commands=("cas", "dof", "circularize"))
        pentagon = SQUARE + [(0.5, 1.5, 0)]
        self.refuse_mesh("pentagon.ply", ply_bytes(pentagon, [(0, 1, 2, 4, 3)]), "quad mesh is required",
                         commands=("cas", "dof"))
        self.refuse_mesh("edge.obj", obj_text(SQUARE, [(0, 1)]), "at least 3")
        self.refuse_mesh("declares.off", off_text(SQUARE, [(0, 1, 2, 3)]).replace("4 0 1 2 3", "7 0 1 2 3"),
                         "declares 7")
        # (padded: the reader's size guard counts at least 3 indices per face)
        self.refuse_mesh("two.ply", ply_bytes(SQUARE, [(0, 1)], binary=False) + b"\n" * 8, "at least 3")
        cas = copy.deepcopy(self.cas)
        cas["faces"][2] = cas["faces"][2][:3]
        self.refuse(["volume", self.write("cas.json", json.dumps(cas)), "--thickness", "0.1", "-o", self.path("out")],
                    "cas.json", "quad mesh is required")

    def test_indices_out_of_range(self):
        self.refuse_mesh("range.obj", obj_text(SQUARE, [(0, 1, 2, 8)]), "out of range")
        self.refuse_mesh("zero.obj", obj_text(SQUARE, [(0, 1, 2, -1)]), "index 0")
        self.refuse_mesh("relative.obj", obj_text(SQUARE, []) + "f -1 -2 -3 -9\n", "out of range")
        self.refuse_mesh("range.off", off_text(SQUARE, [(0, 1, 2, 4)]), "out of range")
        self.refuse_mesh("negative.off", off_text(SQUARE, [(0, 1, 2, -1)]), "out of range")
        self.refuse_mesh("range.ply", ply_bytes(SQUARE, [(0, 1, 2, 2 ** 31 - 1)]), "out of range")
        self.refuse_mesh("range_big_endian.ply", ply_bytes(SQUARE, [(0, 1, 2, -5)], big_endian=True), "out of range")
        cas = copy.deepcopy(self.cas)
        cas["faces"][0][3] = len(cas["vertices"])
        self.refuse(["info", self.write("cas.json", json.dumps(cas))], "cas.json", "out of range")
        vol = copy.deepcopy(self.volume)
        vol["layers"][1][0] = len(vol["vertices"]) + 5
        self.refuse(["info", self.write("volume.json", json.dumps(vol))], "volume.json", "out of range")

    def test_absurd_counts_in_headers(self):
        self.refuse_mesh("absurd.off", off_text(SQUARE, [(0, 1, 2, 3)], counts=(10 ** 12, 1)), "absurd")
        self.refuse_mesh("many_faces.off", off_text(SQUARE, [(0, 1, 2, 3)], counts=(4, 2 ** 31)), "absurd")
        self.refuse_mesh("absurd.ply", ply_bytes(SQUARE, [(0, 1, 2, 3)], vertex_count=2 * 10 ** 9), "absurd")
        self.refuse_mesh("absurd_ascii.ply", ply_bytes(SQUARE, [(0, 1, 2, 3)], binary=False, face_count=10 ** 8),
                         "absurd")
        self.refuse_mesh("huge_count.ply", ply_bytes(SQUARE, [(0, 1, 2, 3)], vertex_count=10 ** 15), "absurd")
        # A face list length of 255 items where the file holds 4.
        data = ply_bytes(SQUARE, [(0, 1, 2, 3)])
        self.refuse_mesh("list.ply", data[:-17] + b"\xff" + data[-16:], "truncated")
        self.refuse_reference("absurd.stl", stl_binary([[(0, 0, 0), (1, 0, 0), (0, 1, 0)]], count=4 * 10 ** 9),
                              "facet count")

    def test_non_circular_faces_for_cas(self):
        kite = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 2, 0)]  # planar, not concyclic
        skew = [(0, 0, 0), (1, 0, 0), (1, 1, 0.3), (0, 1, 0)]  # not even planar
        for name, verts in (("kite.obj", kite), ("skew.ply", skew)):
            path = self.write(name, ply_bytes(verts, [(0, 1, 2, 3)]) if name.endswith(".ply") else
                              obj_text(verts, [(0, 1, 2, 3)]))
            with self.subTest(file=name):
                self.refuse(["cas", path, "-o", self.path("out")], path, "not circular")
        # Circular within the default tolerance but not within a stricter one.
        near = [(0, 0, 0), (1, 0, 0), (1, 1, 1e-10), (0, 1, 0)]
        path = self.write("near.obj", obj_text(near, [(0, 1, 2, 3)]))
        self.refuse(["cas", path, "-o", self.path("out"), "--tolerance", "1e-12"], path, "not circular")

    def test_structure_json_of_wrong_types_or_missing_keys(self):
        def cas_with(change):
            doc = copy.deepcopy(self.cas)
            change(doc)
            return json.dumps(doc)

        cas_cases = [(lambda d, k=key: d.pop(k), key)
                     for key in ("format", "version", "vertices", "faces", "frames", "edges")]
        cas_cases += [
            (lambda d: d.update(vertices={"x": 1}), "vertices"),
            (lambda d: d["vertices"].__setitem__(0, [0, "1", 2]), "vertices[0]"),
            (lambda d: d["faces"].__setitem__(1, "0 1 2 3"), "faces[1]"),
            (lambda d: d["faces"][1].__setitem__(0, 1.5), "faces[1]"),
            (lambda d: d["frames"].__setitem__(2, [[1, 0, 0], [0, 1, 0]]), "frames[2]"),
            (lambda d: d["edges"].__setitem__(0, [0, 1]), "edges[0]"),
            (lambda d: d["edges"][0].pop("a_vw"), "a_vw"),
            (lambda d: d["edges"][0].__setitem__("w", "3"), "edges[0]"),
            (lambda d: d.update(version=1.5), "version"),
            (lambda d: d.update(version=2 ** 32 + 1), "version"),  # not read as 1 (int wrap-around)
            (lambda d: d.update(format=["dupin.cas"]), "format"),
        ]
        for change, key in cas_cases:
            text = cas_with(change)
            with self.subTest(cas=key):
                self.refuse(["info", self.write("cas.json", text)], "cas.json", key)
                self.refuse(["volume", self.write("cas.json", text), "--thickness", "0.1", "-o", self.path("out")],
                            "cas.json", key)
        self.refuse(["info", self.write("cas.json", "[1, 2, 3]")], "cas.json", "not an object")
        # dupin render reads the format key with the same JSON reader: a number beyond double is bad JSON.
        for text in ('{"format": "dupin.cas", "version": 2e936}', '{"format": '):
            with self.subTest(render=text):
                self.refuse(["render", self.write("cas.json", text), "-o", self.path("out.png")], "cas.json",
                            "invalid JSON")

        def volume_with(change):
            doc = copy.deepcopy(self.volume)
            change(doc)
            return json.dumps(doc)

        volume_cases = [(lambda d, k=key: d.pop(k), key)
                        for key in ("format", "version", "layers", "vertices", "frames", "faces", "base_edges")]
        volume_cases += [
            (lambda d: d.update(layers={"0": []}), "layers"),
            (lambda d: d["layers"].__setitem__(1, "top"), "layers[1]"),
            (lambda d: d["vertices"].__setitem__(3, [0, None, 0]), "vertices[3]"),
            (lambda d: d.update(frames=d["frames"][:3]), "frames"),
            (lambda d: d.update(num_layers="1"), "num_layers"),
            (lambda d: d.update(num_layers=7), "num_layers"),
            (lambda d: d.update(version=2 ** 32 + 1), "version"),
            (lambda d: d["cells"].__setitem__(0, 17), "cells[0]"),
            (lambda d: d["cells"][0].__setitem__("vertices", [0, 1]), "cells[0]"),
        ]
        for change, key in volume_cases:
            with self.subTest(volume=key):
                self.refuse(["info", self.write("volume.json", volume_with(change))], "volume.json", key)

    def test_design_files_of_wrong_types_or_missing_keys(self):
        base = {"generate": {"kind": "dome", "rows": 3, "cols": 4}}
        cases = [
            ([1, 2], "top level: expected an object"),
            ({"base": base}, "layers"),
            ({"base": base, "layers": {"thickness": 0.1}}, "layers"),
            ({"base": base, "layers": [0.1]}, "layers[0]"),
            ({"base": base, "layers": [{"min": 0.1}]}, "layers[0]"),
            ({"base": base, "layers": [{"thickness": "0.1 +"}]}, "layers[0].thickness"),
            ({"base": base, "layers": [{"thickness": True}]}, "layers[0].thickness"),
            ({"base": "dome.obj", "layers": [{"thickness": 0.1}]}, "base"),
            ({"base": {"generate": {"kind": "dome", "invert": [1, 2]}}, "layers": [{"thickness": 0.1}]},
             "base.generate.invert"),
            ({"base": {"generate": {"kind": 3}}, "layers": [{"thickness": 0.1}]}, "base.generate.kind"),
            ({"base": base, "layers": [{"thickness": 0.1}], "name": 5}, "name"),
            ({"base": base, "layers": [{"thickness": 0.1}], "cas": {"tolerance": "tight"}}, "cas.tolerance"),
            ({"base": base, "layers": [{"thickness": 0.1}], "solver": {"tolerance": [1]}}, "solver.tolerance"),
            ({"base": base, "layers": [{"thickness": 0.1}], "outputs": {"vdb": {"voxel": "0.1"}}}, "outputs.vdb.voxel"),
            ({"base": base, "layers": [{"thickness": 0.1}], "outputs": {"vtk": {"subdivide": 2.5}}},
             "outputs.vtk.subdivide"),
            ({"base": base, "layers": [{"thickness": 0.1}], "outputs": []}, "outputs"),
            ({"base": base, "layers": [{"thickness": 0.1}], "outputs": {"vtk": {"subdivide": 2 ** 32 + 2}}},
             "outputs.vtk.subdivide"),
        ]
        for doc, key in cases:
            self.refuse_design(doc, key)
        # The design file of `dupin volume` (layers only).
        for doc, key in (({"layers": [{"max": 0.2}]}, "layers[0]"), ({"layers": 3}, "layers")):
            path = self.design(doc)
            with self.subTest(volume_design=key):
                self.refuse(["volume", self.cas_json, "--design", path, "-o", self.path("out")], path, key)
        # A base mesh that is bad: the message names the mesh, not the design.
        mesh = self.write("base.obj", obj_text(SQUARE, [(0, 1, 2, 9)]))
        path = self.design({"base": {"mesh": mesh}, "layers": [{"thickness": 0.1}], "outputs": {"vdb": False}})
        self.refuse(["shell", path, "-o", self.path("out"), "--no-png"], mesh, "out of range", loud=True)

    def test_unwritable_output(self):
        blocker = self.write("not_a_folder", "a file where a folder should be")
        below = os.path.join(blocker, "out")
        design = self.design(self.small_design())
        for args in (["cas", self.good_obj, "-o", below],
                     ["volume", self.cas_json, "--thickness", "0.1", "-o", below],
                     ["shell", design, "-o", below],
                     ["generate", "dome", "-o", os.path.join(below, "dome.obj")],
                     ["circularize", self.good_obj, "-o", os.path.join(below, "c.obj")]):
            with self.subTest(command=args[0]):
                self.refuse(args, below, "not a directory")
        # The output name is taken by a folder: refused before anything moves, no temporary stays.
        out = os.path.dirname(self.path("x"))
        os.mkdir(os.path.join(out, "cas.json"))
        self.refuse(["cas", self.good_obj, "-o", out], os.path.join(out, "cas.json"), "is a folder")
        os.mkdir(os.path.join(out, "volume.json"))
        self.refuse(["volume", self.cas_json, "--thickness", "0.1", "-o", out], os.path.join(out, "volume.json"),
                    "is a folder")
        taken = self.path("taken.obj")
        os.mkdir(taken)
        self.refuse(["generate", "torus", "-o", taken], taken, "")
        self.refuse(["cas", self.good_obj, "-o", "/proc/dupin_bad_input"], "/proc/dupin_bad_input", "output folder")

    def test_impossible_thicknesses(self):
        def layers(*wishes):
            return self.small_design(layers=list(wishes))

        self.refuse_design(layers({"thickness": 0}), "layers[0].thickness")
        self.refuse_design(layers({"thickness": 0.1}, {"thickness": -0.2}), "layers[1].thickness")
        self.refuse_design(layers({"min": -0.1, "max": 0.2}), "layers[0]")
        self.refuse_design(layers({"min": 0.3, "max": 0.2}), "layers[0]")
        self.refuse_design(layers({"thickness": "sqrt(-1)"}), "non-finite")
        self.refuse_design(layers({"thickness": "1/0"}), "non-finite")
        self.refuse_design(layers({"thickness": "0.3 - 0.1*h"}), "non-positive")
        self.refuse_design(layers({"thickness": 1e300}), "absurd")
        self.refuse_design(layers({"min": 0.1, "max": 1e300}), "absurd")
        # So thick that the cells turn inside out: a torus offset across its axis.
        torus = {"base": {"generate": {"kind": "torus", "rows": 4, "cols": 6}}, "layers": [{"thickness": 15}],
                 "outputs": {"vdb": False, "png": False, "tets": False}}
        self.refuse_design(torus, "inverted")
        torus["layers"] = [{"thickness": 2}, {"thickness": "13 + 0*h"}]
        self.refuse_design(torus, "layer 2")
        # Per-vertex thickness fields with impossible values, through `dupin volume`.
        n = len(self.cas["vertices"])
        for name, values in (("nan.txt", ["0.1"] * (n - 1) + ["nan"]), ("negative.txt", ["-0.1"] * n),
                             ("inf.txt", ["inf"] * n), ("short.txt", ["0.1"] * (n - 2))):
            field = self.write(name, "\n".join(values) + "\n")
            with self.subTest(field=name):
                self.refuse(["volume", self.cas_json, "--thickness-field", field, "-o", self.path("out")], field, "")
        path = self.design({"layers": [{"thickness": 0.1}, {"thickness": "0.1 + 0/0"}]})
        self.refuse(["volume", self.cas_json, "--design", path, "-o", self.path("out")], path, "non-finite")


if __name__ == "__main__":
    DUPIN, DATA = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"])
