#pragma once
/// VTK XML files of a 3D cyclidic structure for ParaView: the exact curved cells, a linear
/// subdivision of them, and the layers (surfaces, arcs, node frames) as a multiblock dataset.
#include "geometry/circular_arc.h"
#include "geometry/cyclide_patch.h"
#include "volume/volume_structure.h"

#include <string>
#include <vector>

namespace dupin {

/// Writes PATH (.vtu, atomically) and returns it: one VTK_BEZIER_HEXAHEDRON (type 79, degree 2)
/// per cell, in the order of `volume.cells` (cell of face f in layer k is k * F + f), each with
/// its own 27 points (double precision) and rational weights (SetRationalWeights /
/// SetHigherOrderDegrees (2, 2, 2)): VTK and ParaView evaluate the exact cell. VTK parameters
/// (r, s, t) are dupin's (u, v, s). Cell data (from `volume.cellMetrics`, see CellMetrics):
///   layer (int, 1 .. L: layer 1 rests on the CAS), face (int), volume (mesh units^3), orthogonality_error,
///   circularity_error (relative to the diagonal), thickness (mesh units), iso_curve_circularity (relative), umbilic
///   (int, 1 if the cell's last weight came from the orthogonality fallback).
/// Requires cells and computeVolumeMetrics() (std::invalid_argument otherwise). Throws
/// OutputError if the file cannot be written, ComputationError for a control point at infinity.
std::string writeCellsVtu(const std::string& path, const VolumeStructure& volume);

/// Writes PATH (.vtu, atomically): every cell sampled on a (k + 1)^3 grid of exact points
/// (CyclidicCell::point at i / k), as k^3 linear VTK_HEXAHEDRON cells per cell, forming one
/// conforming hexahedral mesh: a point on a shared corner, arc or face is written once and used by
/// every cell through it (every interior quad is shared by exactly two hexahedra). Neighbouring
/// cells share their faces as point sets but parametrize them differently (the rational weights
/// of a side arc differ from patch to patch), so a shared sample is the exact point of the first
/// cell (in cell order) that reaches it; it lies on the other cells' faces too, at nearby
/// parameters. Interior samples are each cell's own. Cell data as writeCellsVtu (each
/// sub-hexahedron carries its cell's values) plus `cell`, the index of the exact cell.
/// k >= 1 (std::invalid_argument).
std::string writeLinearCellsVtu(const std::string& path, const VolumeStructure& volume, int subdivisions);

/// Writes PATH (.vtm) and its folder of pieces, and returns both paths ({PATH, FOLDER}). The
/// vtkMultiBlockDataSet has one block per vertex layer, named "layer_0" .. "layer_L", each with
/// three children:
///  - "patches": VTK_BEZIER_QUADRILATERAL (rational, degree 2) per face of the layer (layerPatches);
///    cell data face, cell_below (index of the cell whose top face it is, -1 on layer 0),
///    circularity (relative), umbilic.
///  - "arcs": VTK_BEZIER_CURVE (rational, degree 2; arcs over 120 degrees split) for every edge of
///    the layer (layerArcs); cell data edge, radius (mesh units, 0 when straight).
///  - "nodes": VTK_VERTEX per vertex with point data vertex (global index) and vectors e1, e2,
///    normal (the frame; normal = tangent of the vertical arc).
/// and a last block "vertical_arcs" (verticalArcs of every cell layer) with cell data vertex
/// (CAS vertex), layer (1 .. L: the verticals of layer k run from vertex layer k - 1 to k, so
/// "layer_k" is the top of layer k and "layer_0" the CAS), radius, thickness (chord).
///
/// vtkXMLMultiBlockDataWriter writes PATH = DIR/NAME.vtm and the folder DIR/NAME/ of pieces
/// (referenced from the .vtm by relative paths). Both are first written into a temporary folder
/// DIR/NAME.vtm.tmp-PID-N/; on success an existing DIR/NAME/ is moved aside, the new folder renamed
/// to DIR/NAME/, then the .vtm renamed over DIR/NAME.vtm (atomic), and the old folder and the
/// temporary folder removed. On any failure the temporary folder is removed, the old folder (if any)
/// put back, and OutputError thrown: no partial output is left. A reader that opens the old .vtm
/// during the two renames sees the new pieces (same names).
std::vector<std::string> writeLayersVtm(const std::string& path, const VolumeStructure& volume);

/// The exact face patches of vertex layer `layer` (0 .. numLayers), one per CAS face, corner (0,0)
/// at faces[f][0], (1,0) at faces[f][1]: the CAS patches for layer 0 (the cells' bottom faces if the
/// CAS has none), the top faces (CyclidicCell::face(5)) of the cells below for layer k > 0.
std::vector<CyclidePatch> layerPatches(const VolumeStructure& volume, int layer);

/// The arcs of vertex layer `layer`, one per CAS edge e (MeshTopology numbering) from
/// origin(2e) to target(2e), start tangent the frame axis given by the halfedge label (as for the
/// CAS; the frames of upper layers are carried up the vertical arcs).
std::vector<CircularArc> layerArcs(const VolumeStructure& volume, int layer);

/// The vertical arcs of cell layer `layer` (0 .. numLayers - 1), one per CAS vertex v: from vertex
/// (layer, v) to (layer + 1, v) with start tangent the frame normal (axis 2) at the lower vertex.
std::vector<CircularArc> verticalArcs(const VolumeStructure& volume, int layer);

} // namespace dupin
