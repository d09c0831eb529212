#pragma once
/// 3D cyclidic structures: circular hexahedral meshes over a cyclidic CAS, one layer of cells per
/// offset (paper §5, Figure 21). A multilayer building envelope.
#include "cas/cyclidic_cas.h"
#include "volume/cyclidic_cell.h"

#include <array>
#include <vector>

namespace dupin {

/// Measures of a 3D structure; lengths relative to the bounding-box diagonal of all vertices.
struct VolumeMetrics {
  int numLayers = 0, numVertices = 0, numCells = 0;
  double diagonal = 0.0;                  ///< mesh units
  double maxFaceCircularity = 0.0;        ///< every horizontal and vertical face
  double maxHolonomy = 0.0;               ///< frames carried around every face (0 iff circular)
  double maxCellOrthogonalityError = 0.0; ///< |cos| between coordinate directions at sample points
  double maxCellPurityError = 0.0;
  double maxIsoCurveCircularity = 0.0; ///< coordinate lines of the cells vs. circles
  double totalVolume = 0.0;            ///< mesh units^3
  double minCellVolume = 0.0;
  int numUmbilicCells = 0;
  std::vector<double> layerThicknessMin, layerThicknessMax; ///< per layer, mesh units
  double maxThicknessError = 0.0, rmsThicknessError = 0.0;  ///< vs. the requested thickness, mesh units
};

/// Per-cell measures (cell data of the VTK output).
struct CellMetrics {
  double volume = 0.0;
  double orthogonalityError = 0.0;
  double circularity = 0.0;         ///< worst of its six faces, relative
  double isoCurveCircularity = 0.0; ///< coordinate lines through the centre: distance from their circles, relative
  double thickness = 0.0;           ///< mean of the four vertical edges' chords, mesh units
};

/// A circular hexahedral mesh: layer 0 is the CAS, layer k + 1 lies on the side of the CAS normals.
/// Vertex v of layer k has index k * N + v (N = vertices of the CAS); cell of face f in layer k
/// (between vertex layers k and k + 1) has index k * F + f. These indices are 0-based; whatever a
/// user sees (summaries, messages, files: the `layer` arrays, volume.json cells, VDB grid names)
/// numbers the cell layers 1 .. L, so cell layer k here is "layer k + 1" there.
struct VolumeStructure {
  CyclidicCas base;
  int numLayers = 0;
  std::vector<Eigen::Vector3d> vertices; ///< (numLayers + 1) * N
  std::vector<Frame> frames;             ///< per vertex; column 2 = layer normal = vertical arc tangent
  std::vector<CyclidicCell> cells;       ///< numLayers * F (empty if not built)
  std::vector<CellMetrics> cellMetrics;  ///< per cell (empty if not computed)
  VolumeMetrics metrics;

  int numBaseVertices() const { return base.mesh.numVertices(); }
  int numBaseFaces() const { return base.mesh.numFaces(); }
  int vertexIndex(int layer, int v) const { return layer * numBaseVertices() + v; }
  /// The 8 vertex indices of a cell in VTK_HEXAHEDRON order: the face's corners at layer k
  /// (counter-clockwise seen from above), then the same at layer k + 1.
  std::array<int, 8> cellVertices(int layer, int face) const;
};

/// Builds the structure from the CAS and the vertex positions of the layers above it
/// (`layers[k][v]`, k = 0 is the first layer above the CAS): frames propagated up the vertical
/// edges (F_{v,k+1} = transportFrame(p_{v,k}, p_{v,k+1}, F_{v,k}, 2)), holonomy checked on
/// every face, and (if `buildCells`) the exact cell of every hexahedron. Throws InputError if a
/// layer goes to the wrong side of the CAS (against its normals) or has a zero-length vertical edge.
VolumeStructure buildVolumeStructure(const CyclidicCas& base, const std::vector<std::vector<Eigen::Vector3d>>& layers,
                                     bool buildCells = true);

/// Constant-distance layers: layer k at cumulative distance d_1 + ... + d_k along the CAS normals
/// (exact; every layer is an offset of the CAS with the same frames).
std::vector<std::vector<Eigen::Vector3d>> constantOffsetLayers(const CyclidicCas& base,
                                                               const std::vector<double>& thicknesses);

/// Computes per-cell measures and the summary (volume with `quadratureOrder`^3 Gauss points,
/// orthogonality on a `samples`^3 grid).
void computeVolumeMetrics(VolumeStructure& volume, int quadratureOrder = 4, int samples = 2);

} // namespace dupin
