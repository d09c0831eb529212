#include "cas/reference_frames.h"

#include "cas/cyclidic_cas.h"
#include "geometry/circular_arc.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <memory>

namespace dupin {

namespace {

/// Indices 0, s, 2s, ... below n with at most `maxCount` of them.
std::vector<int> evenSample(int n, int maxCount) {
  std::vector<int> out;
  if (n <= 0 || maxCount <= 0) return out;
  const int stride = (n + maxCount - 1) / maxCount;
  for (int i = stride / 2; i < n; i += stride) out.push_back(i);
  return out;
}

Eigen::Matrix3d quaternionRotation(const double* q) {
  double r[9];
  ceres::QuaternionToRotation(q, r); // row-major; normalizes q
  Eigen::Matrix3d m;
  m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
  return m;
}

/// The samples of one component and their residuals as a function of R = Rot(q) R_initial.
struct ComponentSamples {
  int root = -1; ///< index into roots
  std::vector<int> vertices, halfedges, faces;
  std::vector<Eigen::Vector3d> referenceNormals; ///< per sampled vertex, oriented
  int numResiduals() const { return 3 * static_cast<int>(vertices.size() + halfedges.size() + faces.size()); }
};

class ReferenceResiduals {
public:
  ReferenceResiduals(const PolygonMesh& mesh, const MeshTopology& topo, const StartFrameBasis& basis,
                     const ComponentSamples& samples, const Frame& initial, const ReferenceSurface& reference,
                     size_t numRoots, double meanEdge, double normalWeight)
      : mesh_(mesh), topo_(topo), basis_(basis), samples_(samples), initial_(initial), reference_(reference),
        invEdge_(1.0 / meanEdge), normalWeight_(normalWeight), start_(numRoots, Frame::Identity()),
        frames_(mesh.vertices.size(), Frame::Identity()) {}

