#include "surface/analytic_surfaces.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace dupin {

namespace {

constexpr double kPi = 3.14159265358979323846;

void requireResolution(int resolution) {
  if (resolution < 1) throw std::invalid_argument("analytic surface mesh: resolution must be >= 1");
}

/// The unit disk in `rings` rings (see planarDisk()): 2D points and counter-clockwise triangles.
/// Consecutive rings are zipped by angle, which gives near-equilateral triangles.
void unitDisk(int rings, std::vector<Eigen::Vector2d>& points, std::vector<std::vector<int>>& faces) {
  points.assign(1, Eigen::Vector2d::Zero());
  faces.clear();
  int innerStart = 0, innerCount = 1;
  for (int k = 1; k <= rings; ++k) {
    const int outerStart = static_cast<int>(points.size()), outerCount = 6 * k;
    const double radius = static_cast<double>(k) / rings;
    for (int j = 0; j < outerCount; ++j) {
      const double phi = 2 * kPi * j / outerCount;
      points.emplace_back(radius * std::cos(phi), radius * std::sin(phi));
    }
    auto outer = [&](int j) { return outerStart + j % outerCount; };
    auto inner = [&](int i) { return innerStart + i % innerCount; };
    if (k == 1) {
      for (int j = 0; j < outerCount; ++j) faces.push_back({0, outer(j), outer(j + 1)});
    } else {
      // Advance along whichever ring has the smaller next angle (in units of a full turn).
      int i = 0, j = 0;
      while (i < innerCount || j < outerCount) {
        const double nextInner = static_cast<double>(i + 1) / innerCount;
        const double nextOuter = static_cast<double>(j + 1) / outerCount;
        if (j < outerCount && (i == innerCount || nextOuter <= nextInner)) {
          faces.push_back({inner(i), outer(j), outer(j + 1)});
          ++j;
        } else {
          faces.push_back({inner(i), outer(j), inner(i + 1)});
          ++i;
        }
      }
    }
    innerStart = outerStart;
    innerCount = outerCount;
  }
}

/// A geodesic icosahedron on the unit sphere: every icosahedron face split into n² triangles,
/// vertices shared along edges, faces counter-clockwise seen from outside.
PolygonMesh geodesicSphere(int n) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  std::vector<Eigen::Vector3d> corners;
  for (double s1 : {-1.0, 1.0})
    for (double s2 : {-1.0, 1.0}) {
      corners.emplace_back(0, s1, s2 * g);
      corners.emplace_back(s1, s2 * g, 0);
      corners.emplace_back(s2 * g, 0, s1);
    }
  // The 20 faces: triples of corners at mutual distance 2 (the edge length).
  auto adjacent = [&](int i, int j) { return std::abs((corners[i] - corners[j]).squaredNorm() - 4.0) < 1e-9; };
  std::vector<std::array<int, 3>> triangles;
  for (int i = 0; i < 12; ++i)
    for (int j = i + 1; j < 12; ++j)
      for (int k = j + 1; k < 12; ++k)
        if (adjacent(i, j) && adjacent(j, k) && adjacent(i, k)) {
          const Eigen::Vector3d normal = (corners[j] - corners[i]).cross(corners[k] - corners[i]);
          triangles.push_back(normal.dot(corners[i]) > 0 ? std::array<int, 3>{i, j, k} : std::array<int, 3>{i, k, j});
        }

  // A grid point is keyed by its nonzero (corner, weight) pairs, so points on shared edges and
  // corners are created once.
  PolygonMesh mesh;
  std::map<std::vector<std::pair<int, int>>, int> index;
  auto vertex = [&](const std::array<int, 3>& tri, int wi, int wj) {
    const std::array<int, 3> w = {n - wi - wj, wi, wj};
    std::vector<std::pair<int, int>> key;
    for (int c = 0; c < 3; ++c)
      if (w[c] > 0) key.emplace_back(tri[c], w[c]);
    std::sort(key.begin(), key.end());
    const auto [it, inserted] = index.emplace(key, mesh.numVertices());
    if (inserted) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (int c = 0; c < 3; ++c) p += w[c] * corners[tri[c]];
      mesh.vertices.push_back(p.normalized());
    }
    return it->second;
  };
  for (const auto& tri : triangles) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        mesh.faces.push_back({vertex(tri, i, j), vertex(tri, i + 1, j), vertex(tri, i, j + 1)});
        if (i + j + 2 <= n)
          mesh.faces.push_back({vertex(tri, i + 1, j), vertex(tri, i + 1, j + 1), vertex(tri, i, j + 1)});
      }
  }
  return mesh;
}

} // namespace

double AnalyticSurface::implicitValue(const Eigen::Vector3d& p) const {
  Eigen::Vector3d gradient;
  Eigen::Matrix3d hessian;
  return implicit(p, gradient, hessian);
}

Eigen::Vector3d AnalyticSurface::normal(const Eigen::Vector3d& p) const {
  Eigen::Vector3d gradient;
  Eigen::Matrix3d hessian;
  implicit(p, gradient, hessian);
  return gradient.normalized();
}

