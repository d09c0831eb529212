#pragma once
/// Degree-of-freedom experiments: the numerical dimension of constraint sets of circular nets and
/// circular arc structures, from the rank of the constraint Jacobian at a point of the set.
///
/// - layerDof(): the next layer(s) of a 3D circular net over a fixed circular quad mesh (paper §5,
///   "Available degrees of freedom": 3 + m + n for an m×n grid; GEOMETRY.md, "Degrees of freedom").
/// - cyclidicCasDof(): the frames of a cyclidic CAS interpolating fixed vertices (paper §6,
///   "On the approximation problem": 3).
/// - orthogonalCasDof(): the edge vectors of an orthogonal quadrilateral CAS interpolating fixed
///   vertices (paper §6 says 4; measured on m×n grids: 3 + m + n at a cyclidic CAS, 3 + m or 3 + n
///   at generic points, see orthogonalCasDof()).
///
/// All experiments work in normalized coordinates (the base mesh translated to its centroid and
/// scaled to bounding-box diagonal 1), so residuals, singular values and thresholds are unit-free.
/// The Jacobians are exact (automatic differentiation of templated residuals) and sparse. Up to
/// DofOptions::denseLimit unknowns all singular values come from a dense SVD (LAPACK dgesvd, the
/// reference); above it the smallest ones come from volume/sparse_rank.h (block inverse iteration on
/// a shifted sparse Cholesky factorization of JᵀJ, Rayleigh–Ritz on J; docs/dof.md).
#include "geometry/mobius.h"
#include "mesh/polygon_mesh.h"

#include "common/error.h"

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <optional>
#include <string>
#include <vector>

namespace dupin {

/// How the singular values are computed.
enum class DofMethod {
  Auto,   ///< dense up to DofOptions::denseLimit unknowns, sparse above
  Dense,  ///< all singular values by a dense SVD (the reference; O(unknowns^3))
  Sparse, ///< the smallest singular values by sparse block inverse iteration (volume/sparse_rank.h)
};

/// An experiment with more unknowns than DofOptions::maxUnknowns: refused before any expensive
/// work (an InputError, so that library callers treat it as bad input; `dupin dof` skips the
/// experiment with one line instead).
class DofSizeError : public InputError {
public:
  using InputError::InputError;
};

/// Options of the DOF experiments; defaults are what `dupin dof` uses.
struct DofOptions {
  /// Rank threshold: singular values above threshold · sigma_max count (unit-free).
  double threshold = 1e-8;
  /// Largest accepted face circularity of the base mesh, relative to its bounding-box diagonal.
  double circularityTolerance = 1e-9;
  /// Largest number of unknowns (DofSizeError above). The sparse path needs memory for about
  /// (dof + 12) vectors of this length besides the factorization (docs/benchmarks.md).
  int maxUnknowns = 400000;
  /// DofMethod::Auto uses the dense SVD up to this many unknowns (about 5 s at 2000).
  int denseLimit = 1500;
  DofMethod method = DofMethod::Auto;
  /// layerDof(): layer k is the constant-distance offset at distance k · layerSpacing · (mean edge
  /// length of the base), along the normals of the cyclidic CAS through the base (offsetCas).
  double layerSpacing = 0.25;
  /// layerDof(): a sphere inversion applied to the whole 3D net (base and layers) in normalized
  /// coordinates before measuring; the image is again a 3D circular net. Its centre must lie away
  /// from the net (e.g. at distance >= 1.5 from the origin, since the base fits into a ball of
  /// radius 1 about its centroid).
  std::optional<SphereInversion> inversion;
  /// If > 0, measure at a generic point of the constraint set instead of the exact start point
  /// (offset layers, or the CAS of buildCyclidicCas): take three seeded random steps of this size
  /// in the kernel of the Jacobian (tangent to the set), each followed by a projection back onto the
  /// set. The size is relative to the mean edge length for positions (layerDof) and in radians or
  /// unit-vector components for the CAS experiments.
  double genericStep = 0.0;
  /// layerDof(): first walk the whole 3D net (base and layers) along the set of 3D circular nets
  /// with this connectivity, by the same random steps (of genericStep, or 0.05 if that is 0), so
  /// that the base loses any special symmetry (e.g. the parallels of surfaces of revolution, which
  /// are circles); then measure over the moved base.
  bool genericBase = false;
  unsigned seed = 1; ///< for the random steps
  /// Measure at the cyclidic CAS whose start frame continues the flow lines as circles (on a net
  /// sampled from a Dupin cyclide: the cyclide's own patches) instead of the mesh-normal start frame.
  bool cyclideFrames = false;

