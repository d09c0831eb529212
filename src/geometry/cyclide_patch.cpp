#include "geometry/cyclide_patch.h"

#include "geometry/bernstein.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <stdexcept>

namespace dupin {

namespace {
// QB corner order 00, 10, 01, 11 -> (i, j) offsets.
constexpr int kCi[4] = {0, 1, 0, 1};
constexpr int kCj[4] = {0, 0, 1, 1};

} // namespace

namespace {
/// The closed-form part of the construction: corners relative to p00, w00, w10, w01, the direction
/// of w11 and its scale t from Re(H_11) = 0 (t a + b = 0), unless the face is umbilic.
struct LinearWeights {
  std::array<Eigen::Vector3d, 4> corners; // 00, 10, 01, 11 relative to p00
  std::array<Quat, 4> w;                  // w11 = w11Direction * t (umbilic: not set)
  Quat w11Direction;
  double t = 0.0;
  bool umbilic = false;
};

LinearWeights linearWeights(const Eigen::Vector3d& p00, const Eigen::Vector3d& p10, const Eigen::Vector3d& p11,
                            const Eigen::Vector3d& p01, const Eigen::Vector3d& t00_10, const Eigen::Vector3d& t00_01,
                            const Eigen::Vector3d& t10_11) {
  LinearWeights L;
  L.corners = {Eigen::Vector3d::Zero(), p10 - p00, p01 - p00, p11 - p00};
  const auto& corners = L.corners;
  const double scale = std::max({corners[1].norm(), corners[2].norm(), corners[3].norm()});
  if (!(scale > 0.0) || !std::isfinite(scale)) throw std::invalid_argument("CyclidePatch: degenerate corners");
  L.w[0] = Quat::real(1.0);
  L.w[1] = edgeRatio(corners[0], corners[1], t00_10);
  L.w[2] = edgeRatio(corners[0], corners[2], t00_01);
  L.w11Direction = edgeRatio(corners[1], corners[3], t10_11) * L.w[1];

  // Re(H_11) = 0 is linear in t: t * a + b = 0 (translation invariant; p00 = 0 here).
  const Quat& w10 = L.w[1];
  const Quat& w01 = L.w[2];
  const Quat p10q = Quat::pure(corners[1]), p01q = Quat::pure(corners[2]), p11q = Quat::pure(corners[3]);
  const double a = (p11q * L.w11Direction).w;
  const double b = (p10q * w10 * w01.conj() + p01q * w01 * w10.conj()).w;
  // |a| is at most |p11| |w11|; a tiny ratio means an umbilic (spherical or planar) face.
  const double aRel = std::abs(a) / corners[3].norm();
  // Near an umbilic face the linear condition is ill-conditioned (t error ~ rounding / |a|), while
  // the orthogonality of the iso-curves at the centre stays well conditioned and holds for the
  // exact patch too; switch early.
  constexpr double kUmbilicThreshold = 1e-3;
  L.umbilic = !(aRel > kUmbilicThreshold);
  L.t = -b / a;
  if (!L.umbilic) L.w[3] = L.w11Direction * L.t;
  return L;
}
} // namespace

CyclidePatch::CyclidePatch(const Eigen::Vector3d& p00, const Eigen::Vector3d& p10, const Eigen::Vector3d& p11,
                           const Eigen::Vector3d& p01, const Eigen::Vector3d& t00_10, const Eigen::Vector3d& t00_01,
                           const Eigen::Vector3d& t10_11)
    : origin_(p00) {
  const LinearWeights L = linearWeights(p00, p10, p11, p01, t00_10, t00_01, t10_11);
  qWeights_ = L.w;
  if (!L.umbilic) {
    buildBernstein(L.corners, L.w11Direction, L.t);
  } else {
    umbilic_ = true;
    auto g = [&](double s) {
      buildBernstein(L.corners, L.w11Direction, std::exp(s));
      return centreOrthogonality();
    };
    const double s0 = (std::isfinite(L.t) && L.t > 0.0) ? std::log(L.t) : 0.0;
    bool bracketed = true;
    const double root = findRootInLogScale(g, s0, &bracketed);
    umbilicRootNotFound_ = !bracketed;
    buildBernstein(L.corners, L.w11Direction, std::exp(root));
  }
}

std::array<Quat, 4> CyclidePatch::weightsOf(const Eigen::Vector3d& p00, const Eigen::Vector3d& p10,
                                            const Eigen::Vector3d& p11, const Eigen::Vector3d& p01,
                                            const Eigen::Vector3d& t00_10, const Eigen::Vector3d& t00_01,
                                            const Eigen::Vector3d& t10_11, bool* umbilic) {
  const LinearWeights L = linearWeights(p00, p10, p11, p01, t00_10, t00_01, t10_11);
  if (umbilic) *umbilic = L.umbilic;
  if (!L.umbilic) return L.w;
  return CyclidePatch(p00, p10, p11, p01, t00_10, t00_01, t10_11).quaternionWeights();
}

double findRootInLogScale(const std::function<double(double)>& g, double s0, bool* bracketed) {
  // Bracket a sign change around s0, then Illinois regula falsi (superlinear, safe).
  if (bracketed) *bracketed = true;
  double lo = s0, hi = s0, glo = g(s0), ghi = glo;
  if (glo == 0.0) return s0;
  bool found = false;
  for (int k = 1; k <= 160 && !found; ++k)
    for (double sign : {1.0, -1.0}) {
      const double s = s0 + sign * k * 0.125;
      const double gs = g(s);
      if (gs * glo <= 0.0) {
        hi = s;
        ghi = gs;
        found = true;
        break;
      }
    }
  if (!found) {
    if (bracketed) *bracketed = false;
    return s0;
  }
  int side = 0;
  for (int it = 0; it < 100; ++it) {
    const double s = (lo * ghi - hi * glo) / (ghi - glo);
    if (!(s > std::min(lo, hi) && s < std::max(lo, hi))) break;
    const double gs = g(s);
    if (gs == 0.0 || std::abs(hi - lo) < 1e-15 * (1 + std::abs(s))) return s;
    if ((gs < 0) == (ghi < 0)) {
      hi = s;
      ghi = gs;
      if (side == -1) glo *= 0.5;
      side = -1;
    } else {
      lo = s;
      glo = gs;
      if (side == 1) ghi *= 0.5;
      side = 1;
    }
  }
  return std::abs(glo) < std::abs(ghi) ? lo : hi;
}

CyclidePatch CyclidePatch::fromQuaternionWeights(const Eigen::Vector3d& p00, const Eigen::Vector3d& p10,
                                                 const Eigen::Vector3d& p11, const Eigen::Vector3d& p01,
                                                 const Quat& w00, const Quat& w10, const Quat& w01, const Quat& w11) {
  CyclidePatch patch;
  patch.origin_ = p00;
  // Right-multiplying every weight by the same quaternion leaves N D^-1 unchanged.
  const Quat inv = w00.inverse();
  patch.qWeights_ = {Quat::real(1.0), w10 * inv, w01 * inv, w11 * inv};
  patch.computeBernstein({Eigen::Vector3d::Zero(), p10 - p00, p01 - p00, p11 - p00});
  return patch;
}

void CyclidePatch::buildBernstein(const std::array<Eigen::Vector3d, 4>& corners, const Quat& w11Direction, double t) {
  qWeights_[3] = w11Direction * t;
  computeBernstein(corners);
}

void CyclidePatch::computeBernstein(const std::array<Eigen::Vector3d, 4>& corners) {
  homogeneous_.fill(Eigen::Vector3d::Zero());
  weights_.fill(0.0);
  std::array<double, 9> realPart{};
  for (int c = 0; c < 4; ++c) {
    const Quat pw = Quat::pure(corners[c]) * qWeights_[c];
    for (int d = 0; d < 4; ++d) {
      const int i = kCi[c] + kCi[d], j = kCj[c] + kCj[d];
      const double factor = (i == 1 ? 0.5 : 1.0) * (j == 1 ? 0.5 : 1.0);
      const Quat wbar = qWeights_[d].conj();
      const Quat h = pw * wbar;
      const int k = index(i, j);
      homogeneous_[k] += factor * h.v;
      realPart[k] += factor * h.w;
      weights_[k] += factor * (qWeights_[c] * wbar).w;
    }
  }
  double err = 0.0, ref = 0.0;
  for (int k = 0; k < 9; ++k) {
    err = std::max(err, std::abs(realPart[k]));
    ref = std::max(ref, homogeneous_[k].norm());
  }
  purityError_ = ref > 0 ? err / ref : 0.0;
}

void CyclidePatch::evaluate(double u, double v, Eigen::Vector3d* p, Eigen::Vector3d* fu, Eigen::Vector3d* fv) const {
  double bu[3], bv[3], du[3], dv[3];
  bernstein2(u, bu);
  bernstein2(v, bv);
  bernstein2Derivative(u, du);
  bernstein2Derivative(v, dv);
  Eigen::Vector3d P = Eigen::Vector3d::Zero(), Pu = P, Pv = P;
  double W = 0, Wu = 0, Wv = 0;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const int k = index(i, j);
      P += bu[i] * bv[j] * homogeneous_[k];
      Pu += du[i] * bv[j] * homogeneous_[k];
      Pv += bu[i] * dv[j] * homogeneous_[k];
      W += bu[i] * bv[j] * weights_[k];
      Wu += du[i] * bv[j] * weights_[k];
      Wv += bu[i] * dv[j] * weights_[k];
    }
  const Eigen::Vector3d f = P / W;
  if (p) *p = origin_ + f;
  if (fu) *fu = (Pu - f * Wu) / W;
  if (fv) *fv = (Pv - f * Wv) / W;
}

