#pragma once
/// Circularization of a quad mesh: move the vertices as little as possible so that every face has
/// a circumcircle (a circular mesh, the vertex set of a cyclidic CAS: paper §4, "Computational
/// issues"), optionally staying close to a reference surface Φ (paper §2.1, f_prox).
///
/// Formulation (one auxiliary circle per face, in the paper's style of auxiliary variables whose
/// consistency is part of the target functional): face f carries a circle with centre c_f,
/// radius r_f and unit axis n_f (on the sphere manifold). For every vertex v of f two residuals
///   n_f · (v − c_f)            (distance of v from the circle's plane),
///   ‖v − c_f‖ − r_f            (distance of v from the circle's sphere),
/// vanish iff v lies on the circle. Both are lengths with unit-vector gradients, so the Jacobian
/// is well conditioned for any face shape; each residual touches one vertex and one circle, which
/// keeps the normal equations sparse. Regularization (closeness to the input vertices, f_prox to
/// Φ with its boundary term, fairness f_Δ = ‖u − 2v + w‖² along flow lines) is weighted down per
/// round, the paper's "constraint weights grow ×10 per round" read the other way round, until the
/// circle residuals alone decide. The rounds run inside Ceres Levenberg–Marquardt solves
/// (SPARSE_NORMAL_CHOLESKY with SuiteSparse, analytic derivatives, multithreaded evaluation): a
/// round ends with a successful, hardly damped step.
///
/// Scale: the mesh is translated to its centroid and divided by its bounding-box diagonal, and all
/// residuals are measured in units of the median edge length, so weights and thresholds mean the
/// same for any model unit (results for a scaled input are the same, scaled). Degeneracy: a smooth
/// one-sided penalty keeps every edge above a safeguard length, and a face that has an edge shorter
/// than 1e-3 of the median edge counts as failed (a "circular" triangle with a doubled point is not
/// a circular quad); faces that miss the tolerance are reported, never hidden.
#include "common/log.h"
#include "mesh/polygon_mesh.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace ceres {
class CostFunction;
} // namespace ceres

namespace dupin {

class ReferenceSurface;

/// Options of circularize(). Weights are dimensionless (residuals are lengths divided by the
/// median edge length of the normalized input; the circle residuals have weight 1).
struct CircularizeOptions {
  /// Goal: max face circularity (GEOMETRY.md "Measures") relative to the bounding-box diagonal.
  double tolerance = 1e-10;
  /// Weight of ‖v − v_input‖ in round 0 (keeps the result near the input; with a reference
  /// surface it also stops vertices from sliding along Φ).
  double closenessWeight = 1.0;
  /// Weight of f_prox in round 0: distance to the tangent plane T_π(v) of Φ, and for boundary
  /// vertices distance to the boundary tangent T_π∂(v). Used only with a reference surface.
  double proximityWeight = 1.0;
  /// The boundary term of f_prox holds only boundary vertices of the net that start within this
  /// many median edges of ∂Φ (a net whose boundary is a staircase inside Φ keeps its shape; one
  /// built up to the boundary, as curvatureNetwork() does, stays on it). Infinity: every boundary
  /// vertex of the net is pulled to ∂Φ (the behaviour before issue 14).
  double boundaryReach = 0.25;
  /// Weight of f_Δ in round 0: second differences ‖u − 2v + w‖ along flow lines. Smooths noise
  /// (at 0.3 a net with 1% noise ends closer to the exact net than without) and keeps strongly
  /// perturbed inputs from converging to folded or collapsed faces.
  double fairnessWeight = 0.3;
  /// Weight of keeping every corner angle of the quads near its input value (residual
  /// cos θ − cos θ_input per corner, on the same schedule as the other terms): a principal net
  /// (corners near 90°) stays principal instead of shearing into a circular mesh with skewed
  /// corners. 0 = off (the behaviour before issue 14).
  double angleWeight = 1.0;
  /// The corner term applies to the faces of the input whose circularity (GEOMETRY.md
  /// "Measures") is at most this many median edges: nearly circular faces keep their corners,
  /// far from circular ones (cells cut by a boundary: trapezoids) must change them. Infinity: all.
  double angleFaceCircularity = 0.05;
  /// The schedule (paper §2.1: constraint weights ×10 "in each round of iteration"; here the
  /// regularization shrinks instead). A round ends with an accepted, hardly damped
  /// Levenberg–Marquardt step, and every regularization weight is then multiplied by `decay`.
  /// Phase 1 lasts fairnessSteps such steps, with f_Δ and closeness to the input. Phase 2 drops
  /// f_Δ (it makes each iteration two to three times as expensive) and anchors closeness at the
  /// phase-1 result (a proximal term, so the fairing is kept), whose weights then shrink by
  /// proximalDecay per round: that result is already near a circular mesh. fairnessSteps = 0:
  /// one phase, closeness to the input, `decay` throughout.
  int fairnessSteps = 1;
  double decay = 0.1;
  double proximalDecay = 0.01;
  /// Weight levels at most; the last (decay² · proximalDecay⁶ = 1e-14 of the initial weights by
  /// default, i.e. none) stays until the tolerance is met or the iterations run out.
  int maxRounds = 9;
  int iterations = 100; ///< Levenberg–Marquardt iterations at most, all rounds together
  int threads = 0;      ///< residual/Jacobian evaluation threads; 0 = all hardware threads
  /// Safeguard: edges are kept at least minEdgeFraction × the median input edge long (an input
  /// edge already shorter than twice that keeps at least half its length). A smooth one-sided
  /// penalty starts at twice this length (or at the input length, if shorter).
  double minEdgeFraction = 0.1;
  /// Edges shorter than this fraction of the median edge make a face fail the circularity check.
  double collapsedEdgeFraction = 1e-3;

