#include "volume/volume_structure.h"

#include "common/error.h"
#include "geometry/circle.h"
#include "mesh/mesh_topology.h"

#include <cmath>

namespace dupin {

std::array<int, 8> VolumeStructure::cellVertices(int layer, int face) const {
  const auto& f = base.mesh.faces[face];
  std::array<int, 8> c{};
  for (int q = 0; q < 4; ++q) {
    c[q] = vertexIndex(layer, f[q]);
    c[q + 4] = vertexIndex(layer + 1, f[q]);
  }
  return c;
}

std::vector<std::vector<Eigen::Vector3d>> constantOffsetLayers(const CyclidicCas& base,
                                                               const std::vector<double>& thicknesses) {
  std::vector<std::vector<Eigen::Vector3d>> layers;
  double total = 0;
  for (double d : thicknesses) {
    total += d;
    std::vector<Eigen::Vector3d> layer(base.mesh.vertices.size());
    for (size_t v = 0; v < layer.size(); ++v) layer[v] = base.mesh.vertices[v] + total * base.frames[v].col(2);
    layers.push_back(std::move(layer));
  }
  return layers;
}

VolumeStructure buildVolumeStructure(const CyclidicCas& base, const std::vector<std::vector<Eigen::Vector3d>>& layers,
                                     bool buildCells) {
  VolumeStructure vol;
  vol.base = base;
  vol.numLayers = static_cast<int>(layers.size());
  const int n = base.mesh.numVertices(), nf = base.mesh.numFaces();
  vol.vertices = base.mesh.vertices;
  vol.frames = base.frames;
  for (int k = 0; k < vol.numLayers; ++k) {
    if (static_cast<int>(layers[k].size()) != n)
      throw InputError("", "layer " + std::to_string(k + 1) + " has the wrong number of vertices");
    for (int v = 0; v < n; ++v) {
      const Eigen::Vector3d& p = vol.vertices[vol.vertexIndex(k, v)];
      const Eigen::Vector3d& q = layers[k][v];
      const Frame& f = vol.frames[vol.vertexIndex(k, v)];
      if (!q.allFinite())
        throw InputError("", "layer " + std::to_string(k + 1) + ": vertex " + std::to_string(v) + " is not finite");
      if (!((q - p).dot(f.col(2)) > 0.0))
        throw InputError("", "layer " + std::to_string(k + 1) + ": vertex " + std::to_string(v) +
                                 " is not above the layer below along its normal (thickness must be positive)");
    }
    for (int v = 0; v < n; ++v) {
      const int i = vol.vertexIndex(k, v);
      vol.vertices.push_back(layers[k][v]);
      vol.frames.push_back(transportFrame(vol.vertices[i], layers[k][v], vol.frames[i], 2));
    }
  }
  const MeshTopology topo(base.mesh);
  // Holonomy and circularity of every face: horizontal faces of every vertex layer, vertical
  // faces of every edge and cell layer.
  VolumeMetrics& m = vol.metrics;
  m.numLayers = vol.numLayers;
  m.numVertices = static_cast<int>(vol.vertices.size());
  m.numCells = vol.numLayers * nf;
  m.diagonal = boundingBoxDiagonal(vol.vertices);
  const auto& p = vol.vertices;
  auto carried = [&](int a, int b, const Frame& f, int axis) { return transportFrame(p[a], p[b], f, axis); };
  for (int k = 0; k <= vol.numLayers; ++k)
    for (int f = 0; f < nf; ++f) {
      const int h0 = topo.faceHalfedge(f);
      const int l0 = base.labels[h0];
      const int start = vol.vertexIndex(k, topo.origin(h0));
      Frame fr = vol.frames[start];
      int h = h0;
      for (int s = 0; s < 4; ++s, h = topo.next(h))
        fr = carried(vol.vertexIndex(k, topo.origin(h)), vol.vertexIndex(k, topo.target(h)), fr,
                     labelAxis(rotateLabel(l0, s)));
      m.maxHolonomy = std::max(m.maxHolonomy, frameDistance(fr, vol.frames[start]));
      const auto& fv = base.mesh.faces[f];
      m.maxFaceCircularity = std::max(m.maxFaceCircularity,
                                      concyclicityResidual(p[vol.vertexIndex(k, fv[0])], p[vol.vertexIndex(k, fv[1])],
                                                           p[vol.vertexIndex(k, fv[2])], p[vol.vertexIndex(k, fv[3])]));
    }
  for (int k = 0; k < vol.numLayers; ++k)
    for (int e = 0; e < topo.numEdges(); ++e) {
      const int h = 2 * e;
      const int a = vol.vertexIndex(k, topo.origin(h)), b = vol.vertexIndex(k, topo.target(h));
      const int c = vol.vertexIndex(k + 1, topo.target(h)), d = vol.vertexIndex(k + 1, topo.origin(h));
      const int axis = labelAxis(base.labels[h]);
      Frame fr = carried(a, b, vol.frames[a], axis);
      fr = carried(b, c, fr, 2);
      fr = carried(c, d, fr, axis);
      fr = carried(d, a, fr, 2);
      m.maxHolonomy = std::max(m.maxHolonomy, frameDistance(fr, vol.frames[a]));
      m.maxFaceCircularity = std::max(m.maxFaceCircularity, concyclicityResidual(p[a], p[b], p[c], p[d]));
    }
  if (m.diagonal > 0) m.maxFaceCircularity /= m.diagonal;
  m.layerThicknessMin.assign(vol.numLayers, INFINITY);
  m.layerThicknessMax.assign(vol.numLayers, 0.0);
  for (int k = 0; k < vol.numLayers; ++k)
    for (int v = 0; v < n; ++v) {
      const double t = (p[vol.vertexIndex(k + 1, v)] - p[vol.vertexIndex(k, v)]).norm();
      m.layerThicknessMin[k] = std::min(m.layerThicknessMin[k], t);
      m.layerThicknessMax[k] = std::max(m.layerThicknessMax[k], t);
    }
  if (buildCells) {
    vol.cells.reserve(static_cast<size_t>(vol.numLayers) * nf);
    for (int k = 0; k < vol.numLayers; ++k)
      for (int f = 0; f < nf; ++f) {
        const std::array<int, 8> cv = vol.cellVertices(k, f);
        // CyclidicCell corner order: c1 + 2 c2 + 4 c3 with (c1, c2) = (0,0), (1,0), (0,1), (1,1)
        const std::array<Eigen::Vector3d, 8> corners = {p[cv[0]], p[cv[1]], p[cv[3]], p[cv[2]],
                                                        p[cv[4]], p[cv[5]], p[cv[7]], p[cv[6]]};
        const int l0 = base.labels[topo.faceHalfedge(f)];
        const int l1 = rotateLabel(l0, 1);
        const Frame& f0 = vol.frames[cv[0]];
        vol.cells.emplace_back(corners, labelSign(l0) * f0.col(labelAxis(l0)), labelSign(l1) * f0.col(labelAxis(l1)),
                               f0.col(2));
      }
  }
  return vol;
}

void computeVolumeMetrics(VolumeStructure& vol, int quadratureOrder, int samples) {
  VolumeMetrics& m = vol.metrics;
  const int nf = vol.numBaseFaces();
  vol.cellMetrics.assign(vol.cells.size(), CellMetrics{});
  m.totalVolume = 0;
  m.minCellVolume = INFINITY;
  m.maxCellOrthogonalityError = 0;
  m.maxCellPurityError = 0;
  m.maxIsoCurveCircularity = 0;
  m.numUmbilicCells = 0;
  m.numFoldedCells = m.numPinchedCells = 0;
  m.minJacobianRatio = m.minThicknessRatio = INFINITY;
  m.worstJacobianCell = m.thinnestCell = -1;
  m.maxVerticalTurningDeg = 0;
  if (!vol.cells.empty()) {
    m.layerThicknessMin.assign(vol.numLayers, INFINITY);
    m.layerThicknessMax.assign(vol.numLayers, 0.0);
  }
  const auto& p = vol.vertices;
  for (size_t c = 0; c < vol.cells.size(); ++c) {
    const CyclidicCell& cell = vol.cells[c];
    CellMetrics& cm = vol.cellMetrics[c];
    cm.volume = cell.volume(quadratureOrder);
    const CyclidicCell::Shape shape = cell.shape(samples);
    cm.orthogonalityError = shape.orthogonalityError;
    cm.minThickness = shape.minThickness;
    cm.maxThickness = shape.maxThickness;
    cm.verticalTurningDeg = shape.maxVerticalTurningDeg;
    // The volume is the mean Jacobian over the unit cube.
    cm.minJacobianRatio = cm.volume != 0.0 ? shape.minJacobian / std::abs(cm.volume) : -INFINITY;
    const int k = static_cast<int>(c) / nf, f = static_cast<int>(c) % nf;
    const auto cv = vol.cellVertices(k, f);
    double circ = 0;
    static constexpr int kFaces[6][4] = {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                         {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (const auto& q : kFaces)
      circ = std::max(circ, concyclicityResidual(p[cv[q[0]]], p[cv[q[1]]], p[cv[q[2]]], p[cv[q[3]]]));
    cm.circularity = m.diagonal > 0 ? circ / m.diagonal : circ;
    // the three coordinate lines through the centre: a fourth point vs. the circle through three
    double iso = 0;
    for (int axis = 0; axis < 3; ++axis) {
      Eigen::Vector3d q[4];
      const double ts[4] = {0.0, 0.35, 0.7, 1.0};
      for (int i = 0; i < 4; ++i) {
        double a[3] = {0.5, 0.5, 0.5};
        a[axis] = ts[i];
        q[i] = cell.point(a[0], a[1], a[2]);
      }
      iso = std::max(iso, distanceFromCircleThrough(q[0], q[1], q[3], q[2]));
    }
    cm.isoCurveCircularity = m.diagonal > 0 ? iso / m.diagonal : iso;
    m.maxIsoCurveCircularity = std::max(m.maxIsoCurveCircularity, cm.isoCurveCircularity);
    double t = 0;
    for (int q = 0; q < 4; ++q) t += 0.25 * (p[cv[q + 4]] - p[cv[q]]).norm();
    cm.thickness = t;
    m.layerThicknessMin[k] = std::min(m.layerThicknessMin[k], cm.minThickness);
    m.layerThicknessMax[k] = std::max(m.layerThicknessMax[k], cm.maxThickness);
    m.numFoldedCells += cm.folded();
    m.numPinchedCells += cm.pinched();
    if (cm.minJacobianRatio < m.minJacobianRatio || m.worstJacobianCell < 0) {
      m.minJacobianRatio = cm.minJacobianRatio;
      m.worstJacobianCell = static_cast<int>(c);
    }
    const double ratio = t > 0 ? cm.minThickness / t : 1.0;
    if (ratio < m.minThicknessRatio || m.thinnestCell < 0) {
      m.minThicknessRatio = ratio;
      m.thinnestCell = static_cast<int>(c);
    }
    m.maxVerticalTurningDeg = std::max(m.maxVerticalTurningDeg, cm.verticalTurningDeg);
    m.totalVolume += cm.volume;
    m.minCellVolume = std::min(m.minCellVolume, cm.volume);
    m.maxCellOrthogonalityError = std::max(m.maxCellOrthogonalityError, cm.orthogonalityError);
    m.maxCellPurityError = std::max(m.maxCellPurityError, cell.purityError());
    if (cell.usedUmbilicFallback()) ++m.numUmbilicCells;
  }
  if (vol.cells.empty()) {
    m.minCellVolume = 0;
    m.minJacobianRatio = m.minThicknessRatio = 0;
  }
}

} // namespace dupin