Eigen::Vector3d CyclidePatch::point(double u, double v) const {
  Eigen::Vector3d p;
  evaluate(u, v, &p, nullptr, nullptr);
  return p;
}

Eigen::Vector3d CyclidePatch::normal(double u, double v) const {
  Eigen::Vector3d fu, fv;
  evaluate(u, v, nullptr, &fu, &fv);
  return fu.cross(fv).normalized();
}

double CyclidePatch::orthogonalityError(int n) const {
  n = std::max(1, n);
  double worst = 0;
  for (int a = 0; a <= n; ++a)
    for (int b = 0; b <= n; ++b) {
      Eigen::Vector3d fu, fv;
      evaluate(static_cast<double>(a) / n, static_cast<double>(b) / n, nullptr, &fu, &fv);
      const double l = fu.norm() * fv.norm();
      if (l > 0) worst = std::max(worst, std::abs(fu.dot(fv)) / l);
    }
  return worst;
}

double CyclidePatch::centreOrthogonality() const {
  Eigen::Vector3d fu, fv;
  evaluate(0.5, 0.5, nullptr, &fu, &fv);
  return fu.dot(fv) / (fu.norm() * fv.norm());
}

CircularArc CyclidePatch::isoCurveU(double u) const {
  Eigen::Vector3d p0, fv;
  evaluate(u, 0.0, &p0, nullptr, &fv);
  return CircularArc(p0, point(u, 1.0), fv);
}

CircularArc CyclidePatch::isoCurveV(double v) const {
  Eigen::Vector3d p0, fu;
  evaluate(0.0, v, &p0, &fu, nullptr);
  return CircularArc(p0, point(1.0, v), fu);
}

} // namespace dupin
