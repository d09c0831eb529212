#include "viz/paraview_script.h"

#include "common/atomic_file.h"

#include <filesystem>
#include <ostream>
#include <stdexcept>

namespace dupin {

namespace fs = std::filesystem;

namespace {

/// The part of the script that does not depend on the run (Python; ParaView 5.11's paraview.simple).
const char* const kScriptBody = R"PY(
# How it finds the files: by this script's own folder (pvbatch and pvpython set __file__; the
# paraview GUI runs the text of a --script without __file__, so the --script argument of the
# process is read instead), so the folder may be moved or renamed.
import argparse
import os
import sys

from paraview.simple import (ColorBy, Clip, CreateView, GetActiveView, GetColorTransferFunction, GetScalarBar, Glyph,
                             Hide, HideInteractiveWidgets, Render, SaveScreenshot, SetActiveSource, SetActiveView, Show,
                             XMLMultiBlockDataReader, XMLPolyDataReader, XMLUnstructuredGridReader)

# Colours of layers 1, 2, 3, ... (categorical; they repeat after eight layers).
PALETTE = [(0.90, 0.62, 0.00), (0.34, 0.71, 0.91), (0.00, 0.62, 0.45), (0.94, 0.89, 0.26),
           (0.00, 0.45, 0.70), (0.84, 0.37, 0.00), (0.80, 0.47, 0.65), (0.60, 0.60, 0.60)]


def script_folder():
    """The folder of this script: from __file__ (pvbatch, pvpython), else from the process's
    arguments (the paraview GUI, Linux /proc: --script=PATH, --script PATH or a positional PATH.py
    whose folder holds this run's files), else the current folder."""
    here = globals().get("__file__")
    if here:
        return os.path.dirname(os.path.abspath(here))
    try:
        with open("/proc/self/cmdline", "rb") as f:
            args = [a.decode(errors="replace") for a in f.read().split(b"\0")]
    except OSError:
        args = []
    candidates = []
    for i, a in enumerate(args[1:], 1):
        if a.startswith("--script="):
            candidates.append(a[len("--script="):])
        elif a == "--script" and i + 1 < len(args):
            candidates.append(args[i + 1])
        elif a.endswith(".py") and not a.startswith("-"):
            candidates.append(a)
    first = CELLS or (CAS[0][0] if CAS else None)
    for c in candidates:
        folder = os.path.dirname(os.path.abspath(c))
        if first and os.path.exists(os.path.join(folder, first)):
            return folder
    return os.getcwd()


FOLDER = script_folder()


def here(name):
    """The absolute path of a file of this folder; an error naming it when it is missing."""
    path = os.path.join(FOLDER, name)
    if not os.path.exists(path):
        raise RuntimeError(f"open_in_paraview.py: {name} is missing in {FOLDER} (was the folder changed after "
                           "dupin wrote it?); run it as 'paraview --script=FOLDER/open_in_paraview.py'")
    return path


def options():
    parser = argparse.ArgumentParser(prog="open_in_paraview.py",
                                     description="Opens dupin's results of this folder in ParaView.")
    parser.add_argument("--screenshot", metavar="PNG", help="save a picture of the view (e.g. under pvbatch)")
    parser.add_argument("--size", default="1600x1000", help="picture size WIDTHxHEIGHT (default 1600x1000)")
    args, _ = parser.parse_known_args([a for a in sys.argv[1:] if a])
    width, height = (int(x) for x in args.size.lower().split("x"))
    return args.screenshot, [width, height]


def reader(name, kind=XMLUnstructuredGridReader):
    return kind(registrationName=name, FileName=[here(name)])


def colour_by_layer(display, source, view):
    """Colours `display` by the cell array `layer`: one colour per layer number present in `source`
    (whatever the first number is), with a legend; a plain colour map if the values are not a few
    whole numbers."""
    lo, hi = source.CellData["layer"].GetRange()
    ColorBy(display, ("CELLS", "layer"))
    lut = GetColorTransferFunction("layer")
    if lo == int(lo) and hi == int(hi) and hi - lo < 64:
        values = list(range(int(lo), int(hi) + 1))
        lut.InterpretValuesAsCategories = 1
        lut.AnnotationsInitialized = 1
        lut.Annotations = [x for v in values for x in (str(v), f"layer {v}")]
        lut.IndexedColors = [c for i, _ in enumerate(values) for c in PALETTE[i % len(PALETTE)]]
    else:
        lut.InterpretValuesAsCategories = 0
        lut.RescaleTransferFunction(lo, hi)
    display.SetScalarBarVisibility(view, True)
    bar = GetScalarBar(lut, view)
    bar.WindowLocation = "Upper Right Corner"
    bar.ScalarBarLength = 0.2


def bounds(source):
    """The centre, the diagonal and the extents (x, y, z) of the bounding box of `source`."""
    source.UpdatePipeline()
    b = source.GetDataInformation().GetBounds()
    extents = [b[1] - b[0], b[3] - b[2], b[5] - b[4]]
    centre = [(b[0] + b[1]) / 2, (b[2] + b[3]) / 2, (b[4] + b[5]) / 2]
    return centre, sum(e * e for e in extents) ** 0.5, extents


def look_at(view, centre, diagonal, direction):
    n = sum(x * x for x in direction) ** 0.5
    view.CameraFocalPoint = centre
    view.CameraPosition = [c + 2.5 * diagonal * d / n for c, d in zip(centre, direction)]
    view.CameraViewUp = [0.0, 0.0, 1.0]
    view.ResetCamera()


def open_shell(view):
    """The 3D structure: a cut-away coloured by layer; the exact cells, the layers' patches, arcs and
    frames, the tetrahedra and isosurfaces loaded with the eye icon off (Nonlinear Subdivision Level set)."""
    cells = reader(CELLS)
    centre, diagonal, extents = bounds(cells)
    # The cut: a plane through the centre, normal to the shorter horizontal extent (the section runs
    # the long way); the camera looks at the cut face.
    axis = 0 if extents[0] <= extents[1] else 1
    normal = [1.0 if a == axis else 0.0 for a in range(3)]
    shown = Show(cells, view)
    shown.NonlinearSubdivisionLevel = SUBDIVISION
    colour_by_layer(shown, cells, view)
    if CELLS_LINEAR:
        # ParaView 5.11 / VTK 9.1 bug: a plain Clip or Slice of the rational Bezier cells of
        # cells.vtu gives garbage cell data (about half the clipped cells get `layer` values such as
        # -8e8 or 1e9): the cut-away is a Clip of the linear cells, which is correct.
        linear = reader(CELLS_LINEAR)
        cut = Clip(registrationName="cut-away (Clip of " + CELLS_LINEAR + ")", Input=linear)
    else:
        # Crinkle clip (whole cells, no cell cut) is correct on the Bezier cells of cells.vtu.
        cut = Clip(registrationName="cut-away (Crinkle clip of " + CELLS + ")", Input=cells)
        cut.Crinkleclip = 1
    cut.ClipType = "Plane"
    cut.ClipType.Origin = centre
    cut.ClipType.Normal = normal
    cut.Invert = 1  # keep the side opposite to the normal: the cut face looks along the normal
    Hide(cells, view)
    cut_display = Show(cut, view)
    cut_display.Ambient = 0.3  # the vertical cut face gets little of ParaView's key light
    cut_display.NonlinearSubdivisionLevel = SUBDIVISION
    colour_by_layer(cut_display, cut, view)
    if LAYERS:
        layers = reader(LAYERS, XMLMultiBlockDataReader)
        d = Show(layers, view)
        d.NonlinearSubdivisionLevel = SUBDIVISION
        Hide(layers, view)
    for name in ([TETS] if TETS else []) + ISOSURFACES:  # loaded when their eye icon is clicked
        reader(name, XMLPolyDataReader if name.endswith(".vtp") else XMLUnstructuredGridReader)
    SetActiveSource(cut)
    HideInteractiveWidgets(proxy=cut.ClipType)  # the GUI's plane widget (no-op under pvbatch)
    direction = [0.0, 0.0, 0.55]  # from the cut side, a little from the side and from above
    direction[axis], direction[1 - axis] = 1.0, -0.45
    look_at(view, centre, diagonal, direction)


def open_cas(view):
    """CAS files: patches coloured by circularity, arcs, node frames as arrows along the normal."""
    centre, diagonal = None, 0.0
    for patches, arcs, nodes in CAS:
        p = reader(patches)
        if centre is None:
            centre, diagonal, _ = bounds(p)
        d = Show(p, view)
        d.NonlinearSubdivisionLevel = SUBDIVISION
        ColorBy(d, ("CELLS", "circularity"))
        d.SetScalarBarVisibility(view, True)
        a = reader(arcs)
        d = Show(a, view)
        d.NonlinearSubdivisionLevel = SUBDIVISION
        d.ColorArrayName = ["POINTS", ""]  # solid colour
        d.AmbientColor = d.DiffuseColor = [0.1, 0.1, 0.1]
        d.LineWidth = 2.0
        n = reader(nodes)
        frames = Glyph(registrationName="frames of " + nodes, Input=n, GlyphType="Arrow")
        frames.OrientationArray = ["POINTS", "normal"]
        frames.ScaleArray = ["POINTS", "No scale array"]
        frames.ScaleFactor = 0.03 * diagonal
        frames.GlyphMode = "All Points"  # ParaView's default samples a random subset of the nodes
        d = Show(frames, view)
        d.ColorArrayName = ["POINTS", ""]  # solid colour
        SetActiveSource(p)
    look_at(view, centre, diagonal, [1.0, -1.2, 1.5])


def main():
    screenshot, size = options()
    view = GetActiveView()
    if view is None or view.GetXMLName() != "RenderView":
        view = CreateView("RenderView")
        SetActiveView(view)
    if screenshot:
        view.ViewSize = size  # text and legend at their size in the picture (not magnified)
    if CELLS:
        open_shell(view)
    else:
        open_cas(view)
    if VDB:
        print(f"open_in_paraview.py: {VDB} is not opened: ParaView 5.11 (Debian) has no OpenVDB reader; "
              "see dupin's README, 'Looking at the results in ParaView'")
    Render(view)
    print("open_in_paraview.py: opened " + FOLDER)
    if screenshot:
        SaveScreenshot(screenshot, view, ImageResolution=size)
        print("open_in_paraview.py: wrote " + screenshot)


main()
)PY";

/// A Python string literal of a plain file name, or None.
std::string pythonName(const std::string& name) {
  if (name.empty()) return "None";
  for (char c : name)
    if (c == '/' || c == '\\' || c == '"' || c == '\'' || static_cast<unsigned char>(c) < 0x20)
      throw std::invalid_argument("writeParaViewScript: not a plain file name: " + name);
  if (name == "." || name == "..") throw std::invalid_argument("writeParaViewScript: not a file name: " + name);
  return "\"" + name + "\"";
}

/// A folder compared by its lexically normal form without a trailing separator ("out/" is "out").
fs::path normalFolder(const fs::path& p) {
  fs::path n = (p.empty() ? fs::path(".") : p).lexically_normal();
  if (!n.has_filename() && n.has_parent_path() && n != n.root_path()) n = n.parent_path();
  return n;
}

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

} // namespace

