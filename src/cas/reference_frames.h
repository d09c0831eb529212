#pragma once
/// The start frames of a cyclidic CAS chosen for closeness to a reference surface (the 3 free
/// parameters per component, paper §6): a small nonlinear least-squares problem over SO(3).
#include "cas/frame_field.h"
#include "surface/reference_surface.h"

#include <vector>

namespace dupin {

struct ReferenceFrameOptions {
  /// At most this many vertices, arcs and patches each are sampled (evenly over the index ranges),
  /// so the cost does not grow with the mesh.
  int maxSamples = 200;
  /// Weight of the normal residual n_v - N(π(v)) (dimensionless) against the distance residuals,
  /// which are measured in mean edge lengths.
  double normalWeight = 1.0;
  /// Levenberg–Marquardt iterations (Ceres).
  int maxIterations = 25;
};

struct ReferenceFrameResult {
  std::vector<Frame> startFrames; ///< one per root
  double initialRms = 0.0;        ///< rms of all residuals at the initial frames
  double finalRms = 0.0;          ///< and at the result
  int iterations = 0;
  int numVertexSamples = 0, numEdgeSamples = 0, numFaceSamples = 0;
};

/// Start frames that bring the CAS close to `reference`: minimizes over one rotation per root
///   sum_v w_n^2 |n_v - N(π(v))|^2 + sum_arcs |m_e - π(m_e)|^2 / h^2 + sum_faces |c_f - π(c_f)|^2 / h^2
/// with n_v the propagated normals at sampled vertices, N the reference normal at the closest
/// point (oriented per component to agree with the initial normals on the whole), m_e the
/// midpoints of sampled arcs, c_f the centres f(1/2, 1/2) of sampled patches and h the mean edge
/// length. Solved with Ceres on the quaternion manifold (numeric derivatives: the closest-point
/// map has no analytic Jacobian here), starting from `initial` (e.g. bestStartFrames()). A result
/// worse than the start (it cannot happen with a successful solve) returns `initial`.
ReferenceFrameResult referenceStartFrames(const PolygonMesh& mesh, const MeshTopology& topo,
                                          const std::vector<int>& roots, const std::vector<Frame>& initial,
                                          const ReferenceSurface& reference, const ReferenceFrameOptions& options = {});

} // namespace dupin