  /// Empty if usable, otherwise a message naming the first bad option.
  std::string validate() const;
};

/// The outcome of one experiment. DOF = unknowns − rank.
struct DofResult {
  std::string what;       ///< which experiment, e.g. "layers (L=1)"
  int unknowns = 0;       ///< columns of the Jacobian
  int equations = 0;      ///< rows of the Jacobian (scalar residuals)
  int rank = 0;           ///< number of singular values above threshold · sigma_max
  int dof = 0;            ///< unknowns − rank: dimension of the Jacobian's kernel
  double threshold = 0.0; ///< the relative rank threshold used
  /// sigma_rank / sigma_{rank+1} (sigma_i = 0 for i > min(equations, unknowns)); denominators are
  /// floored at eps · sigma_max (eps = 2.2e-16), so the gap is finite (<= 4.5e15). A large gap
  /// (> 1e4) means the rank does not depend on the threshold.
  double gap = 0.0;
  /// The rank at which the ratio sigma_r / sigma_{r+1} is largest over the whole spectrum; equals
  /// `rank` when the threshold sits in the spectrum's main gap.
  int largestGapRank = 0;
  /// Largest absolute constraint residual at the evaluation point (normalized units; distances for
  /// layerDof, radians or unit-vector components for the CAS experiments). ~1e-15 on the set.
  double residual = 0.0;
  /// Singular values sigma_{first+1}, sigma_{first+2}, ..., descending, normalized units: all
  /// min(equations, unknowns) of them from the dense SVD (first = 0); from the sparse path the
  /// smallest ones, counted among `unknowns` (sigma_i = 0 for i > equations): the numerical kernel
  /// and a few converged values above it (first = unknowns − singularValues.size()).
  std::vector<double> singularValues;
  int first = 0;
  double sigmaMax = 0.0; ///< the largest singular value
  /// "dense SVD" or "sparse"; with the sparse path `largestGapRank` is searched among the computed
  /// values only.
  std::string method;
  int iterations = 0;    ///< sparse path: block inverse iterations
  bool converged = true; ///< sparse path: false if the iteration stopped before converging
  double seconds = 0.0;  ///< time of the rank computation (Jacobian evaluation excluded)
  /// With genericStep > 0: how many of the three random steps towards a generic point moved (each
  /// is halved up to 10 times until its projection back onto the set converges). 0 means the count
  /// was measured at the start point after all; -1: no walk was asked for.
  int walkSteps = -1;

