#pragma once
/// Distance from a point to an analytic surface (test oracle, independent of the triangle meshes).
#include "surface/analytic_surfaces.h"

#include <Eigen/Core>

namespace dupin::test {

/// Newton steps along the exact normal onto the zero set of the surface's implicit function: an
/// upper bound of the distance, tight for points near the surface.
inline double distanceToSurface(const AnalyticSurface& surface, const Eigen::Vector3d& x) {
  Eigen::Vector3d p = x;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d n = surface.normal(p);
    const double step = 1e-6;
    const double slope = (surface.implicitValue(p + step * n) - surface.implicitValue(p - step * n)) / (2 * step);
    p -= surface.implicitValue(p) / slope * n;
  }
  return (p - x).norm();
}

} // namespace dupin::test
