#pragma once
/// Circularity of the faces of a quad mesh: how far each face is from having a circumcircle.
#include "mesh/polygon_mesh.h"

#include <vector>

namespace dupin {

/// Per-face circularity and its worst case. The circularity of a quad is the largest distance of
/// one of its vertices from the circle through the other three (GEOMETRY.md, "Measures").
struct CircularityReport {
  std::vector<double> perFace; ///< absolute, in mesh units
  double maxAbsolute = 0.0;
  double maxRelative = 0.0; ///< maxAbsolute / diagonal
  int worstFace = -1;
  double diagonal = 0.0; ///< bounding-box diagonal of the vertices
};

/// Measures every quad face (faces of other sizes get 0 and are not counted).
CircularityReport measureCircularity(const PolygonMesh& mesh);

} // namespace dupin