ParaViewScriptFiles ParaViewScriptFiles::fromWritten(const std::string& folder,
                                                     const std::vector<std::string>& written) {
  ParaViewScriptFiles files;
  const fs::path dir = normalFolder(folder);
  std::vector<std::string> names;
  for (const std::string& w : written) {
    const fs::path p(w);
    if (normalFolder(p.parent_path()) == dir) names.push_back(p.filename().string());
  }
  auto has = [&](const std::string& name) {
    for (const std::string& n : names)
      if (n == name) return true;
    return false;
  };
  for (const std::string& n : names) {
    if (n == "cells.vtu")
      files.cells = n;
    else if (n == "cells_linear.vtu")
      files.cellsLinear = n;
    else if (n == "layers.vtm")
      files.layers = n;
    else if (n == "tets.vtu")
      files.tets = n;
    else if (n == "shell.vdb")
      files.vdb = n;
    else if (endsWith(n, ".vtp"))
      files.isosurfaces.push_back(n);
    else if (endsWith(n, "_patches.vtu")) {
      const std::string prefix = n.substr(0, n.size() - std::string("_patches.vtu").size());
      if (has(prefix + "_arcs.vtu") && has(prefix + "_nodes.vtu"))
        files.cas.push_back({n, prefix + "_arcs.vtu", prefix + "_nodes.vtu"});
    }
  }
  return files;
}

