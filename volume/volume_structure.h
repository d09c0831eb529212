#pragma once
/// 3D cyclidic structures: circular hexahedral meshes over a cyclidic CAS, one layer of cells per
/// offset (paper §5, Figure 21). A multilayer building envelope.
#include "cas/cyclidic_cas.h"
#include "volume/cyclidic_cell.h"

#include <array>
#include <vector>

namespace dupin {

/// A cell thinner somewhere than this fraction of its corner thickness is pinched.
inline constexpr double kPinchRatio = 0.5;
/// Default relative tolerance of a layer's thickness against its wish (StackOptions::thicknessTolerance).
inline constexpr double kThicknessTolerance = 0.05;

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
  /// Per layer, mesh units: across the cells (CellMetrics::minThickness/maxThickness) when the
  /// cells are built, else the chords of the vertical edges.
  std::vector<double> layerThicknessMin, layerThicknessMax;
  double maxThicknessError = 0.0, rmsThicknessError = 0.0; ///< vs. the requested thickness, mesh units
  /// Inside the cells (CyclidicCell::shape on the (n+1)^3 parameter grid):
  int numFoldedCells = 0;         ///< cells whose Jacobian is <= 0 somewhere (or whose volume is)
  int numPinchedCells = 0;        ///< cells thinner inside than kPinchRatio times their corner thickness
  double minJacobianRatio = 0.0;  ///< min over cells of minJacobian / (volume): <= 0 means folded
  int worstJacobianCell = -1;     ///< the cell of minJacobianRatio
  double minThicknessRatio = 0.0; ///< min over cells of minThickness / corner thickness
  int thinnestCell = -1;          ///< the cell of minThicknessRatio
  double maxVerticalTurningDeg = 0.0;
};

/// Per-cell measures (cell data of the VTK output).
struct CellMetrics {
  double volume = 0.0;
  double orthogonalityError = 0.0;
  double circularity = 0.0;         ///< worst of its six faces, relative
  double isoCurveCircularity = 0.0; ///< coordinate lines through the centre: distance from their circles, relative
  double thickness = 0.0;           ///< mean of the four vertical edges' chords, mesh units
  /// Inside the cell (CyclidicCell::shape): min/max thickness across it (mesh units), smallest
  /// Jacobian over the volume (mean Jacobian), largest turning of a vertical coordinate line.
  double minThickness = 0.0, maxThickness = 0.0;
  double minJacobianRatio = 0.0;
  double verticalTurningDeg = 0.0;
  bool folded() const { return !(volume > 0.0) || !(minJacobianRatio > 0.0); }
  bool pinched() const { return thickness > 0.0 && minThickness < kPinchRatio * thickness; }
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

/// Computes per-cell measures and the summary (volume with `quadratureOrder`^3 Gauss points;
/// orthogonality, Jacobian, thickness and turning on the (samples+1)^3 grid of CyclidicCell::shape,
/// boundary included).
void computeVolumeMetrics(VolumeStructure& volume, int quadratureOrder = 4, int samples = 4);

} // namespace dupin
