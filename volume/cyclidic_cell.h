#pragma once
/// Cyclidic cells: hexahedra bounded by six principal Dupin-cyclide patches meeting at right
/// angles (paper §5, Figure 21), in exact rational triquadratic Bézier form.
#include "geometry/cyclide_patch.h"
#include "geometry/quaternion.h"

#include <Eigen/Core>

#include <array>

namespace dupin {

/// VTK_BEZIER_HEXAHEDRON (degree 2) point index of control point (i, j, k), i, j, k in {0, 1, 2}:
/// the table of vtkHigherOrderHexahedron::PointIndexFromIJK for order (2, 2, 2).
int vtkBezierHexIndex(int i, int j, int k);

/// A cyclidic cell f: [0,1]^3 -> R^3, the trilinear quaternionic Bézier map f = N D^-1 with
/// N = sum B_c(u,v,s) p_c w_c, D = sum B_c w_c over the 8 corners c = (c1, c2, c3) in {0,1}^3
/// (GEOMETRY.md, "A construction that was checked numerically"). u runs from p000 to p100,
/// v to p010, s to p001. All three families of coordinate surfaces are Dupin cyclides meeting at
/// right angles (triply orthogonal); every coordinate line is a circle.
///
/// Real form: rational triquadratic Bézier with homogeneous control points H_ijk and weights W_ijk.
class CyclidicCell {
public:
  /// Corner index of (c1, c2, c3): c1 + 2 c2 + 4 c3.
  static int corner(int c1, int c2, int c3) { return c1 + 2 * c2 + 4 * c3; }

  /// Builds the cell over the 8 corners of a 3D circular cube (every face circular) from the
  /// frame at p000: unit tangents t1 (toward p100), t2 (toward p010), t3 (toward p001), mutually
  /// orthogonal. Closed form: w000 = 1; w100, w010, w001 edge ratios; the face corners w110, w101,
  /// w011 as the QB weights of the three face patches through p000 (CyclidePatch); w111 from the
  /// edge ratio p110 -> p111 with the frame carried to p110, scaled so that the QB map is a pure
  /// vector: the cell centre and the three far face centres each give a linear condition on the
  /// scale; the best-conditioned one is used (the orthogonality of the coordinate lines at the
  /// centre when all four degenerate, e.g. cells between spheres and planes).
  CyclidicCell(const std::array<Eigen::Vector3d, 8>& corners, const Eigen::Vector3d& t1, const Eigen::Vector3d& t2,
               const Eigen::Vector3d& t3);

  Eigen::Vector3d point(double u, double v, double s) const;
  /// Point and the three partial derivatives.
  void evaluate(double u, double v, double s, Eigen::Vector3d* p, Eigen::Vector3d* fu, Eigen::Vector3d* fv,
                Eigen::Vector3d* fs) const;

  /// Face patch: face 0: u = 0, 1: u = 1, 2: v = 0, 3: v = 1, 4: s = 0, 5: s = 1. Parameters of
  /// the patch: (v, s) for u-faces, (u, s) for v-faces, (u, v) for s-faces.
  CyclidePatch face(int f) const;

  /// Control point X_ijk = H_ijk / W_ijk and weight W_ijk, i, j, k in {0, 1, 2}.
  Eigen::Vector3d controlPoint(int i, int j, int k) const {
    return origin_ + homogeneous_[index(i, j, k)] / weights_[index(i, j, k)];
  }
  double weight(int i, int j, int k) const { return weights_[index(i, j, k)]; }
  const std::array<Quat, 8>& quaternionWeights() const { return qWeights_; }
  const Eigen::Vector3d& cornerPoint(int c) const { return corners_[c]; }
  /// Relative size of the real part of the QB form (exactness check, ~1e-16).
  double purityError() const { return purityError_; }
  bool usedUmbilicFallback() const { return umbilic_; }

  /// Volume by Gauss-Legendre quadrature of det(f_u, f_v, f_s) with `order`^3 points (order <= 8).
  double volume(int order = 6) const;
  /// Largest |cos| of the angles between f_u, f_v, f_s over an n^3 grid of interior sample points.
  double orthogonalityError(int samplesPerAxis = 3) const;

  /// What the cell looks like inside, measured on the grid of parameters (i/n, j/n, k/n),
  /// i, j, k = 0 .. n: faces, edges and corners included (issue 13: a cell can fold or pinch
  /// between its corners while its corners and its volume look fine).
  struct Shape {
    double minJacobian = 0.0, maxJacobian = 0.0;   ///< det(f_u, f_v, f_s), mesh units^3
    Eigen::Vector3d worstParameter{0.0, 0.0, 0.0}; ///< (u, v, s) of the smallest Jacobian
    double orthogonalityError = 0.0;               ///< max |cos| between f_u, f_v, f_s
    /// Chord |f(u, v, 1) - f(u, v, 0)| of the vertical coordinate lines over the (n+1)^2 grid of
    /// (u, v): the thickness of the cell across it (at the corners: the vertical edges' chords).
    double minThickness = 0.0, maxThickness = 0.0;
    Eigen::Vector2d thinnestParameter{0.0, 0.0}; ///< (u, v) of the smallest thickness
    /// Largest angle (degrees) between a vertical coordinate line's end tangent f_s and its chord:
    /// half the angle the arc turns through (0 for a straight vertical line).
    double maxVerticalTurningDeg = 0.0;
  };
  /// The measures above on the (n+1)^3 grid (n >= 1).
  Shape shape(int n = 4) const;

private:
  static int index(int i, int j, int k) { return i + 3 * j + 9 * k; }
  void computeBernstein();

  Eigen::Vector3d origin_;
  std::array<Eigen::Vector3d, 8> corners_; // absolute
  std::array<Quat, 8> qWeights_;
  std::array<Eigen::Vector3d, 27> homogeneous_; // relative to origin_
  std::array<double, 27> weights_{};
  double purityError_ = 0.0;
  bool umbilic_ = false;
};

} // namespace dupin
