#include "mesh/circular_nets.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace dupin {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;
constexpr double kDegreesPerRadian = 180.0 / kPi;
/// Refuse nets larger than this many vertices (a typing error, not a mesh anyone wants).
constexpr std::int64_t kMaxVertices = 50'000'000;
/// A point closer than this fraction of the patch size to the patch counts as "on the patch".
constexpr double kOnSurfaceTolerance = 1e-9;

std::string number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

std::string degrees(const ParameterRange& range) {
  return "[" + number(range.begin * kDegreesPerRadian) + ", " + number(range.end * kDegreesPerRadian) + "] deg";
}

std::string metres(const ParameterRange& range) {
  return "[" + number(range.begin) + ", " + number(range.end) + "] m";
}

bool isFinite(const ParameterRange& range) {
  return std::isfinite(range.begin) && std::isfinite(range.end);
}

/// Value at step i of `steps` equal steps over the range; exact at both ends.
double sample(const ParameterRange& range, int i, int steps) {
  const double t = static_cast<double>(i) / steps;
  return range.begin * (1.0 - t) + range.end * t;
}

/// Whether `angle` + 2πk lies in [range.begin − tol, range.end + tol] for some integer k.
bool angleInRange(double angle, const ParameterRange& range, double tol) {
  double shifted = std::fmod(angle - range.begin, kTwoPi);
  if (shifted < 0.0) shifted += kTwoPi;
  return shifted <= range.end - range.begin + tol || shifted >= kTwoPi - tol;
}

/// "" or the reason why `range` is not an angle range 0 < begin < end < π (polar angles, which
/// must keep away from the poles where a row of vertices would collapse to a point).
std::string checkPolarRange(const std::string& what, const ParameterRange& range) {
  if (!isFinite(range) || !(range.begin > 0.0 && range.begin < range.end && range.end < kPi))
    return what + " " + degrees(range) +
           ": need 0 < begin < end < 180 deg (a pole would collapse a row of vertices to a point)";
  return "";
}

/// "" or the reason why `range` is not an angle range begin < end shorter than a full turn.
std::string checkOpenAngleRange(const std::string& what, const ParameterRange& range) {
  if (!isFinite(range) || !(range.begin < range.end)) return what + " " + degrees(range) + ": need begin < end";
  if (!(range.end - range.begin < kTwoPi))
    return what + " " + degrees(range) + ": must be shorter than a full turn (360 deg)";
  return "";
}

/// "" or the reason why an inversion is unusable (its centre is checked against the surface elsewhere).
std::string checkInversion(const std::string& what, const SphereInversion& inversion) {
  if (!inversion.centre.allFinite()) return what + ": centre must be finite";
  if (!(inversion.radius > 0.0) || !std::isfinite(inversion.radius))
    return what + ": radius must be positive and finite, got " + number(inversion.radius) + " m";
  return "";
}

std::string vectorString(const Eigen::Vector3d& x) {
  return "(" + number(x.x()) + ", " + number(x.y()) + ", " + number(x.z()) + ")";
}

/// The meridian profile of a surface of revolution: point(s) = (distance from the z axis, height)
/// for the parameter s in `range`.
struct Profile {
  std::function<Eigen::Vector2d(double)> point;
  /// For a point q of the meridian half-plane, the only parameter (modulo 2π for angles) at which
  /// the profile can pass through q.
  std::function<double(const Eigen::Vector2d&)> parameterOf;
  ParameterRange range;
  bool angular = false; ///< s is an angle (compare modulo 2π)
  /// The face order (i,j), (i+1,j), (i+1,j+1), (i,j+1) is counter-clockwise around the inward
  /// normal. That order has the normal ∂s × ∂u, which in the meridian plane is the profile
  /// tangent turned +90° (to the left of the direction of increasing s).
  bool inward = false;
};

/// Profile of an ellipse (a sin t, c cos t), t from the apex: domes and spheres.
Profile ellipseProfile(double a, double c, const ParameterRange& polar) {
  Profile profile;
  profile.point = [a, c](double t) { return Eigen::Vector2d(a * std::sin(t), c * std::cos(t)); };
  profile.parameterOf = [a, c](const Eigen::Vector2d& q) { return std::atan2(q.x() / a, q.y() / c); };
  profile.range = polar;
  profile.angular = true;
  profile.inward = false; // t runs from the apex outwards and down: its left side is outside
  return profile;
}

/// Profile of the torus (R + r cos v, r sin v); also the preimage of the cyclide.
Profile torusProfile(const TorusParams& torus) {
  const double major = torus.majorRadius, minor = torus.minorRadius;
  Profile profile;
  profile.point = [major, minor](double v) {
    return Eigen::Vector2d(major + minor * std::cos(v), minor * std::sin(v));
  };
  profile.parameterOf = [major](const Eigen::Vector2d& q) { return std::atan2(q.y(), q.x() - major); };
  profile.range = torus.tube;
  profile.angular = true;
  profile.inward = true; // v turns counter-clockwise around the tube centre: its left side is inside
  return profile;
}

