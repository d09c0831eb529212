#include "geometry/reflection.h"

#include <Eigen/LU>
#include <Eigen/SVD>

namespace dupin {

Frame nearestOrthonormal(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

Eigen::Matrix3d bestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d u = svd.matrixU();
  const Eigen::Matrix3d v = svd.matrixV();
  if ((u * v.transpose()).determinant() < 0) u.col(2) = -u.col(2);
  return u * v.transpose();
}

double orthonormalityError(const Frame& f) {
  return (f.transpose() * f - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
}

} // namespace dupin
