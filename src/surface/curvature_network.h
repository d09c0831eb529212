#pragma once
/// Quad networks along the principal curvature lines of a reference surface Φ: the initial circular
/// mesh of a cyclidic CAS (paper §4, "Computational issues": initialize from a circular mesh that
/// approximates Φ and follows its principal curvature lines).
///
/// Method (the level-set approach of paper §3, after Pottmann et al. 2010, for curvature lines):
///  1. principal directions per vertex of Φ (principalCurvatures(), CGAL jet fitting);
///  2. a smooth line field on the triangles, in the doubled-angle representation z = e^{2iθ} (a
///     line field has no sign): sparse linear least squares of smoothness across edges (with the
///     discrete parallel transport between neighbouring triangles) plus closeness to the measured
///     directions, weighted by their anisotropy |k1 − k2| / (|k1| + |k2|) so that near umbilics the
///     field is interpolated from the surroundings instead of read off noise;
///  3. the field combed to a vector field d1 (and d2 = n × d1);
///  4. two scalar functions u, v on the vertices whose gradients follow d1 and d2 (piecewise-linear
///     least squares: the gradient component across the wanted direction vanishes, and a weak
///     unit-speed term fixes the scale, so u and v are close to arc length). The level sets of v
///     are then curves along d1, those of u curves along d2: the two families of curvature lines;
///  5. the network: the points where (u, v) takes the values of a square grid (located triangle by
///     triangle in the (u, v) plane, positions on Φ by barycentric interpolation), joined into
///     quads where a whole grid cell lies on Φ; cells cut by the boundary of the domain are kept
///     with their outer corners moved onto that boundary (NetworkOptions::boundaryCells); cells
///     that degenerate, are pinched at a corner, or lie outside the largest component are dropped,
///     so the result is a manifold disk-like quad mesh whose boundary vertices lie on ∂Φ (or on
///     the rim of a folded region of the map, flagged as such).
/// Works on connected disk-like surfaces (one boundary loop, Euler characteristic 1). Umbilic
/// regions are reported (the field is interpolated through them, so network edges there follow the
/// surrounding curvature lines rather than principal directions, which are undefined there).
#include "common/log.h"
#include "mesh/polygon_mesh.h"
#include "surface/curvature.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace dupin {

/// Options of curvatureNetwork(). Give either `spacing` or both `rows` and `cols`.
struct NetworkOptions {
  double spacing = 0; ///< grid step in u and v (≈ edge length), mesh units; 0 = use rows and cols
  int rows = 0;       ///< faces along v over the (u, v) bounding box (the d2 direction)
  int cols = 0;       ///< faces along u over the (u, v) bounding box (the d1 direction)
  /// Smoothing length of the direction field, in mean edge lengths of Φ: structures in the
  /// measured directions shorter than this are smoothed away (noise of scanned meshes).
  double smoothingRings = 3;
  /// Weight of the unit-speed term |∇u · d1 − 1|² relative to the alignment term |∇u · d2|²:
  /// smaller follows the field more closely, larger keeps the spacing more uniform.
  double speedWeight = 0.02;
  /// Keep the grid cells cut by the boundary of the domain (∂Φ, or the rim of a folded region of
  /// the (u, v) map) instead of a staircase of whole cells: every cell with a corner on the
  /// domain, its corners off the domain (or closer to the boundary than boundarySnap steps) moved
  /// to the closest point of the boundary in (u, v); cells that degenerate (see below) are dropped.
  bool boundaryCells = true;
  /// Grid vertices on the domain closer to its boundary than this many grid steps are moved onto
  /// it too (else the cell beyond would keep a sliver side).
  double boundarySnap = 0.35;
  /// A cut cell is kept if its (u, v) image stays convex with every corner angle in
  /// [minBoundaryCellAngle, 180° − minBoundaryCellAngle] and every side at least 0.2 steps long.
  double minBoundaryCellAngle = 45;
  /// At most this many grid points (guards against a spacing far below the size of Φ).
  long long maxGridPoints = 20'000'000;
  CurvatureOptions curvature;

  /// Empty if usable, otherwise a message naming the first bad option.
  std::string validate() const;
};

