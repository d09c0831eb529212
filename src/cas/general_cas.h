#pragma once
/// General circular arc structures fitted to a reference surface (paper §2.1): quadrilateral,
/// hexagonal and triangular CAS. Variables are the vertex positions and the edge vectors a_vw
/// (unit, on the sphere manifold); the target functional is (1) of the paper,
///   F = λ1 f_prox + λ2 f_pl + λ3 f_cons + λ4 f_Δ + λ5 f_ang,
/// f_prox: distance to the tangent plane of Φ at π(v) (and to the boundary tangent for vertices on
/// ∂Φ); f_pl: det(a_{vw_{i−1}}, a_{vw_i}, a_{vw_{i+1}}) for consecutive edges at each vertex (one
/// tangent plane per node); f_cons: ρ_vw(a_vw) − a_wv (the end tangents of one arc are mirror
/// images in the bisector plane of v, w); f_Δ: second differences of vertices and of the tangent
/// intersection points s_uv along smooth flow lines (quad, tri), the graph Laplacian for hex;
/// f_ang: ⟨a_uv, a_uw⟩ − cos φ for the prescribed angle φ between consecutive edges.
/// Ceres Levenberg–Marquardt: sparse normal Cholesky (SuiteSparse) on small problems, conjugate
/// gradients on the normal equations above GeneralCasOptions::directLimit unknowns; hand-derived
/// Jacobians for f_cons and the tangent-point f_Δ, automatic ones for the rest. f_prox and f_Δ have
/// weight 100, the constraint weights start at GeneralCasOptions::constraintWeight and grow ×10 per
/// round (paper §2.1 and Figure 23, which starts at 1). Lengths are normalized by Φ's bounding-box
/// diagonal inside.
#include "cas/lattice.h"
#include "cas/mean_curvature_fit.h"
#include "cas/radius_repetition.h"
#include "common/log.h"
#include "geometry/circular_arc.h"
#include "mesh/polygon_mesh.h"

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace ceres {
class CostFunction;
} // namespace ceres

