#pragma once
/// strips.vtu: the developable strip model (cas/strips.h) as exact rational Bézier patches for ParaView.
#include "cas/strips.h"

#include <string>

namespace dupin {

/// Writes one VTK_BEZIER_QUADRILATERAL (degree 2 × 2, rational weights) per piece of the model (a
/// cone clipped to its face, StripModel::pieces order), atomically. Cell data: `strip`, `edge` (mesh
/// edge), `face`, `side` (+1 left of the flow direction, −1 right), `cone_type` (0 cone, 1 cylinder,
/// 2 plane). In ParaView set "Nonlinear Subdivision Level" to 3 or more to see the curved cells.
void writeStripsVtk(const std::string& path, const StripModel& model);

} // namespace dupin
