#include "volume/cyclidic_cell.h"

#include "geometry/bernstein.h"

#include "geometry/reflection.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace dupin {

namespace {
constexpr int kVtkHex2[27] = {0,  8,  1,  11, 24, 9,  3, 10, 2,  16, 22, 17, 20, 26,
                              21, 19, 23, 18, 4,  12, 5, 15, 25, 13, 7,  14, 6};

inline int bit(int c, int k) {
  return (c >> k) & 1;
}

// Gauss-Legendre nodes and weights on [0, 1].
void gaussLegendre(int n, double* x, double* w) {
  for (int i = 0; i < n; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * z * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    x[i] = 0.5 * (1 - z);
    w[i] = 1.0 / ((1 - z * z) * dp * dp);
  }
}
} // namespace

int vtkBezierHexIndex(int i, int j, int k) {
  return kVtkHex2[i + 3 * j + 9 * k];
}

CyclidicCell::CyclidicCell(const std::array<Eigen::Vector3d, 8>& corners, const Eigen::Vector3d& t1,
                           const Eigen::Vector3d& t2, const Eigen::Vector3d& t3)
    : origin_(corners[0]), corners_(corners) {
  const auto& p = corners;
  Frame f0;
  f0.col(0) = t1;
  f0.col(1) = t2;
  f0.col(2) = t3;
  const Frame f100 = transportFrame(p[0], p[1], f0, 0);
  const Frame f010 = transportFrame(p[0], p[2], f0, 1);
  // The three faces through p000 are principal patches; their QB weights are the cell's.
  // (their weights only: the patches' Bernstein forms are not needed here)
  bool umbilic[3];
  const auto bottom = CyclidePatch::weightsOf(p[0], p[1], p[3], p[2], t1, t2, f100.col(1), &umbilic[0]); // s = 0
  const auto front = CyclidePatch::weightsOf(p[0], p[1], p[5], p[4], t1, t3, f100.col(2), &umbilic[1]);  // v = 0
  const auto side = CyclidePatch::weightsOf(p[0], p[2], p[6], p[4], t2, t3, f010.col(2), &umbilic[2]);   // u = 0
  qWeights_[0] = Quat::real(1.0);
  qWeights_[1] = bottom[1];
  qWeights_[2] = bottom[2];
  qWeights_[3] = bottom[3];
  qWeights_[4] = front[2];
  qWeights_[5] = front[3];
  qWeights_[6] = side[3];
  umbilic_ = umbilic[0] || umbilic[1] || umbilic[2];

  // w111 = t * edgeRatio(p110 -> p111, frame at p110) * w110.
  const Frame f110 = transportFrame(p[1], p[3], f100, 1);
  const Quat dir = edgeRatio(p[3], p[7], f110.col(2)) * qWeights_[3];
  // Pure-vector conditions that involve w111: the cell centre H_111 and the far face centres
  // H_211, H_121, H_112. Each is Re(sum over complementary pairs) = a t + b.
  std::array<Quat, 8> rel;
  for (int c = 0; c < 8; ++c) rel[c] = Quat::pure(p[c] - origin_);
  auto pairTerm = [&](int c, int d, const Quat& wc, const Quat& wd) { return (rel[c] * wc * wd.conj()).w; };
  // Each condition fixes t alone when it is well conditioned; use the best-conditioned one.
  double bestA = 0, bestB = 0;
  const int targets[4][3] = {{1, 1, 1}, {2, 1, 1}, {1, 2, 1}, {1, 1, 2}};
  for (const auto& target : targets) {
    double a = 0, b = 0;
    for (int c = 0; c < 8; ++c)
      for (int d = 0; d < 8; ++d) {
        if (bit(c, 0) + bit(d, 0) != target[0] || bit(c, 1) + bit(d, 1) != target[1] ||
            bit(c, 2) + bit(d, 2) != target[2])
          continue;
        if (c == 7 && d == 7) continue;
        if (c == 7)
          a += pairTerm(7, d, dir, qWeights_[d]);
        else if (d == 7)
          a += pairTerm(c, 7, qWeights_[c], dir);
        else
          b += pairTerm(c, d, qWeights_[c], qWeights_[d]);
      }
    if (std::abs(a) > std::abs(bestA)) {
      bestA = a;
      bestB = b;
    }
  }
  const double ref = (p[7] - origin_).norm() * std::sqrt(dir.norm2());
  if (std::abs(bestA) > 1e-3 * ref) {
    qWeights_[7] = dir * (-bestB / bestA);
    computeBernstein();
  } else {
    // Every condition (nearly) degenerates, e.g. cells between spheres and planes: t from the
    // orthogonality of f_u and f_v at the centre, which also holds for the exact cell.
    umbilic_ = true;
    auto g = [&](double ls) {
      qWeights_[7] = dir * std::exp(ls);
      computeBernstein();
      Eigen::Vector3d fu, fv;
      evaluate(0.5, 0.5, 0.5, nullptr, &fu, &fv, nullptr);
      return fu.dot(fv) / (fu.norm() * fv.norm());
    };
    const double s0 = (bestA != 0.0 && -bestB / bestA > 0.0) ? std::log(-bestB / bestA) : 0.0;
    g(findRootInLogScale(g, s0));
  }
}

