#include "volume/miquel.h"

#include "geometry/circle.h"

#include <stdexcept>

namespace dupin {

namespace {
Eigen::Vector3d invertUnit(const Eigen::Vector3d& x, const Eigen::Vector3d& c) {
  const Eigen::Vector3d d = x - c;
  const double n2 = d.squaredNorm();
  if (!(n2 > 0.0)) throw std::domain_error("miquelPoint: a vertex coincides with p000");
  return d / n2;
}
} // namespace

Eigen::Vector3d miquelPoint(const Eigen::Vector3d& p000, const Eigen::Vector3d& p100, const Eigen::Vector3d& p010,
                            const Eigen::Vector3d& p001, const Eigen::Vector3d& p110, const Eigen::Vector3d& p101,
                            const Eigen::Vector3d& p011) {
  // Work in coordinates centred at p000, inverted in the unit sphere.
  const Eigen::Vector3d q100 = invertUnit(p100, p000), q010 = invertUnit(p010, p000);
  const Eigen::Vector3d q110 = invertUnit(p110, p000), q101 = invertUnit(p101, p000), q011 = invertUnit(p011, p000);
  (void)p001;
  const auto c1 = circumcircle(q100, q110, q101);
  const auto c2 = circumcircle(q010, q110, q011);
  if (!c1 || !c2) throw std::domain_error("miquelPoint: degenerate face (collinear image points)");
  const Eigen::Vector3d axis = c2->centre - c1->centre;
  const double len2 = axis.squaredNorm();
  if (!(len2 > 0.0)) throw std::domain_error("miquelPoint: the two circles are concentric");
  const Eigen::Vector3d r = q110 - c1->centre;
  const Eigen::Vector3d foot = c1->centre + (r.dot(axis) / len2) * axis;
  const Eigen::Vector3d q111 = 2.0 * foot - q110;
  const double n2 = q111.squaredNorm();
  if (!(n2 > 0.0)) throw std::domain_error("miquelPoint: the eighth vertex is at infinity");
  return p000 + q111 / n2;
}

} // namespace dupin
