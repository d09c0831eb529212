#pragma once
/// Exact circular nets: quad meshes whose faces are exactly circular (four concyclic vertices),
/// for users (starting meshes) and tests (oracles). GEOMETRY.md, "Exact oracle nets":
/// - the parameter grid of a surface of revolution along meridians and parallels is a 2D
///   circular net (every face is an isosceles trapezoid, symmetric in a meridian plane);
/// - a grid in spherical coordinates (r_k, θ_i, φ_j) is a 3D circular net;
/// - Möbius images (sphere inversions) of circular nets are circular nets; the Möbius image of a
///   torus grid is a principal grid of a Dupin cyclide.
///
/// Conventions for all generators: lengths in metres, angles in radians, z is up and the axis of
/// revolution. The azimuth u is the rotation angle around z measured from +x towards +y.
#include "geometry/mobius.h"
#include "mesh/polygon_mesh.h"

#include <Eigen/Core>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace dupin {

/// A closed parameter interval [begin, end] (metres or radians); generators require begin < end.
struct ParameterRange {
  double begin = 0.0;
  double end = 1.0;
  /// The range [a°, b°] in radians.
  static constexpr ParameterRange degrees(double a, double b) { return {a * kRadiansPerDegree, b * kRadiansPerDegree}; }
  static constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;
};

/// The nets generateCircularNet() can make. All are surfaces of revolution about z, sampled
/// along meridians (rows) and parallels (columns), optionally followed by a sphere inversion.
enum class CircularNetKind {
  Dome,        ///< elliptic dome (spherical cap if height == radius) with an opening at the apex
  Hyperboloid, ///< hyperboloid of one sheet: a cooling-tower-like shell
  Torus,       ///< torus patch
  Cyclide,     ///< Dupin cyclide patch: Möbius image of the torus patch (principal grid)
  Sphere,      ///< spherical-coordinate grid on a sphere about the origin
};

/// Dome profile: ellipse (ρ, z) = (radius · sin t, height · cos t), t the polar parameter
/// measured from the apex (t = 0) down; t = π/2 is the springing line on the plane z = 0.
struct DomeParams {
  double radius = 10.0;                                   ///< m, horizontal semi-axis (base radius)
  double height = 10.0;                                   ///< m, vertical semi-axis (== radius: spherical cap)
  ParameterRange polar = ParameterRange::degrees(15, 90); ///< rad, t in (0, π)
};

/// Hyperboloid of one sheet: ρ(z) = waistRadius · sqrt(1 + ((z − waistHeight) / shape)²),
/// sampled at equally spaced heights z.
struct HyperboloidParams {
  double waistRadius = 6.0;            ///< m, radius at the narrowest section (> 0)
  double waistHeight = 20.0;           ///< m, height of the narrowest section
  double shape = 15.0;                 ///< m, vertical semi-axis (> 0); smaller = more strongly curved
  ParameterRange height = {0.0, 30.0}; ///< m, z range; the defaults give base radius 10 m, top 7.2 m
};

/// Torus: (ρ, z) = (majorRadius + minorRadius · cos v, minorRadius · sin v), v the tube angle
/// (v = 0 on the outer equator, π/2 on the crown, π on the inner equator).
struct TorusParams {
  double majorRadius = 10.0;                             ///< m, distance of the tube centre from the axis
  double minorRadius = 4.0;                              ///< m, tube radius, 0 < minorRadius < majorRadius
  ParameterRange tube = ParameterRange::degrees(0, 180); ///< rad, shorter than a full turn (default: a vault)
};

/// Dupin cyclide: the torus patch of `CircularNetSpec::torus` mapped by `mobius`. The default
/// inversion centre lies in the ground plane z = 0 (which is kept, so the default vault still
/// stands on it), outside the solid torus and off the patch's mirror plane x = 0: the image of
/// the default torus vault is a non-symmetric ring-cyclide vault whose tube radius shrinks from
/// about 4.8 m to 3.3 m along its length.
struct CyclideParams {
  SphereInversion mobius = {Eigen::Vector3d(36.0, -48.0, 0.0), 60.0}; ///< m; fixes the origin
};

/// Sphere: (ρ, z) = (radius · sin θ, radius · cos θ), θ the polar angle from +z.
struct SphereParams {
  double radius = 10.0;                                    ///< m
  ParameterRange polar = ParameterRange::degrees(30, 120); ///< rad, θ in (0, π)
};