void CyclidicCell::computeBernstein() {
  homogeneous_.fill(Eigen::Vector3d::Zero());
  weights_.fill(0.0);
  std::array<double, 27> realPart{};
  for (int c = 0; c < 8; ++c) {
    const Quat pw = Quat::pure(corners_[c] - origin_) * qWeights_[c];
    for (int d = 0; d < 8; ++d) {
      const int i = bit(c, 0) + bit(d, 0), j = bit(c, 1) + bit(d, 1), k = bit(c, 2) + bit(d, 2);
      const double factor = (i == 1 ? 0.5 : 1.0) * (j == 1 ? 0.5 : 1.0) * (k == 1 ? 0.5 : 1.0);
      const Quat wbar = qWeights_[d].conj();
      const Quat h = pw * wbar;
      const int idx = index(i, j, k);
      homogeneous_[idx] += factor * h.v;
      realPart[idx] += factor * h.w;
      weights_[idx] += factor * (qWeights_[c] * wbar).w;
    }
  }
  double err = 0, ref = 0;
  for (int k = 0; k < 27; ++k) {
    err = std::max(err, std::abs(realPart[k]));
    ref = std::max(ref, homogeneous_[k].norm());
  }
  purityError_ = ref > 0 ? err / ref : 0.0;
}

void CyclidicCell::evaluate(double u, double v, double s, Eigen::Vector3d* p, Eigen::Vector3d* fu, Eigen::Vector3d* fv,
                            Eigen::Vector3d* fs) const {
  double bu[3], bv[3], bs[3], du[3], dv[3], ds[3];
  bernstein2(u, bu);
  bernstein2(v, bv);
  bernstein2(s, bs);
  bernstein2Derivative(u, du);
  bernstein2Derivative(v, dv);
  bernstein2Derivative(s, ds);
  Eigen::Vector3d P = Eigen::Vector3d::Zero(), Pu = P, Pv = P, Ps = P;
  double W = 0, Wu = 0, Wv = 0, Ws = 0;
  if (!fu && !fv && !fs) { // the point alone (the layer solves evaluate many)
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          const double b = bu[i] * bv[j] * bs[k];
          if (b == 0.0) continue;
          const int idx = index(i, j, k);
          P += b * homogeneous_[idx];
          W += b * weights_[idx];
        }
    if (p) *p = origin_ + P / W;
    return;
  }
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const int idx = index(i, j, k);
        const Eigen::Vector3d& h = homogeneous_[idx];
        const double w = weights_[idx];
        const double b = bu[i] * bv[j] * bs[k], bU = du[i] * bv[j] * bs[k], bV = bu[i] * dv[j] * bs[k],
                     bS = bu[i] * bv[j] * ds[k];
        P += b * h;
        Pu += bU * h;
        Pv += bV * h;
        Ps += bS * h;
        W += b * w;
        Wu += bU * w;
        Wv += bV * w;
        Ws += bS * w;
      }
  const Eigen::Vector3d f = P / W;
  if (p) *p = origin_ + f;
  if (fu) *fu = (Pu - f * Wu) / W;
  if (fv) *fv = (Pv - f * Wv) / W;
  if (fs) *fs = (Ps - f * Ws) / W;
}