Profile profileOf(const CircularNetSpec& spec) {
  switch (spec.kind) {
  case CircularNetKind::Dome:
    return ellipseProfile(spec.dome.radius, spec.dome.height, spec.dome.polar);
  case CircularNetKind::Sphere:
    return ellipseProfile(spec.sphere.radius, spec.sphere.radius, spec.sphere.polar);
  case CircularNetKind::Torus:
  case CircularNetKind::Cyclide:
    return torusProfile(spec.torus);
  case CircularNetKind::Hyperboloid: {
    const HyperboloidParams h = spec.hyperboloid;
    Profile profile;
    profile.point = [h](double z) {
      const double w = (z - h.waistHeight) / h.shape;
      return Eigen::Vector2d(h.waistRadius * std::sqrt(1.0 + w * w), z);
    };
    profile.parameterOf = [](const Eigen::Vector2d& q) { return q.y(); };
    profile.range = h.height;
    profile.inward = true; // z runs upwards: its left side faces the axis
    return profile;
  }
  }
  throw std::invalid_argument("circular net: unknown kind");
}

/// Whether the point x (in the coordinates of the surface of revolution) lies on the patch: on
/// the profile within its parameter range and within the azimuth range.
bool onPatch(const Eigen::Vector3d& x, const Profile& profile, const CircularNetSpec& spec) {
  const Eigen::Vector2d q(std::hypot(x.x(), x.y()), x.z());
  const double size = std::max({profile.point(profile.range.begin).norm(), profile.point(profile.range.end).norm(),
                                profile.point(0.5 * (profile.range.begin + profile.range.end)).norm()});
  const double tol = kOnSurfaceTolerance * size;
  const double s = profile.parameterOf(q);
  if ((profile.point(s) - q).norm() > tol) return false;
  const double sTol = profile.angular ? tol / size : tol;
  const bool inRange = profile.angular ? angleInRange(s, profile.range, sTol)
                                       : s >= profile.range.begin - sTol && s <= profile.range.end + sTol;
  if (!inRange) return false;
  if (spec.closed) return true;
  // Every profile keeps a positive distance from the axis, so q.x() > 0 here.
  return angleInRange(std::atan2(x.y(), x.x()), spec.azimuth, tol / q.x());
}

std::string checkKindParameters(const CircularNetSpec& spec) {
  switch (spec.kind) {
  case CircularNetKind::Dome: {
    const DomeParams& d = spec.dome;
    if (!(d.radius > 0.0) || !std::isfinite(d.radius))
      return "dome: radius must be positive and finite, got " + number(d.radius) + " m";
    if (!(d.height > 0.0) || !std::isfinite(d.height))
      return "dome: height must be positive and finite, got " + number(d.height) + " m";
    return checkPolarRange("dome: polar angle range", d.polar);
  }
  case CircularNetKind::Hyperboloid: {
    const HyperboloidParams& h = spec.hyperboloid;
    if (!(h.waistRadius > 0.0) || !std::isfinite(h.waistRadius))
      return "hyperboloid: waist radius must be positive and finite, got " + number(h.waistRadius) + " m";
    if (!(h.shape > 0.0) || !std::isfinite(h.shape))
      return "hyperboloid: shape (vertical semi-axis) must be positive and finite, got " + number(h.shape) + " m";
    if (!std::isfinite(h.waistHeight))
      return "hyperboloid: waist height must be finite, got " + number(h.waistHeight) + " m";
    if (!isFinite(h.height) || !(h.height.begin < h.height.end))
      return "hyperboloid: height range " + metres(h.height) + ": need begin < end";
    return "";
  }
  case CircularNetKind::Torus:
  case CircularNetKind::Cyclide: {
    const TorusParams& t = spec.torus;
    const std::string what = spec.kind == CircularNetKind::Torus ? "torus" : "cyclide: torus";
    if (!std::isfinite(t.majorRadius) || !(t.minorRadius > 0.0 && t.minorRadius < t.majorRadius))
      return what + ": need 0 < minor radius < major radius, got minor " + number(t.minorRadius) + " m, major " +
             number(t.majorRadius) + " m";
    if (std::string problem = checkOpenAngleRange(what + ": tube angle range", t.tube); !problem.empty())
      return problem;
    if (spec.kind == CircularNetKind::Torus) return "";
    const SphereInversion& mobius = spec.cyclide.mobius;
    if (std::string problem = checkInversion("cyclide: inversion", mobius); !problem.empty()) return problem;
    if (onPatch(mobius.centre, torusProfile(t), spec))
      return "cyclide: the inversion centre " + vectorString(mobius.centre) + " lies on the torus patch";
    return "";
  }
  case CircularNetKind::Sphere: {
    const SphereParams& s = spec.sphere;
    if (!(s.radius > 0.0) || !std::isfinite(s.radius))
      return "sphere: radius must be positive and finite, got " + number(s.radius) + " m";
    return checkPolarRange("sphere: polar angle range", s.polar);
  }
  }
  return "circular net: unknown kind";
}

