#pragma once
/// Prescribed mean curvature in the general CAS fit (paper §2.3, "Optimization involving
/// curvatures", Figure 8): `dupin fit --mean-curvature H [--boundary-only]`.
///
/// Terms added to the functional (1) of fitGeneralCas() (docs/mean-curvature.md):
/// - f_H = Σ_v (H_v − H)² over the interior nodes of the type's valence (3 arcs of a hex CAS,
///   Lemma 3; 4 arcs of a right-angled quad CAS, Definition 4), with H_v the mean of the normal
///   curvatures of the node's arcs, κ_n(vw) = 2 (⟨w − v, n_v⟩ − ⟨a_vw, w − v⟩⟨a_vw, n_v⟩) / ‖w − v‖²
///   — the normal component of the curvature vector of the circle through v, w tangent to a_vw,
///   which is Lemma 3's 2⟨(w − v)/‖w − v‖², n_v⟩ once a_vw ⊥ n_v — and n_v the unit normal of the
///   plane of the node's edge vectors (the normalized sum of the cross products of consecutive
///   ones, oriented like Φ's normal). The same value as meanCurvature() (mean_curvature.h) on a
///   CAS whose arcs at a node share one tangent plane; derivatives by Ceres AutoDiff on the
///   templated formula (nodeMeanCurvatureT). Its weight is the constraint weight (f_pl, f_cons,
///   f_ang) times MeanCurvatureFitOptions::weight, growing with it round by round.
/// - The paper's extra regularization for hex CAS, f_Δ,hex = Σ ‖2(u − v) − (v − w)‖², over the
///   triples where u v is an arc and w is the vertex of v's third hexagon (the one not containing
///   the arc u v) opposite v: in a regular hexagonal lattice u, v, w lie on one line with
///   ‖v − w‖ = 2‖u − v‖, so the term vanishes there and penalizes sheared or wiggly hexagons (the
///   graph Laplacian alone lets them drift once proximity to Φ is gone).
/// - `boundaryOnly`: no proximity of the vertices to Φ; only the vertices on ∂Φ keep the boundary
///   term (distance to the tangent line of ∂Φ at the closest boundary point). The interior is free:
///   a soap film spanning the boundary curve, with the pressure H.
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace ceres {
class Problem;
class CostFunction;
} // namespace ceres

