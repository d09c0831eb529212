#pragma once
/// VTK file of a tetrahedral mesh of the shell.
#include "volume/tet_mesh.h"

#include <string>

namespace dupin {

/// Writes `path` (.vtu, atomically): one VTK_TETRA per tet, cell data `layer` (1 .. L, layer 1 on
/// the CAS: TetMesh::tetLayer + 1) and `cell` (index of the exact cell).
void writeTetsVtu(const std::string& path, const TetMesh& mesh);

} // namespace dupin