namespace dupin {

class ReferenceSurface;

/// Goals of the constraint residuals (the Figure 23 columns s_pl in degrees, s_cons and s_ang
/// dimensionless; see GeneralCasMetrics).
struct GeneralCasGoals {
  double plDeg = 0, cons = 0, ang = 0;
  double meanCurvature = 0;    ///< max |H_v − H| in 1 / mesh units; 0: no mean-curvature term (mean_curvature_fit.h)
  double boundaryDistance = 0; ///< s_prox_boundary with --boundary-only; 0: none
};

/// The documented goals per type (docs/benchmarks.md, "General CAS"): quad s_pl 1e-5°, s_cons
/// 1e-6, s_ang 7e-5 and hex 7e-6°, 2e-7, 1e-4 — the paper's Figure 23 rows of Figures 3a and 3b;
/// tri 2e-3°, 2e-4, 1e-3 — a triangular CAS has about as many constraints as unknowns (six arcs
/// at 60° in one plane at every node), so it reaches less: about half of these on an ellipsoid cap
/// at 500 vertices (the paper's own: 0.16°, 2e-3, 0.09).
GeneralCasGoals defaultGoals(CasType type);

struct GeneralCasOptions {
  double proximityWeight = 100; ///< λ1 (paper: 100)
  double fairnessWeight = 100;  ///< λ4 (paper: 100)
  /// λ2, λ3, λ5 in the first round. The paper starts at 1; here the functional is normalized by
  /// the bounding-box diagonal and the first rounds at 1 and 10 make no progress (their steps are
  /// rejected by the trust region, or, when forced, pull the mesh away from the constraints and cost
  /// more rounds later; docs/benchmarks.md), so the default starts at 100.
  double constraintWeight = 100;
  double growth = 10; ///< factor per round (paper: 10)
  int maxRounds = 10;
  int iterationsPerRound = 2; ///< Levenberg–Marquardt iterations per round at most
  int threads = 0;            ///< 0 = all hardware threads
  /// Linear solver of the Levenberg–Marquardt steps: sparse normal Cholesky (SuiteSparse), or
  /// conjugate gradients on the normal equations with a Jacobi preconditioner (inexact steps,
  /// much cheaper on large problems); Auto = Cholesky up to `directLimit` unknowns.
  enum class Solver { Auto, Cholesky, ConjugateGradients } solver = Solver::Auto;
  int directLimit = 20000;
  int cgIterations = 30; ///< conjugate-gradient iterations per step at most
  /// What the optimization aims for: it stops as soon as all three hold, and a result that misses
  /// one is not converged (GeneralCas::converged()). A goal of 0 means the type's default
  /// (defaultGoals()).
  GeneralCasGoals goals;
  MeanCurvatureFitOptions meanCurvature; ///< --mean-curvature, --boundary-only (mean_curvature_fit.h)
  /// Radius repetition (paper §3, f_rad; cas/radius_repetition.h): off by default.
  RadiusRepetitionOptions radius;
  std::string validate() const;
};

/// The paper's Figure 23 columns (lengths relative to the bounding-box diagonal of Φ; s_pl in
/// degrees). NaN where a column does not apply (s_Δ,e for hex CAS).
struct GeneralCasMetrics {
  int numVertices = 0, numEdges = 0, numFaces = 0;
  double sProx = 0, sPlDeg = 0, sCons = 0, sAng = 0, sDeltaV = 0, sDeltaE = 0;
  double seconds = 0;
  int iterations = 0, rounds = 0;
  int angleConstraints = 0, fairnessTerms = 0;
  int singularVertices = 0; ///< interior vertices of another valence than the type's (angles 360°/k)
  int foldedFaces = 0;      ///< faces folded over or self-crossing (foldedFaces())
  bool stalled = false;     ///< stopped early: two rounds without progress toward the goals
  /// With a mean-curvature target: max |H_v − H| (1 / mesh units) over the f_H nodes and the node
  /// where it is reached; max distance of the ∂Φ vertices to ∂Φ relative to the diagonal.
  double sH = std::numeric_limits<double>::quiet_NaN();
  int worstHNode = -1, meanCurvatureNodes = 0;
  double sProxBoundary = std::numeric_limits<double>::quiet_NaN();
};

/// A general CAS: vertices, polygon faces, a normal per node and the edge vectors of every arc.
struct GeneralCas {
  CasType type = CasType::Quad;
  double angleDeg = 90;
  PolygonMesh mesh;
  std::vector<Eigen::Vector3d> normals; ///< per vertex: normal of the common tangent plane of its arcs
  struct Edge {
    int v = 0, w = 0;
    Eigen::Vector3d avw = Eigen::Vector3d::UnitX(), awv = Eigen::Vector3d::UnitX();
  };
  std::vector<Edge> edges;
  std::vector<char> onBoundary; ///< vertex on ∂Φ
  GeneralCasMetrics metrics;
  GeneralCasGoals goals; ///< the goals the optimization had (defaults filled in)
  double targetMeanCurvature = std::numeric_limits<double>::quiet_NaN(); ///< H of f_H, NaN without
  std::vector<int> foldedFaces; ///< faces folded over or self-crossing, worst first (foldedFaces())
  RadiusGroups radius;          ///< radius-repetitive groups (empty unless GeneralCasOptions::radius)
  /// The arcs: through v and w, tangent to a_vw at v.
  std::vector<CircularArc> arcs() const;
  /// What the result misses, one phrase each: residuals above their goal ("s_pl 23 deg (goal
  /// 1e-05 deg)") and folded faces ("12 folded faces: 3 17 40 ..."); empty when converged.
  std::vector<std::string> missedGoals() const;
  bool converged() const { return missedGoals().empty(); }
};

/// Faces of `mesh` that fold over (a tangle): each face projected to the tangent plane of Φ at the
/// closest point of its centroid must be a simple polygon turning counter-clockwise about Φ's
/// normal (the orientation of latticeOnSurface() and meshOnSurface() meshes). Returns the faces
/// with a non-positive signed area (most negative first, relative to the face's squared
/// perimeter), then the self-crossing ones.
std::vector<int> foldedFaces(const PolygonMesh& mesh, const ReferenceSurface& reference);

/// One round of the optimization, for progress and benchmarks.
struct GeneralCasRound {
  int round = 0, iterations = 0;
  double weight = 0, seconds = 0;
  GeneralCasMetrics metrics;
};

/// Optimizes the CAS starting from `initial` (e.g. latticeOnSurface()), near `reference`. The
/// prescribed angles are those of the planar lattice at its interior vertices. Rounds of growing
/// constraint weight run until the goals are met, `maxRounds` are done, or two rounds in a row
/// gain less than a factor 1.5 on the worst residual/goal ratio (metrics.stalled); the result is
/// returned in every case (check converged()). `rounds` (optional)
/// receives one entry per round; progress goes to `log`. Throws std::invalid_argument for bad
/// options, InputError if the initial mesh is not a manifold, oriented polygon mesh.
GeneralCas fitGeneralCas(const LatticeMesh& initial, CasType type, double angleDeg, const ReferenceSurface& reference,
                         const GeneralCasOptions& options, const LogFn& log = {},
                         std::vector<GeneralCasRound>* rounds = nullptr);

namespace detail {
/// The hand-differentiated terms of fitGeneralCas(), for ceres::GradientChecker in tests (caller
/// owns them). f_cons on (v, w, a_vw, a_wv), the weight read through the pointer at each evaluation.
std::unique_ptr<ceres::CostFunction> makeConsistencyCost(const double* weight);
/// f_Δ on the tangent points s_uv − 2 s_vw + s_wz, on (u, v, w, z, a_uv, a_vw, a_wz).
std::unique_ptr<ceres::CostFunction> makeTangentPointCost(double weight);
} // namespace detail

} // namespace dupin

#include <nlohmann/json.hpp>

namespace dupin {

/// The cas.json document of a general CAS (docs/cas-json.md, "General CAS"): "format" "dupin.cas",
/// "kind" "general", vertices, faces, normals, on_boundary, edges with a_vw, a_wv and radius, and
/// the metrics (Figure 23 columns, without timings so that files are reproducible).
nlohmann::json generalCasToJson(const GeneralCas& cas, const std::string& source = "");
/// Writes it atomically. Throws OutputError.
void writeGeneralCasJson(const std::string& path, const GeneralCas& cas, const std::string& source = "");

} // namespace dupin
