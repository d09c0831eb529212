#pragma once
/// Small circular quad meshes for CAS tests.
#include "mesh/circular_nets.h"
#include "mesh/polygon_mesh.h"

#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace dupin::test {

/// Every generator kind, with and without a Möbius transformation.
inline std::vector<CircularNetSpec> oracleSpecs() {
  std::vector<CircularNetSpec> specs;
  for (auto kind : {CircularNetKind::Dome, CircularNetKind::Hyperboloid, CircularNetKind::Torus,
                    CircularNetKind::Cyclide, CircularNetKind::Sphere}) {
    CircularNetSpec s;
    s.kind = kind;
    s.m = 6;
    s.n = 9;
    specs.push_back(s);
    s.inversion = SphereInversion{Eigen::Vector3d(13.0, -21.0, 17.0), 25.0};
    specs.push_back(s);
  }
  CircularNetSpec ring;
  ring.kind = CircularNetKind::Hyperboloid;
  ring.closed = true;
  ring.m = 5;
  ring.n = 12;
  specs.push_back(ring);
  ring.n = 11; // odd number of columns
  specs.push_back(ring);
  return specs;
}

/// A non-degenerate exact m x n circular grid (quarter turns in azimuth and tube angle, so that no
/// face of a coarse grid degenerates to collinear points).
inline PolygonMesh quarterGrid(CircularNetKind kind, int m, int n) {
  CircularNetSpec spec;
  spec.kind = kind;
  spec.m = m;
  spec.n = n;
  spec.azimuth = ParameterRange::degrees(0, 90);
  spec.torus.tube = ParameterRange::degrees(0, 90);
  return generateCircularNet(spec);
}

/// A closed ring of m x n faces on a hyperboloid.
inline PolygonMesh hyperboloidRing(int m, int n) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Hyperboloid;
  spec.closed = true;
  spec.m = m;
  spec.n = n;
  return generateCircularNet(spec);
}

/// A regular k-gon split into k kites around its centre (k = 3: a valence-3 interior vertex,
/// k = 5: valence 5). Each kite has right angles at the edge midpoints, so it is a circular quad.
inline PolygonMesh kiteFan(int k, double radius = 2.0) {
  PolygonMesh m;
  m.vertices.push_back(Eigen::Vector3d::Zero());
  for (int i = 0; i < k; ++i) {
    const double a = 2 * M_PI * i / k, b = 2 * M_PI * (i + 1) / k;
    const Eigen::Vector3d ca(radius * std::cos(a), radius * std::sin(a), 0);
    const Eigen::Vector3d cb(radius * std::cos(b), radius * std::sin(b), 0);
    m.vertices.push_back(ca);              // corner i: index 1 + 2i
    m.vertices.push_back(0.5 * (ca + cb)); // midpoint i: index 2 + 2i
  }
  for (int i = 0; i < k; ++i) {
    const int corner = 1 + 2 * i, mid = 2 + 2 * i, prevMid = 2 + 2 * ((i + k - 1) % k);
    m.faces.push_back({0, prevMid, corner, mid});
  }
  return m;
}

} // namespace dupin::test