std::string writeParaViewScript(const std::string& path, const ParaViewScriptFiles& files, int subdivisionLevel) {
  if (!files.any()) throw std::invalid_argument("writeParaViewScript: no cells.vtu and no CAS files to open");
  if (subdivisionLevel < 0) throw std::invalid_argument("writeParaViewScript: subdivision level must be >= 0");
  std::string cas = "[";
  for (const auto& triple : files.cas) {
    if (triple.size() != 3) throw std::invalid_argument("writeParaViewScript: a CAS needs patches, arcs and nodes");
    cas += "\n    (" + pythonName(triple[0]) + ", " + pythonName(triple[1]) + ", " + pythonName(triple[2]) + "),";
  }
  cas += files.cas.empty() ? "]" : "\n]";
  std::string iso = "[";
  for (size_t i = 0; i < files.isosurfaces.size(); ++i) iso += (i ? ", " : "") + pythonName(files.isosurfaces[i]);
  iso += "]";
  std::string linearNote;
  if (!files.cells.empty())
    linearNote = files.cellsLinear.empty()
                     ? "  # not written by this run (outputs.vtk.subdivide 0): the cut-away is a Crinkle clip\n"
                       "# of cells.vtu (whole cells). For a plane cut write it (dupin shell --subdivide 2, or\n"
                       "# outputs.vtk.subdivide): a plain Clip or Slice of cells.vtu gives garbage cell data in\n"
                       "# ParaView 5.11 / VTK 9.1."
                     : "  # linear hexahedra: the cut-away is a Clip of these";
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "# open_in_paraview.py: written by dupin next to the files it opens.\n"
           "#   paraview --script=FOLDER/open_in_paraview.py   (or paraview FOLDER/open_in_paraview.py)\n"
           "#       a ready view in the ParaView GUI\n"
           "#   pvbatch FOLDER/open_in_paraview.py --screenshot view.png [--size 1600x1000]\n"
           "#       the same, offscreen (without a display: xvfb-run -a -s \"-noreset -screen 0 1600x1000x24\" pvbatch "
           "...)\n"
           "# (If ParaView's Python modules are not installed system-wide, put their folder on PYTHONPATH.)\n"
           "#\n"
           "# The files of this run, by name in this script's folder (None: not written):\n"
        << "CELLS = " << pythonName(files.cells) << "  # exact cells: rational VTK_BEZIER_HEXAHEDRON\n"
        << "CELLS_LINEAR = " << pythonName(files.cellsLinear) << linearNote << "\n"
        << "LAYERS = " << pythonName(files.layers) << "  # per vertex layer: patches, arcs, node frames\n"
        << "TETS = " << pythonName(files.tets) << "\n"
        << "VDB = " << pythonName(files.vdb) << "  # not opened: ParaView 5.11 has no OpenVDB reader\n"
        << "ISOSURFACES = " << iso << "\n"
        << "CAS = " << cas << "  # (patches, arcs, nodes)\n"
        << "SUBDIVISION = " << subdivisionLevel << "  # Nonlinear Subdivision Level of the curved cells\n"
        << kScriptBody;
  });
  return path;
}

std::string writeParaViewScript(const std::string& path, const std::vector<std::string>& written,
                                int subdivisionLevel) {
  const fs::path p(path);
  return writeParaViewScript(
      path, ParaViewScriptFiles::fromWritten(p.has_parent_path() ? p.parent_path().string() : ".", written),
      subdivisionLevel);
}

} // namespace dupin
