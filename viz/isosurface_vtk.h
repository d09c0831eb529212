#pragma once
/// VTK files of the zero isosurfaces of the level sets (ParaView 5.11 has no OpenVDB reader).
#include "volume/level_set.h"

#include <string>
#include <vector>

namespace dupin {

/// Writes PATH (.vtp, atomically): the polygons of `mesh` (quads and triangles) as vtkPolyData,
/// double-precision points, no arrays. Throws OutputError.
void writeSurfaceVtp(const std::string& path, const PolygonMesh& mesh);

/// Writes FOLDER/isosurface_GRID.vtp (writeSurfaceVtp) for every isosurface of `summary`
/// (GRID = "shell", "layer_1", ...) and returns the paths in that order.
std::vector<std::string> writeIsosurfacesVtp(const std::string& folder, const LevelSetSummary& summary);

} // namespace dupin
