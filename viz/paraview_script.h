#pragma once
/// A ParaView Python script written next to dupin's VTK files: `paraview --script=OUTDIR/open_in_paraview.py`
/// opens a ready view, `pvbatch OUTDIR/open_in_paraview.py --screenshot PNG` saves it offscreen.
#include <string>
#include <vector>

namespace dupin {

/// The files a ParaView script opens, by name in the script's folder (empty: not written by the run).
struct ParaViewScriptFiles {
  std::string cells;       ///< cells.vtu (exact rational Bézier hexahedra)
  std::string cellsLinear; ///< cells_linear.vtu (linear hexahedra; the clip is made on these)
  std::string layers;      ///< layers.vtm
  std::string tets;        ///< tets.vtu
  std::string vdb;         ///< shell.vdb (not opened: ParaView 5.11 has no VDB reader; the script says so)
  /// Per CAS written ({patches, arcs, nodes} .vtu of one prefix, e.g. cas_patches.vtu ...).
  std::vector<std::vector<std::string>> cas;
  /// Isosurfaces (.vtp) of level sets.
  std::vector<std::string> isosurfaces;

  /// Picks the files ParaView opens from `written` (paths as returned by the writers; only those in
  /// `folder`, compared after lexical normalization, are taken), by their names as dupin writes
  /// them: cells.vtu, cells_linear.vtu, layers.vtm, tets.vtu, shell.vdb, PREFIX_patches.vtu with
  /// PREFIX_arcs.vtu and PREFIX_nodes.vtu, *.vtp.
  static ParaViewScriptFiles fromWritten(const std::string& folder, const std::vector<std::string>& written);

  /// True if there is something to open (cells or a complete CAS triple).
  bool any() const { return !cells.empty() || !cas.empty(); }
};

/// Writes PATH (atomically; a Python 3 script for ParaView 5.11's paraview.simple) and returns it.
/// The script finds its files relative to its own folder (the folder may be moved or renamed): from
/// `__file__` under pvbatch/pvpython, from the process's `--script` argument in the paraview GUI
/// (which runs a --script without `__file__`), else the current folder.
///
/// The view it builds: with cells, a cut-away (a plane Clip through the centre of the bounds, normal
/// +x, keeping x < centre) coloured by the cell array `layer` (one categorical colour per value
/// present, whatever the first number is), made on `cellsLinear` — a plain Clip or Slice of the
/// rational Bézier cells gives garbage cell data in ParaView 5.11 / VTK 9.1 — or, when the run wrote
/// no linear cells, a Crinkle clip of `cells` (whole cells; said in a comment); the exact cells
/// (hidden, Nonlinear Subdivision Level `subdivisionLevel`), layers.vtm and tets.vtu loaded hidden.
/// Without cells, every CAS: patches coloured by `circularity`, arcs, node frames as arrows along
/// `normal`. Options of the script: `--screenshot PNG`, `--size WxH`. Uses no GUI-only calls.
/// std::invalid_argument if `files` has nothing to open or a name is not a plain file name; OutputError
/// if PATH cannot be written.
std::string writeParaViewScript(const std::string& path, const ParaViewScriptFiles& files, int subdivisionLevel = 2);

/// The same for the files among `written` that lie in PATH's folder (ParaViewScriptFiles::fromWritten).
std::string writeParaViewScript(const std::string& path, const std::vector<std::string>& written,
                                int subdivisionLevel = 2);

} // namespace dupin
