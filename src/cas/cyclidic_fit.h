#pragma once
/// A cyclidic CAS fitted to a reference surface Φ (paper §6: optimize vertices and edges, do not
/// interpolate; Figure 23 rows 17 and 1,18), then made exact.
///
/// 1. Initial net: the principal-curvature network of Φ (curvatureNetwork()), halfedge labels as
///    propagateFrames() gives them, and per vertex the orthonormal frame (e1, e2, n) closest to
///    the projected chords of its edges and to Φ's normal (orthogonal Procrustes).
/// 2. Optimization (Ceres Levenberg–Marquardt, analytic Jacobians, sparse Cholesky) of the
///    vertices x_v and the frames F_v ∈ SO(3) (a 9-entry rotation matrix on the manifold
///    R exp([δ]×)) with, in units of the median edge length h of the net:
///     - the symmetry of every edge v -> w (labelled with axis k at v):
///         F_w − (I − 2 d dᵀ / |d|²) F_v D_k,  d = x_v − x_w,  D_k = diag(±1) negating column k,
///       i.e. the frame at w is the frame at v reflected in the bisector plane (transportFrame()).
///       This one term is f_cons and f_symm of the paper, and, the frames being orthonormal, the
///       90° angles (f_ang) and one tangent plane per node (f_pl) hold by construction;
///     - f_prox: distance to the tangent plane of Φ at π(x_v) (and to the boundary tangent for
///       net boundary vertices that lie on ∂Φ);
///     - normals: n_v − N(π(x_v)), the frame normal against Φ's (this fixes the 3 free parameters
///       of the cyclidic CAS, paper §6);
///     - f_Δ: second differences x_u − 2 x_v + x_w along the net's flow lines;
///     - anchor: x_v − x_v(initial), weak (the net would otherwise slide along Φ and off its edge);
///     - short turning: a_vw − (x_w − x_v)/|x_w − x_v| on every halfedge, the start tangent against
///       the chord (keeps the arcs short-turning and the quads near rectangles).
///    The symmetry weight grows ×growth per round until the largest symmetry residual is below
///    `symmetryGoal`; the other weights are fixed.
/// 3. Exact finish: the optimum's faces are nearly circular (the holonomy of a symmetric frame
///    field vanishes exactly on circular faces). The smallest move that makes them circular (Gauss–
///    Newton on the minimal-norm correction δ = Jᵀ(J Jᵀ)⁻¹(−r) of the two circle residuals of every
///    face, to the rounding level) gives the circular mesh, and the exact CAS is built through it
///    with frames propagated (propagateFrames()) from the optimized frame at the root, then compared
///    with the optimized frames (frameDriftDeg). (circularize() stalls at ~1e-11 there, which leaves
///    s_symm at ~1e-9 through the accumulated holonomy.)
/// Ceres runs single-threaded: the files are the same for any thread count (docs/determinism.md).
#include "cas/cyclidic_cas.h"
#include "common/log.h"
#include "mesh/polygon_mesh.h"
#include "surface/curvature_network.h"

#include <memory>
#include <string>
#include <vector>

namespace ceres {
class CostFunction;
class Manifold;
} // namespace ceres