/// A connected set of umbilic vertices of Φ (PrincipalCurvatures::umbilic).
struct UmbilicRegion {
  int vertices = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double radius = 0;        ///< largest distance of its vertices from the centroid
  std::vector<int> members; ///< its vertices (indices into NetworkResult::triangles)
  /// Fraction of its vertices under the network (in the (u, v) quad of a network face, on an
  /// unfolded triangle): 0 means the network has a hole or an edge there (the map folds around it).
  double coveredFraction = 0;
};

/// Outcome of curvatureNetwork().
struct NetworkResult {
  PolygonMesh quads; ///< the network: quads (i, j), (i+1, j), (i+1, j+1), (i, j+1) counter-clockwise about Φ's normal
  /// (u, v) of each network vertex: the grid point, or for a vertex moved onto the boundary the
  /// (u, v) of that boundary point.
  std::vector<Eigen::Vector2d> parameters;
  /// (i, j) of each network vertex: u = u0 + i · du, v = v0 + j · dv (before a move onto the boundary)
  std::vector<Eigen::Vector2i> gridIndex;
  /// Per network vertex: 1 if it was moved onto ∂Φ (it lies on a boundary edge of `triangles`).
  std::vector<char> onSurfaceBoundary;
  /// Per network vertex: 1 if it was moved onto the rim of a folded region of the (u, v) map (a
  /// hole of the domain inside Φ: umbilic or singular directions), not onto ∂Φ.
  std::vector<char> onFoldBoundary;
  double u0 = 0, v0 = 0, du = 0, dv = 0; ///< the grid
  int gridCols = 0, gridRows = 0;        ///< grid cells over the (u, v) bounding box

  PolygonMesh triangles;                  ///< Φ as triangles, consistently oriented (the domain of u, v)
  std::vector<Eigen::Vector2d> surfaceUV; ///< (u, v) per vertex of `triangles`
  std::vector<Eigen::Vector3d> fieldD1;   ///< combed unit field d1 per triangle (in its plane)
  std::vector<double> fieldConfidence;    ///< |z| of the smoothed doubled-angle field per triangle, in [0, 1]

  std::vector<UmbilicRegion> umbilicRegions; ///< largest first
  int umbilicVertices = 0;                   ///< vertices of Φ flagged umbilic
  int unfittedVertices = 0;                  ///< vertices without a curvature estimate
  int combingSeams = 0;     ///< edges across which the combed field disagrees (half-integer singularities)
  int flippedTriangles = 0; ///< triangles with an inverted or degenerate (u, v) image; no grid point is taken from them
  /// Area fraction of Φ in the network's domain: the largest connected region of unfolded triangles.
  double domainAreaFraction = 0;
  /// Area fraction of Φ covered by the network: the area of the part of Φ whose (u, v) lies in
  /// the (u, v) quad of a network face, over the area of Φ. This, not the domain, is what the
  /// network covers.
  double coveredAreaFraction = 0;
  /// The uncovered rest, by cause: area fraction of Φ outside the domain (folded or separated by
  /// folds of the (u, v) map: umbilic regions, singular directions) ...
  double uncoveredByFolds = 0;
  /// ... and inside the domain but under no quad (between the network and ∂Φ or a fold's rim:
  /// dropped degenerate cells, the chords of cut cells).
  double uncoveredInDomain = 0;
  /// The quads' own area (each quad as the mean of its two triangulations) over the area of Φ.
  double quadAreaFraction = 0;
  int droppedQuads = 0;         ///< complete grid cells dropped to keep the network manifold and connected
  int boundaryQuads = 0;        ///< network faces from cells cut by the boundary (corners moved onto it)
  int droppedBoundaryQuads = 0; ///< cut cells dropped: degenerate, pinched or disconnected
  double meanAngleError = 0;    ///< degrees: network edges against the field at their midpoints
  double maxAngleError = 0;
  double seconds = 0;
};

/// Builds the quad network of `surface` (a triangle or polygon mesh; polygons are triangulated as
/// triangulateFaces()). `file` names the surface in errors. Throws InputError for meshes that are
/// not manifold, not connected or not disk-like, have NaN or degenerate edges, or give an empty
/// network (spacing larger than Φ); std::invalid_argument for bad options. Progress goes to `log`.
NetworkResult curvatureNetwork(const PolygonMesh& surface, const NetworkOptions& options, const std::string& file,
                               const LogFn& log = {});

} // namespace dupin
