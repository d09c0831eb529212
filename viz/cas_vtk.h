#pragma once
/// VTK XML files of a cyclidic CAS for ParaView: exact rational Bézier patches and arcs, node frames.
#include "cas/cas_quality.h"
#include "cas/cyclidic_cas.h"
#include "cas/general_cas.h"

#include <string>
#include <vector>

namespace dupin {

/// Writes three files (each atomically) and returns their paths:
///  - PREFIX_patches.vtu: one VTK_BEZIER_QUADRILATERAL (degree 2, rational weights) per face;
///    cell data `face`, `circularity` (relative), `umbilic`, and the quality measures
///    (PatchQuality): `crossed`, `folded` (0/1), `min_jacobian_ratio`, `area`; with a reference
///    also `distance_ref` (largest sample distance, relative to its diagonal) and
///    `normal_deviation_ref_deg`.
///  - PREFIX_arcs.vtu: every arc as VTK_BEZIER_CURVE cells (degree 2, rational; arcs over 120° are
///    split); cell data `edge`, `radius` (mesh units, 0 for straight segments), `turning_deg` (angle
///    between a_vw and the chord) and `long_arc` (1 for arcs of 180° or more).
///  - PREFIX_nodes.vtu: one VTK_VERTEX per node with point vectors `e1`, `e2`, `normal`, point data
///    `mean_curvature` (Definition 4, mean_curvature.h; NaN where undefined); with a reference also
///    point data `normal_deviation_ref_deg` and `distance_ref`.
/// `quality` defaults to measureCasQuality(cas) without a reference.
/// In ParaView set "Nonlinear Subdivision Level" to 3 or more to see the curved cells.
std::vector<std::string> writeCasVtk(const std::string& prefix, const CyclidicCas& cas,
                                     const CasQuality* quality = nullptr);

/// A general CAS: PREFIX_arcs.vtu (as above) and PREFIX_nodes.vtu (point vectors `normal`, point
/// data `on_boundary` and `mean_curvature` (Lemma 3 / Definition 4; NaN where undefined)). Returns
/// the paths.
std::vector<std::string> writeGeneralCasVtk(const std::string& prefix, const GeneralCas& cas);

/// The VTK version string.
std::string vtkVersionString();

} // namespace dupin