  /// Empty if usable, otherwise a message naming the first bad option.
  std::string validate() const;
};

/// One Levenberg–Marquardt iteration of circularize(): the time-to-accuracy record.
struct CircularizeIteration {
  int round = 0, iteration = 0;
  double seconds = 0;        ///< wall time since circularize() started
  double cost = 0;           ///< Ceres cost of the round's target functional
  double maxCircularity = 0; ///< max face circularity / diagonal (collapsed faces count as +inf)
  double maxDistance = 0;    ///< max distance from Φ, or without Φ from the input vertex, / diagonal
};

/// Outcome of circularize(). Lengths are relative to the input's bounding-box diagonal.
struct CircularizeResult {
  PolygonMesh mesh;          ///< the circularized mesh, in input units and faces
  double maxCircularity = 0; ///< max face circularity / diagonal (infinite if a face collapsed)
  int worstFace = -1;        ///< face with the largest circularity
  /// Faces that miss the tolerance, have an edge shorter than collapsedEdgeFraction of the median
  /// edge, or an edge below the safeguard length; ascending.
  std::vector<int> failedFaces;
  double sProx = 0;                          ///< max distance of a vertex from Φ / diagonal; NaN without a reference
  double maxMove = 0;                        ///< max distance of a vertex from its input position / diagonal
  double shortestEdge = 0;                   ///< shortest edge / median input edge
  std::array<double, 2> inputCornerAngles{}; ///< smallest and largest corner angle of the input, degrees
  std::array<double, 2> cornerAngles{};      ///< smallest and largest corner angle of the result, degrees
  double maxCornerAngleChange = 0;           ///< largest change of a corner angle, degrees
  int rounds = 0;                            ///< regularization rounds used
  int iterations = 0;                        ///< Levenberg–Marquardt iterations
  double seconds = 0;                        ///< wall time
  bool converged = false;                    ///< every face meets the tolerance and no edge is below the safeguard
  std::string message;                       ///< what happened, for people
  std::vector<CircularizeIteration> history; ///< one entry per iteration (round 0 starts with iteration 0)
};

/// Circularizes a quad mesh (paper §2.1 target functional restricted to vertices, §4). `reference`
/// may be null: then only closeness to the input and fairness regularize. Progress (one line per
/// Levenberg–Marquardt iteration: cost, max circularity, max distance to Φ or max move) goes to
/// `log` at LogLevel::Info. Throws InputError (empty file name) if the mesh is not a manifold,
/// orientable quad mesh or has zero-length edges, std::invalid_argument for bad options.
/// Non-convergence is reported in the result, never thrown.
CircularizeResult circularize(const PolygonMesh& quads, const ReferenceSurface* reference,
                              const CircularizeOptions& options, const LogFn& log = {});

/// Per-face circularity check used by circularize() (and by tools and tests to judge any mesh).
struct CircularityCheck {
  std::vector<double> perFace;  ///< circularity / diagonal; +inf for a face with a collapsed edge
  std::vector<int> failedFaces; ///< perFace above the tolerance, ascending
  double maxCircularity = 0;    ///< max of perFace (+inf if a face collapsed)
  int worstFace = -1;
  int collapsedFaces = 0; ///< faces with an edge below collapsedEdgeFraction × median edge
};

/// Measures every quad face of `mesh` (GEOMETRY.md "Measures"); a face with an edge shorter than
/// collapsedEdgeFraction × the median edge length of `mesh` fails with circularity +inf.
CircularityCheck checkCircularity(const PolygonMesh& mesh, double tolerance, double collapsedEdgeFraction = 1e-3);

namespace detail {

/// The cost functions of circularize(), for ceres::GradientChecker in tests (caller owns them;
/// `scale` is 1 / median edge length; weights are read through the pointers at every evaluation).
/// Circle incidence: parameters (vertex 3, centre+radius 4, unit axis 3), 2 residuals.
std::unique_ptr<ceres::CostFunction> makeCircleIncidenceCost(double scale);
/// Closeness: parameters (vertex 3), residual weight · scale · (v − target).
std::unique_ptr<ceres::CostFunction> makeClosenessCost(const double* weight, double scale, const double target[3]);
/// Fairness: parameters (u 3, v 3, w 3), residual weight · scale · (u − 2v + w).
std::unique_ptr<ceres::CostFunction> makeFairnessCost(const double* weight, double scale);
/// Corner angle: parameters (previous 3, vertex 3, next 3), residual weight · (cos θ − targetCosine).
std::unique_ptr<ceres::CostFunction> makeCornerAngleCost(const double* weight, double targetCosine);
/// Edge safeguard: parameters (u 3, v 3), residual weight · max(0, 1 − ‖u − v‖ / activation).
std::unique_ptr<ceres::CostFunction> makeEdgeSafeguardCost(double weight, double activation);
/// f_prox for a normalized vertex v (mesh point = origin + diagonal · v): weight · scale ·
/// n·(v − π(v)), the tangent-plane distance; `boundary` selects the boundary term (3 residuals,
/// distance from the tangent line at π∂(v)).
std::unique_ptr<ceres::CostFunction> makeProximityCost(const ReferenceSurface* surface, const double origin[3],
                                                       double diagonal, const double* weight, double scale,
                                                       bool boundary);

} // namespace detail

} // namespace dupin
