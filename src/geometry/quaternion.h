#pragma once
/// Minimal quaternion arithmetic for quaternionic Bézier (QB) forms of Dupin cyclide patches and
/// cells. Points of space are pure quaternions (real part 0). Hamilton product.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dupin {

struct Quat {
  double w = 0.0;                              ///< real part
  Eigen::Vector3d v = Eigen::Vector3d::Zero(); ///< vector part

  Quat() = default;
  Quat(double real, const Eigen::Vector3d& vec) : w(real), v(vec) {}
  static Quat pure(const Eigen::Vector3d& x) { return {0.0, x}; }
  static Quat real(double r) { return {r, Eigen::Vector3d::Zero()}; }

  Quat conj() const { return {w, -v}; }
  double norm2() const { return w * w + v.squaredNorm(); }
  Quat inverse() const {
    const double n = norm2();
    return {w / n, -v / n};
  }
  Quat operator+(const Quat& o) const { return {w + o.w, v + o.v}; }
  Quat operator-(const Quat& o) const { return {w - o.w, v - o.v}; }
  Quat operator*(double s) const { return {w * s, v * s}; }
  Quat operator*(const Quat& o) const { return {w * o.w - v.dot(o.v), w * o.v + o.w * v + v.cross(o.v)}; }
  Quat& operator+=(const Quat& o) {
    w += o.w;
    v += o.v;
    return *this;
  }
};

inline Quat operator*(double s, const Quat& q) {
  return q * s;
}

/// Edge ratio of the circle from p to q with unit start tangent T at p: lambda = (d.T) - d x T,
/// d = q - p, normalized to unit length. The linear QB curve with weights (w, lambda * w) is that
/// circle (GEOMETRY.md, "A construction that was checked numerically"); any positive real multiple
/// of lambda gives the same arc.
inline Quat edgeRatio(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& t) {
  const Eigen::Vector3d d = q - p;
  Quat l(d.dot(t), -d.cross(t));
  return l * (1.0 / std::sqrt(l.norm2()));
}

} // namespace dupin