/// Everything generateCircularNet() needs. Only the parameter block of `kind` is used (and
/// `torus` for Cyclide). Defaults are architectural scale: a 10 m dome, a 30 m tower.
///
/// Layout of the result: vertex (i, j) — row i = 0..m along the meridian parameter (t, z, v or θ,
/// increasing), column j along the azimuth (j = 0..n, or 0..n−1 if `closed`) — has index
/// i · cols + j with cols = n + 1 (n if closed). Face (i, j) has index i · n + j and the vertices
/// (i,j), (i+1,j), (i+1,j+1), (i,j+1) in this or the reverse order, chosen so that the faces are
/// counter-clockwise seen from the outside (the side away from the axis for hyperboloids, from
/// the tube centre line for tori, from the centre for domes and spheres). After an inversion each
/// face is reversed once more, so faces stay counter-clockwise around the image of the outward
/// normal (the outward normal of the image when the inversion centre is outside the solid).
struct CircularNetSpec {
  CircularNetKind kind = CircularNetKind::Dome;
  int m = 8;  ///< faces along the meridians (rows of faces), >= 1
  int n = 16; ///< faces along the parallels (columns of faces), >= 1 (>= 3 if closed)
  ParameterRange azimuth = ParameterRange::degrees(0, 180); ///< rad, u range shorter than a full turn
  /// Full 360° ring: u = azimuth.begin + 2π j / n, j = 0..n−1, the grid wraps around (no seam
  /// vertices are duplicated) and azimuth.end is ignored.
  bool closed = false;

  DomeParams dome;
  HyperboloidParams hyperboloid;
  TorusParams torus; ///< for Torus, and the preimage for Cyclide
  CyclideParams cyclide;
  SphereParams sphere;

  /// Applied to every point at the end (after the cyclide's own inversion). Its centre must not
  /// lie on the (continuous) patch.
  std::optional<SphereInversion> inversion;

  /// Empty if the spec is usable, otherwise a message naming the first bad parameter.
  std::string validate() const;
};

/// Lower-case name of a kind ("dome", "hyperboloid", "torus", "cyclide", "sphere").
std::string toString(CircularNetKind kind);
/// The kind named `name` (as toString()); throws std::invalid_argument for an unknown name.
CircularNetKind circularNetKindFromString(const std::string& name);

/// Generates the circular net described by `spec` (layout and orientation: see CircularNetSpec).
/// Throws std::invalid_argument with the message of spec.validate() if the spec is not usable.
PolygonMesh generateCircularNet(const CircularNetSpec& spec);

/// A 3D circular net on a structured grid: every face of every hexahedral cell is a circular quad.
/// Vertex (i, j, k), 0 <= i < ni, 0 <= j < nj, 0 <= k < nk, is vertices[index(i, j, k)].
struct HexNet {
  std::vector<Eigen::Vector3d> vertices;
  int ni = 0, nj = 0, nk = 0; ///< vertex counts along i, j, k
  bool closedJ = false;       ///< j wraps around: the last cell column joins j = nj − 1 to j = 0
  /// True if (i, j, k) ↦ point reverses orientation (an odd number of inversions was applied).
  bool reversed = false;

  /// Index of vertex (i, j, k), i fastest; j is taken modulo nj if closedJ.
  int index(int i, int j, int k) const { return i + ni * ((closedJ ? j % nj : j) + nj * k); }
  int cellsI() const { return ni - 1; }
  int cellsJ() const { return closedJ ? nj : nj - 1; }
  int cellsK() const { return nk - 1; }
  int numCells() const { return cellsI() * cellsJ() * cellsK(); }
  /// The eight vertices of cell (i, j, k) in VTK_HEXAHEDRON order (four bottom corners counter-
  /// clockwise seen from the top face, then the four above them), positively oriented: the
  /// layer k comes first, or the layer k+1 if `reversed`.
  std::array<int, 8> cell(int i, int j, int k) const;
};

/// A block in spherical coordinates: point (r_k, θ_i, φ_j) = r (sin θ cos φ, sin θ sin φ, cos θ)
/// with equally spaced r, θ, φ. Every face is an isosceles trapezoid (r = const faces lie on
/// spheres, θ = const faces on cones, φ = const faces in planes). (i, j, k) ↦ (θ, φ, r) is
/// positively oriented.
struct SphericalBlockSpec {
  int cellsI = 4;                       ///< cells along the polar angle θ, >= 1
  int cellsJ = 8;                       ///< cells along the azimuth φ, >= 1 (>= 3 if closed)
  int cellsK = 2;                       ///< cells along the radius r, >= 1
  ParameterRange radius = {10.0, 11.0}; ///< m, 0 < begin < end; default a 1 m thick shell of a 10 m dome
  ParameterRange polar = ParameterRange::degrees(30, 90);  ///< rad, θ in (0, π)
  ParameterRange azimuth = ParameterRange::degrees(0, 90); ///< rad, shorter than a full turn
  bool closed = false; ///< φ = azimuth.begin + 2π j / cellsJ, j wraps around; azimuth.end ignored
  /// Applied to every point; its centre must lie outside the closed block.
  std::optional<SphereInversion> inversion;

  /// Empty if the spec is usable, otherwise a message naming the first bad parameter.
  std::string validate() const;
};

/// Generates the spherical block (see SphericalBlockSpec); throws std::invalid_argument with the
/// message of spec.validate() if it is not usable.
HexNet generateSphericalBlock(const SphericalBlockSpec& spec);

} // namespace dupin