namespace dupin {

class ReferenceSurface;

/// Options of fitCyclidicCas() (single-threaded: the same files for any --threads, docs/determinism.md). Weights are
/// dimensionless (residuals are lengths over the median edge length, or differences of unit vectors); the symmetry term
/// starts at constraintWeight.
/// Default least area fraction of Φ that the network of a fit must cover (issue 14: on
/// umbilic-rich surfaces, where dupin builds no singular vertices yet, a clear refusal).
inline constexpr double kMinCoverage = 0.5;

/// Empty if the fit's network covers at least `minCoverage` of Φ's area, otherwise what is missing
/// (for a refusal naming `surface` and the setting `relax` that lowers the limit).
std::string coverageShortfall(double coverage, double minCoverage, const std::string& surface,
                              const std::string& relax);

struct CyclidicFitOptions {
  NetworkOptions network; ///< the initial net: spacing (or rows and cols), smoothing
  int count = 0;          ///< > 0: about this many vertices (sets the spacing from Φ's area)
  /// Cut cells of the network at the boundary of Φ are kept only with corners in [a, 180° − a] for
  /// a = max(network.minBoundaryCellAngle, this): a cyclidic CAS has right angles at its nodes, and
  /// the arcs of a skewed cell turn far from their chords (CGAL's mesh_with_border at spacing 1.1:
  /// 17.5° at 45°, 4.7° at 70°, coverage 92.7 % and 87.3 %).
  double minCutCellAngle = 70;
  double proximityWeight = 10;      ///< f_prox
  double normalWeight = 1;          ///< frame normal against Φ's normal
  double fairnessWeight = 0.3;      ///< f_Δ on the vertices
  double chordWeight = 0.3;         ///< start tangent against the chord
  double anchorWeight = 0.1;        ///< closeness to the initial net (stops the net sliding along Φ)
  double constraintWeight = 100;    ///< symmetry (f_cons, f_symm) in the first round
  double growth = 100;              ///< symmetry weight factor per round
  int maxRounds = 10;               ///< rounds at most
  int iterationsPerRound = 4;       ///< Levenberg–Marquardt iterations per round at most
  double symmetryGoal = 1e-5;       ///< largest symmetry residual |F_w − ρ F_v D| that ends the optimization
  double circularTolerance = 1e-10; ///< the exact finish: face circularity / diagonal
  double maxFrameDriftDeg = 1.0;    ///< largest accepted rotation between exact and optimized frames
  /// Empty if usable, otherwise a message naming the first bad option.
  std::string validate() const;
};

/// Figures of a fitted CAS. Lengths relative to Φ's bounding-box diagonal, angles in degrees.
struct CyclidicFitMetrics {
  int numVertices = 0, numEdges = 0, numFaces = 0;
  double networkCoverage = 0; ///< area fraction of Φ covered by the initial network
  // The optimum (before the finish).
  double optimizedSymmetry = 0; ///< largest |F_w − ρ_vw F_v D_k|
  int rounds = 0, iterations = 0;
  // The exact finish.
  double finishMove = 0;     ///< largest vertex move of the circularization
  double maxCircularity = 0; ///< of the exact CAS's mesh
  int worstCircularFace = -1;
  double frameDriftDeg = 0; ///< largest rotation between the exact and the optimized frames
  int worstDriftVertex = -1;
  double sCons = 0, sSymm = 0, sAng = 0; ///< of the exact CAS (computeCasMetrics)
  // Quality of the exact CAS.
  double maxTurningDeg = 0, medianTurningDeg = 0; ///< start tangent against the chord, per halfedge
  int worstTurningEdge = -1;
  int longArcs = 0;                 ///< arcs of 180° or more
  double maxVertexDistance = 0;     ///< vertices from Φ
  double maxPatchDistance = 0;      ///< sampled patch points (5 × 5 per patch) from Φ
  double maxNormalDeviationDeg = 0; ///< frame normals against Φ's normal at the closest point
  int worstNormalVertex = -1;
  double networkSeconds = 0, optimizationSeconds = 0, finishSeconds = 0, seconds = 0;
};

/// Outcome of fitCyclidicCas().
struct CyclidicFit {
  CyclidicCas cas;           ///< the exact CAS (through the circular mesh)
  PolygonMesh network;       ///< the initial net
  PolygonMesh optimizedMesh; ///< the optimum's vertices (faces as `cas.mesh`)
  std::vector<Frame> optimizedFrames;
  CyclidicFitMetrics metrics;
  /// What the exact finish missed, one phrase each ("face circularity 3e-9 (goal 1e-10), worst face
  /// 17"; "frames drifted 4.2 deg from the optimum at vertex 310 (limit 1 deg)"); empty if exact.
  std::vector<std::string> problems;
  bool exact() const { return problems.empty(); }
};

/// Fits a cyclidic CAS to the triangle mesh `surface` (the same as `reference`'s). Throws
/// InputError (naming `file`) for a surface the network cannot handle, std::invalid_argument for
/// bad options, ComputationError if the network has singular vertices (not supported yet) or the
/// optimization fails. A finish that misses its goals is reported in CyclidicFit::problems.
CyclidicFit fitCyclidicCas(const PolygonMesh& surface, const ReferenceSurface& reference,
                           const CyclidicFitOptions& options, const std::string& file, const LogFn& log = {});

/// The network spacing that gives about `count` vertices on a surface of area `area`.
double spacingForCount(double area, int count);

namespace detail {
/// The hand-differentiated terms, for ceres::GradientChecker in tests (caller owns them).
/// Symmetry of an edge: parameters (x_v 3, x_w 3, F_v 9, F_w 9), 9 residuals, weight read at each
/// evaluation; `axis` is the frame axis of the edge at v.
std::unique_ptr<ceres::CostFunction> makeSymmetryCost(const double* weight, int axis);
/// Start tangent against chord: parameters (x_v 3, x_w 3, F_v 9), 3 residuals.
std::unique_ptr<ceres::CostFunction> makeChordCost(double weight, int axis, double sign);
/// SO(3) as 9 column-major entries, Plus(R, δ) = R exp([δ]×).
std::unique_ptr<ceres::Manifold> makeRotationManifold();
} // namespace detail

} // namespace dupin