namespace dupin {

class MeshTopology;
class ReferenceSurface;
struct GeneralCas;

/// The mean-curvature part of GeneralCasOptions (GeneralCasOptions::meanCurvature).
struct MeanCurvatureFitOptions {
  bool enabled = false; ///< add f_H (and f_Δ,hex for hex CAS)
  double target = 0;    ///< H, 1 / mesh units; sign: H n_v is the mean curvature vector (mean_curvature.h)
  /// Goal of max_v |H_v − H| in 1 / mesh units; 0 = kDefaultRelativeGoal / (Φ's bounding-box diagonal).
  double goal = 0;
  static constexpr double kDefaultRelativeGoal = 1e-4;
  double weight = 1;                 ///< f_H relative to the constraint weight
  double regularizationWeight = 100; ///< λ of f_Δ,hex (hex only; 0: off), like f_Δ's 100
  /// λ of f_turn = Σ ‖a_vw − (w − v)/‖w − v‖‖² over all arcs (0: off): keeps arcs near their chords, so
  /// that H is reached by bending the film rather than by tilting the node normals (see the file comment).
  double turningWeight = 0;
  bool boundaryOnly = false;             ///< f_prox to ∂Φ only (also without `enabled`)
  const GeneralCas* warmStart = nullptr; ///< start edge vectors from this CAS (same mesh, e.g. the previous H)
  std::string validate() const;
};

/// The value of H_v (see the file comment) from the node v, the other ends w_i of its k arcs and
/// the arcs' unit tangents a_i at v, in the order of the fan around v; `orientation` (±1) flips the
/// normal. Templated for Ceres AutoDiff; T = double gives the value.
template <typename T>
T nodeMeanCurvatureT(const T* v, const T* const* w, const T* const* a, int k, double orientation) {
  using V3 = Eigen::Matrix<T, 3, 1>;
  const Eigen::Map<const V3> p(v);
  V3 n = V3::Zero();
  for (int i = 0; i < k; ++i) n += Eigen::Map<const V3>(a[i]).cross(Eigen::Map<const V3>(a[(i + 1) % k]));
  n *= T(orientation) / n.norm();
  T sum = T(0);
  for (int i = 0; i < k; ++i) {
    const Eigen::Map<const V3> t(a[i]);
    const V3 d = Eigen::Map<const V3>(w[i]) - p;
    sum += T(2) * (d.dot(n) - t.dot(d) * t.dot(n)) / d.squaredNorm();
  }
  return sum / T(k);
}

/// The nodes and triples the mean-curvature terms use, in the fit's halfedge numbering.
struct MeanCurvatureTerms {
  std::vector<int> nodes;                         ///< vertices with an f_H term
  std::vector<std::vector<int>> fans;             ///< per node: its outgoing halfedges (fan order)
  std::vector<double> orientation;                ///< per node: ±1, n_v along Φ's normal
  std::vector<std::array<int, 3>> regularization; ///< f_Δ,hex triples (u, v, w)
  int turningTerms = 0;                           ///< f_turn terms (one per halfedge)
  double targetNormalized = 0;                    ///< H · diagonal
  /// max |H_v − H| · diagonal over the nodes (0 without nodes) at the fit's normalized vertices `x`
  /// (3 per vertex) and edge vectors `a` (3 per halfedge: a of origin(h) toward target(h)); `worst`
  /// (optional) receives the node (vertex index) where it is reached.
  double maxDeviation(const double* x, const double* a, const MeshTopology& topo, int* worst = nullptr) const;
};

/// Adds f_H and f_Δ,hex (see the file comment) to `problem` over the parameter blocks `x` (3 per
/// vertex, normalized: (p − origin) / diagonal) and `a` (3 per halfedge) of fitGeneralCas(). Nodes:
/// interior vertices of valence `valence` that are lattice vertices (`latticeVertex`); `surfaceNormal`
/// (per vertex) orients n_v. `constraintWeight` is read at every evaluation. Nothing is added unless
/// options.enabled (the returned terms are then empty).
MeanCurvatureTerms addMeanCurvatureTerms(ceres::Problem& problem, const MeshTopology& topo, int valence, bool hex,
                                         const std::vector<char>& latticeVertex,
                                         const std::vector<Eigen::Vector3d>& surfaceNormal, double* x, double* a,
                                         double diagonal, const double* constraintWeight,
                                         const MeanCurvatureFitOptions& options);

/// `boundaryOnly`: adds for every vertex of `onBoundaryList` (the vertices on ∂Φ: LatticeMesh::onBoundary)
/// the distance to ∂Φ — the component of v − π∂(v) across the tangent of ∂Φ at π∂(v), 3 residuals,
/// weight the constraint weight (read at every evaluation), so that the boundary is held like the
/// constraints while the interior is free. `origin`, `diagonal`: the normalization of `x`. Returns
/// the vertices (empty unless options.boundaryOnly). Throws InputError if Φ has no boundary.
std::vector<int> addBoundaryOnlyTerms(ceres::Problem& problem, const MeshTopology& topo,
                                      const ReferenceSurface& reference, const Eigen::Vector3d& origin, double diagonal,
                                      double* x, const double* constraintWeight, const MeanCurvatureFitOptions& options,
                                      const std::vector<int>& onBoundaryList);

/// Overwrites the fit's start edge vectors `a` (3 per halfedge of `topo`) with those of `cas`
/// (edge e = halfedges 2e, 2e + 1, as fitGeneralCas() numbers them). Throws std::invalid_argument
/// if `cas` has another number of edges or other ends.
void warmStartEdgeVectors(const GeneralCas& cas, const MeshTopology& topo, std::vector<double>& a);

/// Largest distance of the vertices `boundary` of `vertices` to ∂Φ, relative to Φ's diagonal (NaN
/// if Φ has no boundary or the list is empty).
double maxBoundaryDistance(const ReferenceSurface& reference, const std::vector<Eigen::Vector3d>& vertices,
                           const std::vector<int>& boundary);

/// The same for the fit's normalized vertices `x` (p = origin + diagonal · x, 3 per vertex).
double maxBoundaryDistance(const ReferenceSurface& reference, const double* x, const Eigen::Vector3d& origin,
                           double diagonal, const std::vector<int>& boundary);

/// Goal of s_prox_boundary with --boundary-only (relative to the diagonal), like the constraint goals.
constexpr double kBoundaryOnlyGoal = 1e-6;

/// The phrases of GeneralCas::missedGoals() for the mean curvature ("max |H_v - H| 0.03 at node 17
/// (goal 1e-4, H = 0.5)") and the boundary distance of --boundary-only, empty when met or unused.
std::vector<std::string> missedMeanCurvatureGoals(const GeneralCas& cas);

/// Adds to a general cas.json document: "metrics" "s_prox_boundary" (NaN: null) and, with a
/// mean-curvature target, "mean_curvature_fit" {H, max_deviation, worst_node, goal, nodes,
/// boundary_only} and "goals" "max_mean_curvature_deviation" (docs/mean-curvature.md).
void addMeanCurvatureFitJson(nlohmann::json& doc, const GeneralCas& cas);

/// A range of H values "START:STOP:STEP" (STOP included when reached within 1e-9 of a step) or a
/// single number; throws std::invalid_argument with the reason for anything else (STEP zero or
/// pointing away from STOP, non-finite numbers, more than 1000 values).
std::vector<double> parseMeanCurvatureRange(const std::string& text);

namespace detail {
/// f_H of one node for ceres::GradientChecker (caller owns it): parameters v, w_1..w_k, a_1..a_k
/// (3 each), residual √weight · (H_v − target) with `weight` read through the pointer.
std::unique_ptr<ceres::CostFunction> makeMeanCurvatureCost(int k, double orientation, double target,
                                                           const double* weight);
} // namespace detail

} // namespace dupin