  /// sigma_k (1-based) where known: zero beyond min(equations, unknowns), NaN where not computed.
  double sigma(int k) const;
};

/// Rank, DOF, gap and singular values of a dense Jacobian with the relative threshold `threshold`
/// (the `what` and `residual` fields are left empty).
DofResult dofFromJacobian(const Eigen::MatrixXd& jacobian, double threshold);

/// The same from a sparse Jacobian by the sparse path (volume/sparse_rank.h); `kernelHint` is a
/// guess of the kernel dimension (speed only).
DofResult dofFromSparseJacobian(const Eigen::SparseMatrix<double>& jacobian, double threshold, int kernelHint = 0);

/// Dimension of the space of `layers` stacked next layers over the fixed circular quad mesh
/// `base` such that the whole 3D net stays circular (paper §5). Unknowns: the 3 · N · layers
/// coordinates of the layer vertices. Constraints: each "vertical" quad (v_{k−1}, w_{k−1}, w_k, v_k)
/// over a base edge (v, w) and each face of every new layer is circular. One circular quad
/// (a, b, c, d) gives two residuals: the signed distances of d from the plane and from the sphere
/// centred at the circumcentre of a, b, c (the three of the four vertices forming the best-shaped
/// triangle at the evaluation point). Both vanish iff d lies on the circle through a, b, c, and
/// their gradients in d (the plane's unit normal, the unit radial direction in the plane) are
/// independent, so this is a clean codimension-2 formulation wherever a, b, c are not collinear.
/// Evaluated at the constant-distance offsets (see DofOptions); where these are not on the set (CAS
/// normals that do not close up around a non-contractible loop) they are first projected onto it,
/// and DofResult::residual tells whether that succeeded. Generic expectation, if each cell
/// contributes exactly its 3 Miquel redundancies: layers · (3V − 2E + F), = layers · (3 + m + n) on
/// an m×n grid, 3 + k for k kites around a valence-k vertex, n for a generic ring of n×m faces
/// (n + m + 1 over a ring of revolution, whose parallels are circles). Throws InputError(file, reason) for a base mesh
/// that is not a manifold quad mesh or is not circular within options.circularityTolerance, DofSizeError for more
/// than options.maxUnknowns unknowns; std::invalid_argument for layers < 1 or invalid options.
DofResult layerDof(const PolygonMesh& base, int layers, const DofOptions& options = {}, const std::string& file = "");

/// Dimension of the space of cyclidic CAS interpolating the vertices of the circular quad mesh
/// `mesh` (paper §6: 3, "choose one edge vector and normal vector and propagate"). Unknowns: one
/// rotation-vector increment (3) per vertex frame, around the frames of buildCyclidicCas().
/// Constraints, per edge v → w: F_w P = transportFrame(v, w, F_v, axis) with the signed
/// permutation P of the tangent axes read off at the evaluation point (it accounts for label
/// seams); residual: the rotation vector of (F_w P)^T T(F_v) to first order, 3 per edge.
/// Throws InputError as layerDof() (except that it does not refuse singular vertices).
DofResult cyclidicCasDof(const PolygonMesh& mesh, const DofOptions& options = {}, const std::string& file = "");

/// Dimension of the space of orthogonal quadrilateral CAS interpolating the vertices of `mesh`
/// (paper §6: 4, "edge vectors in 2 neighbouring vertices determine the remaining"). Unknowns:
/// one unit edge vector a_vw per halfedge, 2 tangent-space parameters each, around the edge
/// vectors of buildCyclidicCas(). Constraints: f_cons a_wv = rho_vw(a_vw) (2 per edge);
/// <a_vu, a_vw> = 0 for consecutive halfedges at a vertex sharing a face (1 per face corner);
/// smooth flow lines, a_vu = −a_vw where a flow line passes straight through v (2 each); common
/// tangent plane per vertex, det(a_1, a_2, a_j) = 0 for j >= 3 (f_pl without the normal).
/// Measured on m×n grids: near the cyclidic CAS the solutions form two families, the CAS whose
/// edges of one flow-line family are all symmetric (Definition 5): 3 + m and 3 + n. They meet in
/// the 3-dimensional family of cyclidic CAS, where the kernel is their sum, 3 + m + n (what this
/// function reports with genericStep = 0); genericStep > 0 lands on one of them. The paper's 4
/// is reproduced only by the 1×1 grid. Throws InputError as layerDof(), and for meshes with singular vertices
/// (consecutive edges of a valence-k ≠ 4 vertex cannot all be orthogonal in one tangent plane).
DofResult orthogonalCasDof(const PolygonMesh& mesh, const DofOptions& options = {}, const std::string& file = "");

/// Face counts of a topological rectangle (detectGrid() of volume/grid_layout.h): m <= n faces
/// along its two directions.
struct GridShape {
  int m = 0, n = 0;
};

/// The grid shape of `mesh` (validated as quads and oriented, then detectGrid()), or std::nullopt if
/// it is not a manifold topological rectangle.
std::optional<GridShape> gridShape(const PolygonMesh& mesh);

} // namespace dupin
