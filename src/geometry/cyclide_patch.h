#pragma once
/// Principal patches of Dupin cyclides in exact rational biquadratic Bézier form (paper §4,
/// proof of Prop. 8), constructed in closed form from the bilinear quaternionic Bézier (QB) form.
#include "geometry/circular_arc.h"
#include "geometry/quaternion.h"

#include <Eigen/Core>

#include <array>
#include <functional>

namespace dupin {

/// A root of g(s) near s0 (bracketed by stepping outward from s0 up to |s - s0| = 20, refined by
/// Illinois regula falsi to rounding); s0 itself if no sign change is found, and then `bracketed`
/// (optional) is set to false. Used for the scale t = exp(s) of QB weights.
double findRootInLogScale(const std::function<double(double)>& g, double s0, bool* bracketed = nullptr);

/// A principal Dupin-cyclide patch f: [0,1]^2 -> R^3 over a circular quad with corners
/// f(0,0) = p00, f(1,0) = p10, f(1,1) = p11, f(0,1) = p01. u runs along the edge p00 -> p10,
/// v along p00 -> p01. The four boundary curves are circular arcs and both families of
/// iso-curves are circles meeting at right angles (curvature lines).
///
/// Representation: rational biquadratic Bézier with homogeneous control points H_ij = W_ij X_ij
/// and weights W_ij, i, j in {0, 1, 2} (i along u). Weights may be negative or zero (then X_ij is
/// at infinity); the homogeneous form is evaluated, so this never divides by zero inside the patch.
class CyclidePatch {
public:
  /// Builds the patch from the corners of a circular quad and three unit tangents of the
  /// cyclidic structure: t00_10 = a_{p00 p10}, t00_01 = a_{p00 p01}, t10_11 = a_{p10 p11}. The
  /// tangents at the other corners follow from circularity. Closed form: QB weights
  /// w00 = 1, w10 = edgeRatio(p00, p10, t00_10), w01 = edgeRatio(p00, p01, t00_01),
  /// w11 = t * edgeRatio(p10, p11, t10_11) * w10 with the real scale t from Re(H_11) = 0 (linear
  /// in t). When that condition degenerates (the face lies on a sphere or plane), t is the root of
  /// the orthogonality of the iso-curves at the centre (GEOMETRY.md, "Degenerate case").
  CyclidePatch(const Eigen::Vector3d& p00, const Eigen::Vector3d& p10, const Eigen::Vector3d& p11,
               const Eigen::Vector3d& p01, const Eigen::Vector3d& t00_10, const Eigen::Vector3d& t00_01,
               const Eigen::Vector3d& t10_11);

  /// The patch of a bilinear QB map with corners p00..p11 and quaternion weights w00..w11 (as they
  /// occur on the faces of a cyclidic cell). The weights are normalized so that w00 = 1.
  static CyclidePatch fromQuaternionWeights(const Eigen::Vector3d& p00, const Eigen::Vector3d& p10,
                                            const Eigen::Vector3d& p11, const Eigen::Vector3d& p01, const Quat& w00,
                                            const Quat& w10, const Quat& w01, const Quat& w11);

  /// The QB weights w00, w10, w01, w11 of the patch the constructor builds from the same data,
  /// without its Bernstein form where it is not needed (a cell needs only the weights of its faces;
  /// the umbilic fallback builds the patch). `umbilic` (optional) = usedUmbilicFallback().
  static std::array<Quat, 4> weightsOf(const Eigen::Vector3d& p00, const Eigen::Vector3d& p10,
                                       const Eigen::Vector3d& p11, const Eigen::Vector3d& p01,
                                       const Eigen::Vector3d& t00_10, const Eigen::Vector3d& t00_01,
                                       const Eigen::Vector3d& t10_11, bool* umbilic = nullptr);

  /// Point f(u, v).
  Eigen::Vector3d point(double u, double v) const;
  /// Point and first partial derivatives.
  void evaluate(double u, double v, Eigen::Vector3d* p, Eigen::Vector3d* fu, Eigen::Vector3d* fv) const;
  /// Unit normal fu x fv / |fu x fv|; at p00 it equals t00_10 x t00_01.
  Eigen::Vector3d normal(double u, double v) const;

  /// Iso-curve u = const (v runs 0..1) as a circular arc, and v = const (u runs 0..1).
  CircularArc isoCurveU(double u) const;
  CircularArc isoCurveV(double v) const;

  /// Cartesian control point X_ij = H_ij / W_ij (infinite when W_ij = 0) and weight W_ij.
  Eigen::Vector3d controlPoint(int i, int j) const {
    return origin_ + homogeneous_[index(i, j)] / weights_[index(i, j)];
  }
  double weight(int i, int j) const { return weights_[index(i, j)]; }
  /// Homogeneous control point H_ij = W_ij X_ij.
  Eigen::Vector3d homogeneousPoint(int i, int j) const {
    return weights_[index(i, j)] * origin_ + homogeneous_[index(i, j)];
  }

  /// The QB weights w00, w10, w01, w11 (w00 = 1).
  const std::array<Quat, 4>& quaternionWeights() const { return qWeights_; }
  /// True when the face was umbilic (sphere/plane) and t came from the orthogonality condition.
  bool usedUmbilicFallback() const { return umbilic_; }
  /// True when the umbilic fallback found no sign change of its orthogonality condition and kept its
  /// start scale: the patch may then not be orthogonal (see orthogonalityError()).
  bool umbilicRootNotFound() const { return umbilicRootNotFound_; }
  /// Largest |cos| of the angle between f_u and f_v over the (n+1) x (n+1) parameter grid: 0 for a
  /// principal patch (its iso-curves are curvature lines), whatever the weights' purity says.
  double orthogonalityError(int n = 4) const;
  /// max |Re H_ij| / (scale): how far the QB map is from being a pure vector (should be ~1e-16).
  double purityError() const { return purityError_; }

private:
  CyclidePatch() = default;
  static int index(int i, int j) { return i + 3 * j; }
  void computeBernstein(const std::array<Eigen::Vector3d, 4>& corners);
  void buildBernstein(const std::array<Eigen::Vector3d, 4>& corners, const Quat& w11Direction, double t);
  double centreOrthogonality() const;

  Eigen::Vector3d origin_;                     // p00; control data are stored relative to it
  std::array<Quat, 4> qWeights_;               // QB order 00, 10, 01, 11
  std::array<Eigen::Vector3d, 9> homogeneous_; // relative to origin_
  std::array<double, 9> weights_{};
  double purityError_ = 0.0;
  bool umbilic_ = false;
  bool umbilicRootNotFound_ = false;
};

} // namespace dupin