PrincipalCurvatures AnalyticSurface::curvatures(const Eigen::Vector3d& p) const {
  Eigen::Vector3d gradient;
  Eigen::Matrix3d hessian;
  implicit(p, gradient, hessian);
  const double length = gradient.norm();
  PrincipalCurvatures c;
  c.normal = gradient / length;
  const Eigen::Vector3d e1 = c.normal.unitOrthogonal(), e2 = c.normal.cross(e1);
  // The second fundamental form in the basis (e1, e2) and its eigen-decomposition.
  const double s11 = -e1.dot(hessian * e1) / length, s12 = -e1.dot(hessian * e2) / length;
  const double s22 = -e2.dot(hessian * e2) / length;
  const double mean = 0.5 * (s11 + s22), half = 0.5 * (s11 - s22), radius = std::hypot(half, s12);
  c.k1 = mean + radius;
  c.k2 = mean - radius;
  const double angle = 0.5 * std::atan2(s12, half);
  c.d1 = std::cos(angle) * e1 + std::sin(angle) * e2;
  c.d2 = c.normal.cross(c.d1);
  c.umbilic = c.k1 - c.k2 <= 1e-9 * std::max(std::abs(c.k1), std::abs(c.k2));
  return c;
}

double AnalyticSurface::maxCurvature() const {
  double k = 0;
  for (int i = 0; i <= 100; ++i)
    for (int j = 0; j <= 100; ++j) {
      const PrincipalCurvatures c = curvatures(point(i / 100.0, j / 100.0));
      k = std::max({k, std::abs(c.k1), std::abs(c.k2)});
    }
  return k;
}

// --- EllipsoidCap ---

EllipsoidCap::EllipsoidCap(double a, double b, double c, double capAngle) : a_(a), b_(b), c_(c), capAngle_(capAngle) {
  if (!(a > 0 && b > 0 && c > 0) || !std::isfinite(a * b * c))
    throw std::invalid_argument("ellipsoid: semi-axes must be positive and finite");
  if (!(capAngle > 0 && capAngle <= kPi)) throw std::invalid_argument("ellipsoid: cap angle must be in (0, pi]");
}

Eigen::Vector3d EllipsoidCap::point(double s, double t) const {
  const double theta = s * capAngle_, phi = 2 * kPi * t;
  return {a_ * std::sin(theta) * std::cos(phi), b_ * std::sin(theta) * std::sin(phi), c_ * std::cos(theta)};
}

PolygonMesh EllipsoidCap::mesh(int resolution) const {
  requireResolution(resolution);
  const Eigen::Vector3d scale(a_, b_, c_);
  if (capAngle_ >= kPi) {
    PolygonMesh mesh = geodesicSphere(resolution);
    for (auto& v : mesh.vertices) v = v.cwiseProduct(scale);
    return mesh;
  }
  std::vector<Eigen::Vector2d> disk;
  PolygonMesh mesh;
  unitDisk(resolution, disk, mesh.faces);
  for (const auto& q : disk) {
    const double rho = q.norm(), theta = rho * capAngle_;
    const Eigen::Vector2d direction = rho > 0 ? Eigen::Vector2d(q / rho) : Eigen::Vector2d(1, 0);
    const Eigen::Vector3d unit(std::sin(theta) * direction.x(), std::sin(theta) * direction.y(), std::cos(theta));
    mesh.vertices.push_back(unit.cwiseProduct(scale));
  }
  return mesh;
}

double EllipsoidCap::implicit(const Eigen::Vector3d& p, Eigen::Vector3d& gradient, Eigen::Matrix3d& hessian) const {
  const Eigen::Vector3d inv(1 / (a_ * a_), 1 / (b_ * b_), 1 / (c_ * c_));
  gradient = 2 * p.cwiseProduct(inv);
  hessian = (2 * inv).asDiagonal();
  return p.cwiseProduct(p).dot(inv) - 1;
}

// --- HyperbolicParaboloid ---

HyperbolicParaboloid::HyperbolicParaboloid(double a, double b, double radius) : a_(a), b_(b), radius_(radius) {
  if (!(a > 0 && b > 0 && radius > 0) || !std::isfinite(a * b * radius))
    throw std::invalid_argument("hyperbolic paraboloid: a, b and radius must be positive and finite");
}

Eigen::Vector3d HyperbolicParaboloid::point(double s, double t) const {
  const double x = s * radius_ * std::cos(2 * kPi * t), y = s * radius_ * std::sin(2 * kPi * t);
  return {x, y, 0.5 * (x * x / (a_ * a_) - y * y / (b_ * b_))};
}

PolygonMesh HyperbolicParaboloid::mesh(int resolution) const {
  requireResolution(resolution);
  PolygonMesh mesh = planarDisk(radius_, resolution);
  for (auto& v : mesh.vertices) v.z() = 0.5 * (v.x() * v.x() / (a_ * a_) - v.y() * v.y() / (b_ * b_));
  return mesh;
}