Eigen::Vector3d CyclidicCell::point(double u, double v, double s) const {
  Eigen::Vector3d p;
  evaluate(u, v, s, &p, nullptr, nullptr, nullptr);
  return p;
}

CyclidePatch CyclidicCell::face(int f) const {
  // corner indices (p00, p10, p11, p01) of each face in its own parameters
  static constexpr int kFace[6][4] = {{0, 2, 6, 4}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                      {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 5, 7, 6}};
  if (f < 0 || f > 5) throw std::out_of_range("CyclidicCell::face");
  const int* c = kFace[f];
  return CyclidePatch::fromQuaternionWeights(corners_[c[0]], corners_[c[1]], corners_[c[2]], corners_[c[3]],
                                             qWeights_[c[0]], qWeights_[c[1]], qWeights_[c[3]], qWeights_[c[2]]);
}

double CyclidicCell::volume(int order) const {
  order = std::max(1, std::min(order, 8));
  double x[8], w[8];
  gaussLegendre(order, x, w);
  double vol = 0;
  for (int a = 0; a < order; ++a)
    for (int b = 0; b < order; ++b)
      for (int c = 0; c < order; ++c) {
        Eigen::Vector3d fu, fv, fs;
        evaluate(x[a], x[b], x[c], nullptr, &fu, &fv, &fs);
        vol += w[a] * w[b] * w[c] * fu.dot(fv.cross(fs));
      }
  return vol;
}

CyclidicCell::Shape CyclidicCell::shape(int n) const {
  n = std::max(1, n);
  Shape out;
  out.minJacobian = INFINITY;
  out.maxJacobian = -INFINITY;
  out.minThickness = INFINITY;
  out.maxThickness = 0.0;
  for (int a = 0; a <= n; ++a)
    for (int b = 0; b <= n; ++b) {
      const double u = static_cast<double>(a) / n, v = static_cast<double>(b) / n;
      Eigen::Vector3d bottom, top, sBottom, sTop;
      for (int c = 0; c <= n; ++c) {
        const double s = static_cast<double>(c) / n;
        Eigen::Vector3d p, fu, fv, fs;
        evaluate(u, v, s, &p, &fu, &fv, &fs);
        const double det = fu.dot(fv.cross(fs));
        if (det < out.minJacobian) {
          out.minJacobian = det;
          out.worstParameter = Eigen::Vector3d(u, v, s);
        }
        out.maxJacobian = std::max(out.maxJacobian, det);
        const double lu = fu.norm(), lv = fv.norm(), ls = fs.norm();
        if (lu > 0 && lv > 0 && ls > 0)
          out.orthogonalityError = std::max({out.orthogonalityError, std::abs(fu.dot(fv)) / (lu * lv),
                                             std::abs(fu.dot(fs)) / (lu * ls), std::abs(fv.dot(fs)) / (lv * ls)});
        if (c == 0) {
          bottom = p;
          sBottom = fs;
        }
        if (c == n) {
          top = p;
          sTop = fs;
        }
      }
      const Eigen::Vector3d chord = top - bottom;
      const double t = chord.norm();
      if (t < out.minThickness) {
        out.minThickness = t;
        out.thinnestParameter = Eigen::Vector2d(u, v);
      }
      out.maxThickness = std::max(out.maxThickness, t);
      auto angle = [](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
        return std::atan2(x.cross(y).norm(), x.dot(y)) * 180.0 / M_PI;
      };
      if (t > 0)
        out.maxVerticalTurningDeg = std::max({out.maxVerticalTurningDeg, angle(sBottom, chord), angle(sTop, chord)});
    }
  return out;
}

double CyclidicCell::orthogonalityError(int n) const {
  double worst = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        Eigen::Vector3d fu, fv, fs;
        evaluate((a + 0.5) / n, (b + 0.5) / n, (c + 0.5) / n, nullptr, &fu, &fv, &fs);
        fu.normalize();
        fv.normalize();
        fs.normalize();
        worst = std::max({worst, std::abs(fu.dot(fv)), std::abs(fu.dot(fs)), std::abs(fv.dot(fs))});
      }
  return worst;
}

} // namespace dupin