/// "" or the reason why the grid counts are unusable.
std::string checkCounts(const std::string& what, std::initializer_list<std::pair<const char*, int>> counts,
                        std::int64_t numVertices) {
  for (const auto& [name, count] : counts)
    if (count < 1) return what + ": " + name + " must be at least 1, got " + std::to_string(count);
  if (numVertices > kMaxVertices)
    return what + ": " + std::to_string(numVertices) + " vertices requested, more than the limit of " +
           std::to_string(kMaxVertices);
  return "";
}

/// "" or the reason why the azimuth settings are unusable.
std::string checkAzimuth(const std::string& what, const ParameterRange& azimuth, bool closed, int cells) {
  if (closed) {
    if (cells < 3) return what + ": a closed ring needs at least 3 faces around, got " + std::to_string(cells);
    if (!std::isfinite(azimuth.begin)) return what + ": azimuth start must be finite";
    return "";
  }
  std::string problem = checkOpenAngleRange(what + ": azimuth range", azimuth);
  if (!problem.empty()) problem += "; for a full turn make a closed ring";
  return problem;
}

/// Applies the inversions in order; returns whether orientation is reversed (odd count).
bool applyInversions(std::vector<Eigen::Vector3d>& points, const std::vector<SphereInversion>& inversions) {
  for (const SphereInversion& inversion : inversions)
    for (Eigen::Vector3d& p : points) p = inversion.apply(p);
  return inversions.size() % 2 == 1;
}

double azimuthAt(const ParameterRange& azimuth, bool closed, int j, int cells) {
  return closed ? azimuth.begin + kTwoPi * j / cells : sample(azimuth, j, cells);
}

} // namespace

std::string toString(CircularNetKind kind) {
  switch (kind) {
  case CircularNetKind::Dome:
    return "dome";
  case CircularNetKind::Hyperboloid:
    return "hyperboloid";
  case CircularNetKind::Torus:
    return "torus";
  case CircularNetKind::Cyclide:
    return "cyclide";
  case CircularNetKind::Sphere:
    return "sphere";
  }
  return "unknown";
}

CircularNetKind circularNetKindFromString(const std::string& name) {
  for (CircularNetKind kind : {CircularNetKind::Dome, CircularNetKind::Hyperboloid, CircularNetKind::Torus,
                               CircularNetKind::Cyclide, CircularNetKind::Sphere})
    if (toString(kind) == name) return kind;
  throw std::invalid_argument("unknown circular net kind '" + name +
                              "' (expected dome, hyperboloid, torus, cyclide or sphere)");
}

std::string CircularNetSpec::validate() const {
  const std::string what = toString(kind);
  const std::int64_t cols = closed ? n : std::int64_t{n} + 1;
  if (std::string problem = checkCounts(what, {{"rows (m)", m}, {"columns (n)", n}}, (std::int64_t{m} + 1) * cols);
      !problem.empty())
    return problem;
  if (std::string problem = checkAzimuth(what, azimuth, closed, n); !problem.empty()) return problem;
  if (std::string problem = checkKindParameters(*this); !problem.empty()) return problem;
  if (inversion) {
    if (std::string problem = checkInversion(what + ": inversion", *inversion); !problem.empty()) return problem;
    // For the cyclide, test the preimage of the centre under the cyclide's own inversion against
    // the torus; the cyclide inversion's centre itself corresponds to infinity, never on the patch.
    Eigen::Vector3d centre = inversion->centre;
    bool atInfinity = false;
    if (kind == CircularNetKind::Cyclide) {
      if (centre == cyclide.mobius.centre)
        atInfinity = true;
      else
        centre = cyclide.mobius.apply(centre);
    }
    if (!atInfinity && onPatch(centre, profileOf(*this), *this))
      return what + ": the inversion centre " + vectorString(inversion->centre) +
             " lies on the surface (its image would be at infinity)";
  }
  return "";
}

