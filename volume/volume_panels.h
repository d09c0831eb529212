#pragma once
/// Planar glass panels of a 3D cyclidic structure: the horizontal faces of every vertex layer
/// (layer 0 is the CAS, layer k the top of cell layer k) are circular quads, so each is a flat panel
/// (cas/panels.h, docs/panels.md).
#include "cas/panels.h"
#include "volume/volume_structure.h"

#include <vector>

namespace dupin {

/// One panel per face of the CAS and vertex layer 0 .. numLayers, ordered by layer, then face.
/// Planarity relative to the bounding-box diagonal of all the structure's vertices; the gap of a
/// layer-k panel (k >= 1) is measured against the top face (s = 1) of the cell below it when the
/// cells are built, else against the cyclide patch of the layer's frames (buildFacePatch); layer 0
/// against the CAS patches (built from the CAS frames when the structure holds none, as after
/// readVolumeJson). Vertex ids are those of the structure (k·N + v).
std::vector<Panel> volumePanels(const VolumeStructure& volume, const PanelOptions& options = {});

} // namespace dupin
