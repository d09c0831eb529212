#include "volume/miquel.h"

namespace dupin {

Eigen::Vector3d miquelPoint(const Eigen::Vector3d& p000, const Eigen::Vector3d& p100, const Eigen::Vector3d& p010,
                            const Eigen::Vector3d& p001, const Eigen::Vector3d& p110, const Eigen::Vector3d& p101,
                            const Eigen::Vector3d& p011) {
  (void)p001;
  for (const Eigen::Vector3d* p : {&p100, &p010, &p110, &p101, &p011})
    if ((*p - p000).squaredNorm() == 0.0) throw std::domain_error("miquelPoint: a vertex coincides with p000");
  const Eigen::Vector3d x = miquelPointT<double>(p000, p100, p010, p110, p101, p011);
  if (!x.allFinite()) throw std::domain_error("miquelPoint: degenerate configuration");
  return x;
}

} // namespace dupin
