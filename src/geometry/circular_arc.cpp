#include "geometry/circular_arc.h"

#include "geometry/reflection.h"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <stdexcept>

namespace dupin {

namespace {
/// sin(x)/x, stable at 0.
double sinc(double x) {
  return std::abs(x) < 1e-4 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& t) {
  const Eigen::Vector3d axis = std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return t.cross(axis).normalized();
}
} // namespace

Eigen::Vector3d RationalQuadratic::evaluate(double t) const {
  const double b0 = (1 - t) * (1 - t), b1 = 2 * t * (1 - t) * w1, b2 = t * t;
  return (b0 * p0 + b1 * p1 + b2 * p2) / (b0 + b1 + b2);
}

CircularArc::CircularArc(const Eigen::Vector3d& start, const Eigen::Vector3d& end, const Eigen::Vector3d& startTangent)
    : start_(start), end_(end) {
  if (!start.allFinite() || !end.allFinite() || !startTangent.allFinite())
    throw std::invalid_argument("CircularArc: non-finite input");
  const Eigen::Vector3d c = end - start;
  chord_ = c.norm();
  if (!(chord_ > 0.0)) throw std::invalid_argument("CircularArc: start and end coincide");
  const double tn = startTangent.norm();
  if (!(tn > 0.0)) throw std::invalid_argument("CircularArc: zero start tangent");
  tangent_ = startTangent / tn;
  const Eigen::Vector3d chat = c / chord_;
  // atan2 of |t x c| and <t, c> is accurate for every angle, unlike acos.
  const Eigen::Vector3d perp = chat - chat.dot(tangent_) * tangent_;
  const double s = perp.norm();
  alpha_ = std::atan2(s, chat.dot(tangent_));
  if (alpha_ > M_PI - 1e-12) throw std::invalid_argument("CircularArc: tangent points away from the end point");
  inward_ = s > 0.0 ? Eigen::Vector3d(perp / s) : Eigen::Vector3d::Zero();
}

Eigen::Vector3d CircularArc::endTangent() const {
  return reflectInBisector(start_, end_, tangent_);
}

double CircularArc::curvature() const {
  return 2.0 * std::sin(alpha_) / chord_;
}

double CircularArc::radius() const {
  const double k = curvature();
  return k > 0.0 ? 1.0 / k : std::numeric_limits<double>::infinity();
}

bool CircularArc::isHalfCircleOrMore() const {
  return alpha_ >= M_PI / 2;
}

Eigen::Vector3d CircularArc::planeNormal() const {
  const Eigen::Vector3d b = tangent_.cross(end_ - start_);
  const double n = b.norm();
  if (n > 1e-14 * chord_) return b / n;
  return anyPerpendicular(tangent_);
}

Eigen::Vector3d CircularArc::centre() const {
  const double k = curvature();
  if (k <= 0.0) return start_ + anyPerpendicular(tangent_) * (1e300);
  return start_ + inward_ / k;
}

Eigen::Vector3d CircularArc::pointAt(double t) const {
  // p(t) = v + r sin(2 a t) T + r (1 - cos(2 a t)) N with r = |c| / (2 sin a), written with sinc
  // so that the straight limit a -> 0 is exact.
  const double a = alpha_;
  const double denom = sinc(a);
  const double along = t * sinc(2 * a * t) / denom;
  const double across = t * std::sin(a * t) * sinc(a * t) / denom;
  return start_ + chord_ * (along * tangent_ + across * inward_);
}

Eigen::Vector3d CircularArc::tangentAt(double t) const {
  const double phi = 2 * alpha_ * t;
  return std::cos(phi) * tangent_ + std::sin(phi) * inward_;
}

double CircularArc::length() const {
  return chord_ / sinc(alpha_);
}

Eigen::Vector3d CircularArc::tangentIntersection() const {
  const double ca = std::cos(alpha_);
  if (!(ca > 1e-12)) throw std::domain_error("CircularArc: no tangent intersection for an arc of 180° or more");
  return start_ + tangent_ * (chord_ / (2.0 * ca));
}

std::vector<RationalQuadratic> CircularArc::toRationalBezier(double maxSweep) const {
  if (!(maxSweep > 0.0 && maxSweep < M_PI))
    throw std::invalid_argument("toRationalBezier: maxSweep must be in (0, pi)");
  const int pieces = std::max(1, static_cast<int>(std::ceil(sweepAngle() / maxSweep - 1e-12)));
  std::vector<RationalQuadratic> out;
  out.reserve(pieces);
  for (int i = 0; i < pieces; ++i) {
    const double t0 = double(i) / pieces, t1 = double(i + 1) / pieces;
    const Eigen::Vector3d a = pointAt(t0), b = pointAt(t1);
    const CircularArc piece(a, b, tangentAt(t0));
    RationalQuadratic q;
    q.p0 = a;
    q.p2 = b;
    q.p1 = piece.tangentIntersection();
    q.w1 = std::cos(piece.chordAngle());
    out.push_back(q);
  }
  return out;
}

} // namespace dupin