PolygonMesh generateCircularNet(const CircularNetSpec& spec) {
  if (const std::string problem = spec.validate(); !problem.empty()) throw std::invalid_argument(problem);
  const Profile profile = profileOf(spec);
  const int rows = spec.m + 1;
  const int cols = spec.closed ? spec.n : spec.n + 1;

  PolygonMesh mesh;
  mesh.vertices.reserve(static_cast<size_t>(rows) * cols);
  for (int i = 0; i < rows; ++i) {
    const Eigen::Vector2d q = profile.point(sample(profile.range, i, spec.m));
    for (int j = 0; j < cols; ++j) {
      const double u = azimuthAt(spec.azimuth, spec.closed, j, spec.n);
      mesh.vertices.emplace_back(q.x() * std::cos(u), q.x() * std::sin(u), q.y());
    }
  }
  std::vector<SphereInversion> inversions;
  if (spec.kind == CircularNetKind::Cyclide) inversions.push_back(spec.cyclide.mobius);
  if (spec.inversion) inversions.push_back(*spec.inversion);
  // An inversion reverses orientation; reversing every face keeps it counter-clockwise around the
  // image of the outward normal.
  const bool reverse = profile.inward != applyInversions(mesh.vertices, inversions);

  mesh.faces.reserve(static_cast<size_t>(spec.m) * spec.n);
  for (int i = 0; i < spec.m; ++i) {
    for (int j = 0; j < spec.n; ++j) {
      const int jNext = (j + 1) % cols; // wraps only for a closed ring (cols == n)
      std::vector<int> face = {i * cols + j, (i + 1) * cols + j, (i + 1) * cols + jNext, i * cols + jNext};
      if (reverse) std::swap(face[1], face[3]);
      mesh.faces.push_back(std::move(face));
    }
  }
  return mesh;
}

std::array<int, 8> HexNet::cell(int i, int j, int k) const {
  const int bottom = reversed ? k + 1 : k;
  const int top = reversed ? k : k + 1;
  return {index(i, j, bottom), index(i + 1, j, bottom), index(i + 1, j + 1, bottom), index(i, j + 1, bottom),
          index(i, j, top),    index(i + 1, j, top),    index(i + 1, j + 1, top),    index(i, j + 1, top)};
}

std::string SphericalBlockSpec::validate() const {
  const std::string what = "spherical block";
  const std::int64_t nj = closed ? cellsJ : std::int64_t{cellsJ} + 1;
  if (std::string problem = checkCounts(what,
                                        {{"cells along the polar angle", cellsI},
                                         {"cells along the azimuth", cellsJ},
                                         {"cells along the radius", cellsK}},
                                        (std::int64_t{cellsI} + 1) * nj * (std::int64_t{cellsK} + 1));
      !problem.empty())
    return problem;
  if (!isFinite(radius) || !(radius.begin > 0.0 && radius.begin < radius.end))
    return what + ": radius range " + metres(radius) + ": need 0 < begin < end";
  if (std::string problem = checkPolarRange(what + ": polar angle range", polar); !problem.empty()) return problem;
  if (std::string problem = checkAzimuth(what, azimuth, closed, cellsJ); !problem.empty()) return problem;
  if (inversion) {
    if (std::string problem = checkInversion(what + ": inversion", *inversion); !problem.empty()) return problem;
    const Eigen::Vector3d& c = inversion->centre;
    const double r = c.norm();
    const double tol = kOnSurfaceTolerance * radius.end;
    const bool inside = r >= radius.begin - tol && r <= radius.end + tol &&
                        angleInRange(std::acos(std::clamp(c.z() / r, -1.0, 1.0)), polar, tol / r) &&
                        (closed || angleInRange(std::atan2(c.y(), c.x()), azimuth, tol / r));
    if (inside)
      return what + ": the inversion centre " + vectorString(c) +
             " lies in the block (part of it would be mapped to infinity)";
  }
  return "";
}

HexNet generateSphericalBlock(const SphericalBlockSpec& spec) {
  if (const std::string problem = spec.validate(); !problem.empty()) throw std::invalid_argument(problem);
  HexNet net;
  net.ni = spec.cellsI + 1;
  net.nj = spec.closed ? spec.cellsJ : spec.cellsJ + 1;
  net.nk = spec.cellsK + 1;
  net.closedJ = spec.closed;
  net.vertices.reserve(static_cast<size_t>(net.ni) * net.nj * net.nk);
  for (int k = 0; k < net.nk; ++k) {
    const double r = sample(spec.radius, k, spec.cellsK);
    for (int j = 0; j < net.nj; ++j) {
      const double phi = azimuthAt(spec.azimuth, spec.closed, j, spec.cellsJ);
      for (int i = 0; i < net.ni; ++i) {
        const double theta = sample(spec.polar, i, spec.cellsI);
        net.vertices.emplace_back(r * std::sin(theta) * std::cos(phi), r * std::sin(theta) * std::sin(phi),
                                  r * std::cos(theta));
      }
    }
  }
  std::vector<SphereInversion> inversions;
  if (spec.inversion) inversions.push_back(*spec.inversion);
  net.reversed = applyInversions(net.vertices, inversions);
  return net;
}

} // namespace dupin