double HyperbolicParaboloid::implicit(const Eigen::Vector3d& p, Eigen::Vector3d& gradient,
                                      Eigen::Matrix3d& hessian) const {
  const double ia = 1 / (a_ * a_), ib = 1 / (b_ * b_);
  gradient = Eigen::Vector3d(-p.x() * ia, p.y() * ib, 1);
  hessian = Eigen::Vector3d(-ia, ib, 0).asDiagonal();
  return p.z() - 0.5 * (p.x() * p.x() * ia - p.y() * p.y() * ib);
}

// --- SurfaceOfRevolution ---

SurfaceOfRevolution::SurfaceOfRevolution(std::function<double(double)> r, std::function<double(double)> dr,
                                         std::function<double(double)> ddr, double zBegin, double zEnd, double sweep)
    : r_(std::move(r)), dr_(std::move(dr)), ddr_(std::move(ddr)), zBegin_(zBegin), zEnd_(zEnd), sweep_(sweep) {
  if (!r_ || !dr_ || !ddr_)
    throw std::invalid_argument("surface of revolution: the profile and its derivatives are required");
  if (!(zBegin < zEnd) || !std::isfinite(zEnd - zBegin))
    throw std::invalid_argument("surface of revolution: need zBegin < zEnd");
  if (!(sweep > 0 && sweep <= 2 * kPi + 1e-12))
    throw std::invalid_argument("surface of revolution: sweep must be in (0, 2 pi]");
  for (double z : {zBegin, 0.5 * (zBegin + zEnd), zEnd})
    if (!(r_(z) > 0)) throw std::invalid_argument("surface of revolution: the radius must be positive");
}

SurfaceOfRevolution SurfaceOfRevolution::cylinder(double radius, double height, double sweep) {
  return SurfaceOfRevolution([radius](double) { return radius; }, [](double) { return 0.0; },
                             [](double) { return 0.0; }, 0.0, height, sweep);
}

SurfaceOfRevolution SurfaceOfRevolution::catenoid(double c, double zBegin, double zEnd, double sweep) {
  return SurfaceOfRevolution([c](double z) { return c * std::cosh(z / c); }, [c](double z) { return std::sinh(z / c); },
                             [c](double z) { return std::cosh(z / c) / c; }, zBegin, zEnd, sweep);
}

Eigen::Vector3d SurfaceOfRevolution::point(double s, double t) const {
  const double z = zBegin_ + s * (zEnd_ - zBegin_), phi = t * sweep_, r = r_(z);
  return {r * std::cos(phi), r * std::sin(phi), z};
}

PolygonMesh SurfaceOfRevolution::mesh(int resolution) const {
  requireResolution(resolution);
  const bool closed = sweep_ >= 2 * kPi - 1e-12;
  double meanRadius = 0;
  for (int i = 0; i <= 10; ++i) meanRadius += r_(zBegin_ + i * (zEnd_ - zBegin_) / 10) / 11;
  const int columns = std::max(3, static_cast<int>(std::lround(resolution * sweep_ * meanRadius / (zEnd_ - zBegin_))));
  const int perRow = closed ? columns : columns + 1;
  PolygonMesh mesh;
  for (int i = 0; i <= resolution; ++i)
    for (int j = 0; j < perRow; ++j)
      mesh.vertices.push_back(point(static_cast<double>(i) / resolution, static_cast<double>(j) / columns));
  auto id = [&](int i, int j) { return i * perRow + j % perRow; };
  // Quads (i, j) are split along alternating diagonals so that vertex neighbourhoods are
  // symmetric; (φ, z) is a positively oriented parameter basis for the outward normal.
  for (int i = 0; i < resolution; ++i)
    for (int j = 0; j < columns; ++j) {
      if ((i + j) % 2 == 0) {
        mesh.faces.push_back({id(i, j), id(i, j + 1), id(i + 1, j + 1)});
        mesh.faces.push_back({id(i, j), id(i + 1, j + 1), id(i + 1, j)});
      } else {
        mesh.faces.push_back({id(i, j), id(i, j + 1), id(i + 1, j)});
        mesh.faces.push_back({id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)});
      }
    }
  return mesh;
}

double SurfaceOfRevolution::implicit(const Eigen::Vector3d& p, Eigen::Vector3d& gradient,
                                     Eigen::Matrix3d& hessian) const {
  // F = ρ − r(z) with ρ the distance from the axis.
  const double rho = std::hypot(p.x(), p.y());
  const Eigen::Vector2d radial(p.x() / rho, p.y() / rho);
  gradient = Eigen::Vector3d(radial.x(), radial.y(), -dr_(p.z()));
  hessian.setZero();
  hessian.topLeftCorner<2, 2>() = (Eigen::Matrix2d::Identity() - radial * radial.transpose()) / rho;
  hessian(2, 2) = -ddr_(p.z());
  return rho - r_(p.z());
}

PolygonMesh planarDisk(double radius, int rings) {
  if (!(radius > 0) || !std::isfinite(radius)) throw std::invalid_argument("planar disk: radius must be positive");
  requireResolution(rings);
  std::vector<Eigen::Vector2d> disk;
  PolygonMesh mesh;
  unitDisk(rings, disk, mesh.faces);
  for (const auto& q : disk) mesh.vertices.emplace_back(radius * q.x(), radius * q.y(), 0.0);
  return mesh;
}

} // namespace dupin
