#pragma once
/// Circular arcs given by two endpoints and a unit start tangent (paper §2.1, "Data structure").
#include <Eigen/Core>

#include <vector>

namespace dupin {

/// One rational quadratic Bézier segment: P0, P1, P2 with weights 1, w, 1.
struct RationalQuadratic {
  Eigen::Vector3d p0, p1, p2;
  double w1 = 1.0;
  /// Point at Bézier parameter t in [0, 1].
  Eigen::Vector3d evaluate(double t) const;
};

/// The circular arc from `start` (v) to `end` (w) whose unit tangent at v is `startTangent` (a_vw).
/// It lies in the plane through v spanned by a_vw and w - v. The straight segment
/// (a_vw parallel to w - v) is the limit case of zero curvature and is handled without NaN.
///
/// Parametrization: t in [0, 1] proportional to arc length. Let c = w - v and alpha the angle
/// between a_vw and c (half the central angle). Then radius = |c| / (2 sin alpha),
/// sweep = 2 alpha, and the arc is longer than a half circle iff alpha > 90°.
class CircularArc {
public:
  /// Throws std::invalid_argument if start == end, the tangent is not finite or zero, or the tangent
  /// points exactly away from `end` (alpha = 180°: no arc exists). The tangent is normalized.
  CircularArc(const Eigen::Vector3d& start, const Eigen::Vector3d& end, const Eigen::Vector3d& startTangent);

  const Eigen::Vector3d& start() const { return start_; }
  const Eigen::Vector3d& end() const { return end_; }
  /// a_vw: unit tangent at the start, pointing along the arc.
  const Eigen::Vector3d& startTangent() const { return tangent_; }
  /// a_wv: unit tangent at the end pointing back along the arc toward the start; equals
  /// rho_vw(a_vw), the reflection in the bisector plane of v and w (paper f_cons).
  Eigen::Vector3d endTangent() const;

  double chordLength() const { return chord_; }
  /// alpha in [0, pi): angle between the start tangent and the chord.
  double chordAngle() const { return alpha_; }
  /// Central angle 2 alpha, in radians.
  double sweepAngle() const { return 2.0 * alpha_; }
  /// 1 / radius = 2 |a_vw x (w - v)| / |w - v|^2; 0 for a straight segment.
  double curvature() const;
  /// Radius; +infinity for a straight segment.
  double radius() const;
  bool isStraight(double tolerance = 1e-14) const { return alpha_ <= tolerance; }
  /// True when the arc is a half circle or longer (alpha >= 90°): legal only as a degenerate case.
  bool isHalfCircleOrMore() const;
  /// Unit vector from the start toward the centre, perpendicular to the start tangent, in the arc's
  /// plane; the zero vector for a straight segment.
  const Eigen::Vector3d& inwardNormal() const { return inward_; }
  /// Curvature vector at the start: inwardNormal() * curvature().
  Eigen::Vector3d curvatureVector() const { return inward_ * curvature(); }
  /// Curvature with the sign of <inwardNormal, n>: positive when the arc bends toward n.
  /// For a unit n perpendicular to the start tangent this is the normal curvature (paper Lemma 3).
  double signedCurvature(const Eigen::Vector3d& n) const { return curvatureVector().dot(n); }
  /// Unit normal of the arc's plane, a_vw x (w - v) normalized; for a straight segment a fixed unit
  /// vector perpendicular to it.
  Eigen::Vector3d planeNormal() const;
  /// Centre of the circle. Requires !isStraight() (returns a far point otherwise, never NaN).
  Eigen::Vector3d centre() const;

  /// Point at arc-length fraction t in [0, 1].
  Eigen::Vector3d pointAt(double t) const;
  /// Unit tangent (direction of motion) at arc-length fraction t.
  Eigen::Vector3d tangentAt(double t) const;
  /// Length of the arc.
  double length() const;

  /// Intersection of the two end tangent lines (the paper's auxiliary point s_vw, the Bézier
  /// middle control point). Requires alpha < 90°.
  Eigen::Vector3d tangentIntersection() const;
  /// Rational quadratic Bézier segments (weights 1, cos(alpha_i), 1) representing the arc exactly;
  /// the arc is split into equal pieces so that no piece sweeps more than `maxSweep` radians
  /// (default 120°; must be < 180°). A straight segment gives one segment with w1 = 1.
  std::vector<RationalQuadratic> toRationalBezier(double maxSweep = 2.0943951023931953) const;

private:
  Eigen::Vector3d start_, end_, tangent_, inward_;
  double chord_ = 0.0, alpha_ = 0.0;
};

} // namespace dupin
