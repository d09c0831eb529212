#pragma once
/// VTK XML files of a cyclidic CAS for ParaView: exact rational Bézier patches and arcs, node frames.
#include "cas/cyclidic_cas.h"
#include "cas/general_cas.h"

#include <string>
#include <vector>

namespace dupin {

/// Writes three files (each atomically) and returns their paths:
///  - PREFIX_patches.vtu: one VTK_BEZIER_QUADRILATERAL (degree 2, rational weights) per face;
///    cell data `face`, `circularity` (relative), `umbilic`.
///  - PREFIX_arcs.vtu: every arc as VTK_BEZIER_CURVE cells (degree 2, rational; arcs over 120° are
///    split); cell data `edge`, `radius` (mesh units, 0 for straight segments).
///  - PREFIX_nodes.vtu: one VTK_VERTEX per node with point vectors `e1`, `e2`, `normal`.
/// In ParaView set "Nonlinear Subdivision Level" to 3 or more to see the curved cells.
std::vector<std::string> writeCasVtk(const std::string& prefix, const CyclidicCas& cas);

/// A general CAS: PREFIX_arcs.vtu (as above) and PREFIX_nodes.vtu (point vectors `normal`, point
/// data `on_boundary`). Returns the paths.
std::vector<std::string> writeGeneralCasVtk(const std::string& prefix, const GeneralCas& cas);

/// The VTK version string.
std::string vtkVersionString();

} // namespace dupin