  bool operator()(double const* const* parameters, double* residuals) const {
    // Every sample lies in this component, so only start_[samples_.root] is read; only the frames
    // the samples read are filled in.
    start_[samples_.root] = quaternionRotation(parameters[0]) * initial_;
    auto frameAt = [&](int v) -> const Frame& {
      frames_[v] = basis_.frame(v, start_);
      return frames_[v];
    };
    int k = 0;
    auto put = [&](const Eigen::Vector3d& r) {
      residuals[k++] = r.x();
      residuals[k++] = r.y();
      residuals[k++] = r.z();
    };
    for (size_t i = 0; i < samples_.vertices.size(); ++i)
      put(normalWeight_ * (frameAt(samples_.vertices[i]).col(2) - samples_.referenceNormals[i]));
    for (int h : samples_.halfedges) {
      const int v = topo_.origin(h), w = topo_.target(h);
      const int l = basis_.identity.labels[h];
      const Eigen::Vector3d a = labelSign(l) * frameAt(v).col(labelAxis(l));
      Eigen::Vector3d mid;
      if (a.dot(mesh_.vertices[w] - mesh_.vertices[v]) >
          -(1.0 - 1e-12) * (mesh_.vertices[w] - mesh_.vertices[v]).norm())
        mid = CircularArc(mesh_.vertices[v], mesh_.vertices[w], a).pointAt(0.5);
      else
        mid = mesh_.vertices[v]; // tangent straight away from w: no arc; keep the residual finite
      put(invEdge_ * (mid - reference_.closestPoint(mid).point));
    }
    for (int f : samples_.faces) {
      frameAt(topo_.origin(topo_.faceHalfedge(f)));
      const Eigen::Vector3d c = buildFacePatch(mesh_, topo_, frames_, basis_.identity.labels, f).point(0.5, 0.5);
      if (!c.allFinite()) return false;
      put(invEdge_ * (c - reference_.closestPoint(c).point));
    }
    return true;
  }

private:
  const PolygonMesh& mesh_;
  const MeshTopology& topo_;
  const StartFrameBasis& basis_;
  const ComponentSamples& samples_;
  Frame initial_;
  const ReferenceSurface& reference_;
  double invEdge_, normalWeight_;
  mutable std::vector<Frame> start_;
  mutable std::vector<Frame> frames_; // scratch (Ceres runs this single-threaded)
};

double rms(const std::vector<double>& r) {
  double s = 0;
  for (double x : r) s += x * x;
  return r.empty() ? 0.0 : std::sqrt(s / r.size());
}

} // namespace

ReferenceFrameResult referenceStartFrames(const PolygonMesh& mesh, const MeshTopology& topo,
                                          const std::vector<int>& roots, const std::vector<Frame>& initial,
                                          const ReferenceSurface& reference, const ReferenceFrameOptions& options) {
  ReferenceFrameResult result;
  result.startFrames = initial;
  if (roots.empty()) return result;
  const StartFrameBasis basis = startFrameBasis(mesh, topo, roots);
  const auto& p = mesh.vertices;
  double meanEdge = 0;
  for (int e = 0; e < topo.numEdges(); ++e) meanEdge += (p[topo.origin(2 * e)] - p[topo.target(2 * e)]).norm();
  meanEdge /= std::max(1, topo.numEdges());
  if (!(meanEdge > 0.0)) return result;

  std::vector<ComponentSamples> comps(roots.size());
  for (size_t r = 0; r < roots.size(); ++r) comps[r].root = static_cast<int>(r);
  for (int v : evenSample(topo.numVertices(), options.maxSamples))
    if (basis.rootIndex[v] >= 0) comps[basis.rootIndex[v]].vertices.push_back(v);
  for (int e : evenSample(topo.numEdges(), options.maxSamples)) {
    comps[basis.rootIndex[topo.origin(2 * e)]].halfedges.push_back(2 * e);
  }
  for (int f : evenSample(topo.numFaces(), options.maxSamples))
    comps[basis.rootIndex[topo.origin(topo.faceHalfedge(f))]].faces.push_back(f);

  // Reference normals, oriented per component to agree with the initial normals on the whole
  // (a reference mesh may be oriented either way).
  for (ComponentSamples& c : comps) {
    double agree = 0;
    for (int v : c.vertices) {
      c.referenceNormals.push_back(reference.closestPoint(p[v]).normal);
      agree += c.referenceNormals.back().dot(basis.frame(v, initial).col(2));
    }
    if (agree < 0)
      for (Eigen::Vector3d& n : c.referenceNormals) n = -n;
    result.numVertexSamples += static_cast<int>(c.vertices.size());
    result.numEdgeSamples += static_cast<int>(c.halfedges.size());
    result.numFaceSamples += static_cast<int>(c.faces.size());
  }

  // Two starts: the given frames, and the closed-form maximum of the flow-circle objective plus
  // agreement of the sampled normals with the reference's (equal total weights). The landscape
  // of the distances has local minima; the better of the two solves is kept.
  int numTerms = 0;
  std::vector<Eigen::Matrix3d> m = flowCircleMatrices(mesh, topo, basis, roots.size(), &numTerms);
  std::vector<Frame> second;
  for (const ComponentSamples& c : comps) {
    const double w = c.vertices.empty() ? 0.0 : std::max(1.0, double(numTerms)) / double(result.numVertexSamples);
    for (size_t i = 0; i < c.vertices.size(); ++i) {
      const int v = c.vertices[i];
      m[c.root] +=
          (w * basis.signs[v][2]) * basis.pullBack(v, c.referenceNormals[i]) * Eigen::Vector3d::UnitZ().transpose();
    }
    second.push_back(bestRotation(m[c.root]));
  }

  bool first = true;
  const std::vector<Frame>* starts[] = {&initial, &second};
  for (const std::vector<Frame>* start : starts) {
    std::vector<std::array<double, 4>> quats(roots.size(), {1.0, 0.0, 0.0, 0.0});
    ceres::Problem problem;
    int numBlocks = 0;
    for (ComponentSamples& c : comps) {
      if (c.numResiduals() == 0) continue;
      auto* functor = new ReferenceResiduals(mesh, topo, basis, c, (*start)[c.root], reference, roots.size(), meanEdge,
                                             options.normalWeight);
      ++numBlocks;
      auto* cost = new ceres::DynamicNumericDiffCostFunction<ReferenceResiduals, ceres::CENTRAL>(functor);
      cost->AddParameterBlock(4);
      cost->SetNumResiduals(c.numResiduals());
      problem.AddResidualBlock(cost, nullptr, quats[c.root].data());
      problem.SetManifold(quats[c.root].data(), new ceres::QuaternionManifold);
    }
    if (numBlocks == 0) return result;

    ceres::Problem::EvaluateOptions eval;
    std::vector<double> residuals;
    double cost0 = 0;
    problem.Evaluate(eval, &cost0, &residuals, nullptr, nullptr);
    if (first) result.initialRms = rms(residuals);

    ceres::Solver::Options so;
    so.max_num_iterations = options.maxIterations;
    so.linear_solver_type = ceres::DENSE_QR;
    so.num_threads = 1;
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    result.iterations += static_cast<int>(summary.iterations.size()) - 1;

    double cost1 = 0;
    problem.Evaluate(eval, &cost1, &residuals, nullptr, nullptr);
    const double finalRms = rms(residuals);
    if (summary.IsSolutionUsable() && cost1 <= cost0 && (first || finalRms < result.finalRms)) {
      result.finalRms = finalRms;
      for (size_t r = 0; r < roots.size(); ++r)
        result.startFrames[r] = quaternionRotation(quats[r].data()) * (*start)[r];
    } else if (first) {
      result.finalRms = result.initialRms;
    }
    first = false;
  }
  return result;
}

} // namespace dupin
