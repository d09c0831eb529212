#pragma once
/// Reflections in bisector planes and orthonormal frames (paper §2.1 f_cons, §4 symmetric edges).
#include <Eigen/Core>

namespace dupin {

/// rho_vw(x) = x - 2 <d, x> d with d = (v - w) / |v - w|: reflection of a direction x in the
/// bisector plane of v and w. Requires v != w.
inline Eigen::Vector3d reflectInBisector(const Eigen::Vector3d& v, const Eigen::Vector3d& w, const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = v - w;
  return x - (2.0 * d.dot(x) / d.squaredNorm()) * d;
}

/// An orthonormal frame stored as the columns of a 3x3 matrix: (e1, e2, n). In a quad CAS e1 and
/// e2 are edge tangents and n the node normal; in 3D structures n is the layer normal.
using Frame = Eigen::Matrix3d;

/// Reflects all three frame vectors in the bisector plane of v and w.
inline Frame reflectFrame(const Eigen::Vector3d& v, const Eigen::Vector3d& w, const Frame& f) {
  const Eigen::Vector3d d = v - w;
  const double s = 2.0 / d.squaredNorm();
  // (I - s d d^T) F
  return f - (s * d) * (d.transpose() * f);
}

/// Frame transport along the edge v -> w of a cyclidic structure: reflect in the bisector plane,
/// then negate column `axis` (the edge's own direction) so that at w it points away from v along
/// the continuing flow line (smooth join a_wx = -a_wv). GEOMETRY.md, "Frame propagation".
inline Frame transportFrame(const Eigen::Vector3d& v, const Eigen::Vector3d& w, const Frame& f, int axis) {
  Frame g = reflectFrame(v, w, f);
  g.col(axis) = -g.col(axis);
  return g;
}

/// Largest column-wise distance between two frames.
inline double frameDistance(const Frame& a, const Frame& b) {
  return (a - b).colwise().norm().maxCoeff();
}

/// Closest orthonormal frame (polar factor through SVD); keeps the handedness of `m` when det(m) != 0.
Frame nearestOrthonormal(const Eigen::Matrix3d& m);

/// Rotation in SO(3) maximizing trace(R^T m) (Kabsch / orthogonal Procrustes with the sign fix).
Eigen::Matrix3d bestRotation(const Eigen::Matrix3d& m);

/// Deviation from orthonormality: max |F^T F - I| entry.
double orthonormalityError(const Frame& f);

} // namespace dupin
