#include "cas/circularity.h"

#include "geometry/circle.h"

namespace dupin {

CircularityReport measureCircularity(const PolygonMesh& mesh) {
  CircularityReport r;
  r.diagonal = boundingBoxDiagonal(mesh.vertices);
  r.perFace.assign(mesh.faces.size(), 0.0);
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const auto& face = mesh.faces[f];
    if (face.size() != 4) continue;
    const auto& p = mesh.vertices;
    const double c = concyclicityResidual(p[face[0]], p[face[1]], p[face[2]], p[face[3]]);
    r.perFace[f] = c;
    if (c > r.maxAbsolute || r.worstFace < 0) {
      r.maxAbsolute = c;
      r.worstFace = f;
    }
  }
  r.maxRelative = r.diagonal > 0 ? r.maxAbsolute / r.diagonal : 0.0;
  return r;
}

} // namespace dupin
