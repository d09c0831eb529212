#include "volume/layer_solver.h"

#include "geometry/circle.h"
#include "mesh/polygon_mesh.h"
#include "volume/cyclidic_cell.h"
#include "volume/miquel.h"

#include <ceres/ceres.h>
#include <ceres/jet.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>

namespace dupin {

namespace {
template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;

/// The point at angle s on the circle through a, b, q, measured from b toward q (counter-clockwise
/// about (b - a) x (q - a)); s = 0 gives b.
template <class T>
V3<T> pointOnCircle(const V3<T>& a, const V3<T>& b, const V3<T>& q, const T& s) {
  const V3<T> c = circumcentreT<T>(a, b, q);
  const V3<T> rb = b - c;
  const T radius = rb.norm();
  const V3<T> nu = (b - a).cross(q - a).normalized();
  const V3<T> u = rb / radius;
  const V3<T> w = nu.cross(u);
  using std::cos;
  using std::sin;
  return c + radius * (cos(s) * u + sin(s) * w);
}

double angleOnCircle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& q,
                     const Eigen::Vector3d& x) {
  const Eigen::Vector3d c = circumcentreT<double>(a, b, q);
  const Eigen::Vector3d u = (b - c).normalized();
  const Eigen::Vector3d nu = (b - a).cross(q - a).normalized();
  const Eigen::Vector3d w = nu.cross(u);
  return std::atan2((x - c).dot(w), (x - c).dot(u));
}

/// Layer and its Jacobian with respect to the Cauchy parameters, built row by row (j = 0..n).
///
/// Vertex (i, j) depends on q(0,0), s_1..s_i and t_1..t_j only, so its 3 x P Jacobian block is
/// nonzero in the columns [0, 3 + i) and [3 + m, 3 + m + j) ("active"); the propagation touches
/// only those. A vertex needs the blocks of (i, j-1) and (i-1, j), so two rows of blocks are kept
/// (two (m+1) x 3 x P buffers, about 1 MB at m = n = 100) instead of all of them; each block is
/// handed to the caller as soon as it is complete.
class CauchyLayer {
public:
  CauchyLayer(const std::vector<Eigen::Vector3d>& base, const GridLayout& grid)
      : base_(base), grid_(grid), numParams_(3 + grid.m + grid.n) {}
  int numParams() const { return numParams_; }

  /// Builds the layer into q. If `sink` is given, it is called once per grid vertex, in the order
  /// of rows j and, within a row, i, as sink(i, j, block): `block` = d q(i,j) / d params, row-major
  /// 3 x P, zero outside the active columns; it stays valid until the next row is complete.
  bool build(const double* params, std::vector<Eigen::Vector3d>& q,
             const std::function<void(int, int, const double*)>& sink = {}) const {
    const int m = grid_.m, n = grid_.n, P = numParams_;
    const bool wantJ = static_cast<bool>(sink);
    q.assign(base_.size(), Eigen::Vector3d::Zero());
    // Two rows of blocks; entries outside a vertex's active columns are never written, so they
    // stay zero (active ranges only grow with i and j, and slot i always holds a vertex of column i).
    std::vector<double> rows;
    if (wantJ) rows.assign(static_cast<size_t>(2) * (m + 1) * 3 * P, 0.0);
    auto J = [&](int i, int j) { return rows.data() + static_cast<size_t>((j & 1) * (m + 1) + i) * 3 * P; };
    auto P_ = [&](int i, int j) -> const Eigen::Vector3d& { return base_[grid_.vertex(i, j)]; };
    auto Q = [&](int i, int j) -> Eigen::Vector3d& { return q[grid_.vertex(i, j)]; };
    // The first row (along i) and the first column (along j): a circle parameter each.
    auto circleStep = [&](int i, int j, int pi, int pj, int pIndex) {
      if (!wantJ) { // values only, in plain doubles (the Jets' values up to rounding)
        Q(i, j) = pointOnCircle<double>(P_(pi, pj), P_(i, j), Q(pi, pj), params[pIndex]);
        return Q(i, j).allFinite();
      }
      using Jet = ceres::Jet<double, 4>;
      V3<Jet> prev;
      for (int r = 0; r < 3; ++r) prev[r] = Jet(Q(pi, pj)[r], r);
      const Jet s(params[pIndex], 3);
      const V3<Jet> x = pointOnCircle<Jet>(P_(pi, pj).cast<Jet>(), P_(i, j).cast<Jet>(), prev, s);
      for (int r = 0; r < 3; ++r) {
        Q(i, j)[r] = x[r].a;
        if (!std::isfinite(x[r].a)) return false;
      }
      double* out = J(i, j);
      const double* in = J(pi, pj);
      // active columns of the predecessor: [0, 3 + pi) and [3 + m, 3 + m + pj)
      const int sEnd = 3 + pi, tBegin = 3 + m, tEnd = 3 + m + pj;
      for (int r = 0; r < 3; ++r) {
        double* o = out + r * P;
        for (int p = 0; p < sEnd; ++p) o[p] = 0.0;
        for (int p = tBegin; p < tEnd; ++p) o[p] = 0.0;
        for (int c = 0; c < 3; ++c) {
          const double d = x[r].v[c];
          const double* ic = in + c * P;
          for (int p = 0; p < sEnd; ++p) o[p] += d * ic[p];
          for (int p = tBegin; p < tEnd; ++p) o[p] += d * ic[p];
        }
        o[pIndex] = x[r].v[3];
      }
      return true;
    };
    using Jet6 = ceres::Jet<double, 6>;
    for (int j = 0; j <= n; ++j) {
      for (int i = 0; i <= m; ++i) {
        if (i == 0 && j == 0) {
          Q(0, 0) = P_(0, 0) + Eigen::Vector3d(params[0], params[1], params[2]);
          if (wantJ)
            for (int r = 0; r < 3; ++r) J(0, 0)[r * P + r] = 1.0;
        } else if (j == 0) {
          if (!circleStep(i, 0, i - 1, 0, 3 + i - 1)) return false;
        } else if (i == 0) {
          if (!circleStep(0, j, 0, j - 1, 3 + m + j - 1)) return false;
        } else if (!wantJ) {
          Q(i, j) =
              miquelPointT<double>(P_(i - 1, j - 1), P_(i, j - 1), P_(i - 1, j), P_(i, j), Q(i, j - 1), Q(i - 1, j));
          if (!Q(i, j).allFinite()) return false;
        } else {
          // Miquel closure: q(i,j) from q(i,j-1) and q(i-1,j) over the base cube
          V3<Jet6> q101, q011;
          for (int r = 0; r < 3; ++r) {
            q101[r] = Jet6(Q(i, j - 1)[r], r);
            q011[r] = Jet6(Q(i - 1, j)[r], 3 + r);
          }
          const V3<Jet6> x = miquelPointT<Jet6>(P_(i - 1, j - 1).cast<Jet6>(), P_(i, j - 1).cast<Jet6>(),
                                                P_(i - 1, j).cast<Jet6>(), P_(i, j).cast<Jet6>(), q101, q011);
          for (int r = 0; r < 3; ++r) {
            Q(i, j)[r] = x[r].a;
            if (!std::isfinite(x[r].a)) return false;
          }
          if (wantJ) {
            double* out = J(i, j);
            const double* a = J(i, j - 1);
            const double* b = J(i - 1, j);
            // active columns of the result: [0, 3 + i) and [3 + m, 3 + m + j); the inputs are zero
            // in the parts of these that are not active for them
            const int sEnd = 3 + i, tBegin = 3 + m, tEnd = 3 + m + j;
            for (int r = 0; r < 3; ++r) {
              double* o = out + r * P;
              for (int p = 0; p < sEnd; ++p) o[p] = 0.0;
              for (int p = tBegin; p < tEnd; ++p) o[p] = 0.0;
              for (int c = 0; c < 3; ++c) {
                const double da = x[r].v[c], db = x[r].v[3 + c];
                const double* ia = a + c * P;
                const double* ib = b + c * P;
                for (int p = 0; p < sEnd; ++p) o[p] += da * ia[p] + db * ib[p];
                for (int p = tBegin; p < tEnd; ++p) o[p] += da * ia[p] + db * ib[p];
              }
            }
          }
        }
        if (wantJ) sink(i, j, J(i, j));
      }
    }
    return true;
  }

private:
  const std::vector<Eigen::Vector3d>& base_;
  const GridLayout& grid_;
  int numParams_;
};

/// The interior wishes of a layer grouped by cell, and their derivatives with respect to the 12
/// coordinates of the cell's top corners by forward differences of the exact cell (the cell is
/// built from the corners in closed form; steps of 1e-7 of the thickness give derivatives to about
/// 1e-7 relative, plenty for a Gauss-Newton step: the residuals themselves are exact).
class InteriorTerms {
public:
  InteriorTerms(const std::vector<Eigen::Vector3d>& base, const ThicknessTarget& wish, double scale)
      : base_(base), wish_(wish), scale_(scale), wishes_(wish.cells.size()), uv_(wish.cells.size()) {
    for (size_t w = 0; w < wish.interior.size(); ++w) {
      const InteriorWish& iw = wish.interior[w];
      if (iw.cell < 0 || iw.cell >= static_cast<int>(wish.cells.size()))
        throw std::invalid_argument("ThicknessTarget: interior wish names a cell that is not listed");
      wishes_[iw.cell].push_back(static_cast<int>(w));
      uv_[iw.cell].emplace_back(iw.u, iw.v);
    }
  }
  int numResiduals() const { return static_cast<int>(wish_.interior.size()); }
  int numCells() const { return static_cast<int>(wish_.cells.size()); }
  const LayerCell& cell(int c) const { return wish_.cells[c]; }
  const std::vector<int>& wishes(int c) const { return wishes_[c]; }

  /// Residuals of the wishes of cell c into r[w] (w = index of the wish in ThicknessTarget::interior);
  /// with `d`, also their derivatives: row i (the i-th wish of the cell), column 3 k + a = d r / d
  /// top corner k, coordinate a. False if the cell cannot be built.
  bool evaluate(int c, const std::vector<Eigen::Vector3d>& q, double* r, std::vector<double>* d) const {
    const std::vector<int>& ws = wishes_[c];
    if (ws.empty()) return true;
    const LayerCell& lc = wish_.cells[c];
    std::array<Eigen::Vector3d, 4> top;
    for (int k = 0; k < 4; ++k) top[k] = q[lc.corners[k]];
    const std::vector<double> t = cellThicknessAt(lc, base_, top, uv_[c]);
    if (t.empty()) return false;
    std::vector<bool> active(ws.size());
    for (size_t i = 0; i < ws.size(); ++i) {
      const double res = wish_.interior[ws[i]].residual(t[i]);
      r[ws[i]] = res / scale_;
      active[i] = res != 0.0;
    }
    if (!d) return true;
    d->assign(ws.size() * 12, 0.0);
    if (std::none_of(active.begin(), active.end(), [](bool a) { return a; })) return true; // bounds met
    const double h = 1e-7 * std::max((top[0] - base_[lc.corners[0]]).norm(), 1e-9 * scale_);
    for (int k = 0; k < 4; ++k)
      for (int a = 0; a < 3; ++a) {
        std::array<Eigen::Vector3d, 4> plus = top;
        plus[k][a] += h;
        const std::vector<double> tp = cellThicknessAt(lc, base_, plus, uv_[c]);
        if (tp.empty()) return false;
        for (size_t i = 0; i < ws.size(); ++i)
          if (active[i]) (*d)[i * 12 + 3 * k + a] = (tp[i] - t[i]) / (h * scale_);
      }
    return true;
  }

private:
  const std::vector<Eigen::Vector3d>& base_;
  const ThicknessTarget& wish_;
  double scale_;
  std::vector<std::vector<int>> wishes_;                   ///< per cell: indices into wish_.interior
  std::vector<std::vector<std::pair<double, double>>> uv_; ///< per cell: their parameters
};

/// Ceres cost: one residual per vertex with a wish, all depending on the Cauchy parameters; with a
/// positive `slide` weight, two per vertex for the part of the chord q_v - p_v across the offset
/// direction n_v (its components along a tangent basis of n_v) (issue 13: a layer that meets the
/// wish at the vertices by sliding them sideways bends its vertical arcs, and its cells fold or
/// pinch between the vertices); and one per interior wish (InteriorTerms), so that the fit sees the
/// thickness inside the cells. Residual order: vertices, slide terms, interior wishes.
class ThicknessCost : public ceres::CostFunction {
public:
  ThicknessCost(const CauchyLayer& layer, const std::vector<Eigen::Vector3d>& base, const GridLayout& grid,
                const ThicknessTarget& wish, double scale, const std::vector<Eigen::Vector3d>& normals, double slide)
      : layer_(layer), base_(base), grid_(grid), wish_(wish), scale_(scale), normals_(normals), slide_(slide),
        interior_(base, wish, scale) {
    const int nodes = (grid.m + 1) * (grid.n + 1);
    interiorOffset_ = slide > 0 ? 3 * nodes : nodes;
    set_num_residuals(interiorOffset_ + interior_.numResiduals());
    if (slide > 0) {
      tangents_.resize(normals.size());
      for (size_t v = 0; v < normals.size(); ++v) {
        const Eigen::Vector3d& n = normals[v];
        const Eigen::Vector3d a = std::abs(n.x()) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
        const Eigen::Vector3d t1 = (a - a.dot(n) * n).normalized();
        tangents_[v] << t1.transpose(), n.cross(t1).transpose();
      }
    }
    // Where each grid vertex sits, and the cells whose last corner (in the construction's order:
    // rows j, then i) it is: their Jacobian rows are complete when that vertex is.
    position_.assign(base.size(), {-1, -1});
    for (int j = 0; j <= grid.n; ++j)
      for (int i = 0; i <= grid.m; ++i) position_[grid.vertex(i, j)] = {i, j};
    completes_.resize(base.size());
    for (int c = 0; c < interior_.numCells(); ++c) {
      if (interior_.wishes(c).empty()) continue;
      int last = -1, jMin = grid.n + 1;
      for (int v : interior_.cell(c).corners) {
        if (v < 0 || v >= static_cast<int>(base.size()) || position_[v].first < 0)
          throw std::invalid_argument("ThicknessCost: a cell corner is not a grid vertex");
        const auto [i, j] = position_[v];
        jMin = std::min(jMin, j);
        if (last < 0 || j > position_[last].second || (j == position_[last].second && i > position_[last].first))
          last = v;
      }
      if (position_[last].second - jMin > 1) throw std::invalid_argument("ThicknessCost: a cell is not a grid cell");
      completes_[last].push_back(c);
    }
    mutable_parameter_block_sizes()->push_back(layer.numParams());
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    std::vector<Eigen::Vector3d> q;
    const int P = layer_.numParams();
    const int m = grid_.m;
    const int nodes = (m + 1) * (grid_.n + 1);
    auto residual = [&](int i, int j, Eigen::Vector3d* g) {
      const int node = i + (m + 1) * j;
      const int v = grid_.vertex(i, j);
      const Eigen::Vector3d d = q[v] - base_[v];
      const double t = d.norm();
      const double r = wish_.residual(v, t);
      residuals[node] = r / scale_;
      if (g) *g = (r == 0.0 || t == 0.0) ? Eigen::Vector3d::Zero() : Eigen::Vector3d(d / (t * scale_));
      if (slide_ > 0) {
        // The tangential components of d, weighted: linear in q_v.
        const Eigen::Vector2d across = tangents_[v] * d * (slide_ / scale_);
        for (int c = 0; c < 2; ++c) residuals[nodes + 2 * node + c] = across[c];
      }
    };
    double* interiorResiduals = residuals + interiorOffset_;
    if (!(jacobians && jacobians[0])) {
      if (!layer_.build(parameters[0], q)) return false;
      for (int j = 0; j <= grid_.n; ++j)
        for (int i = 0; i <= m; ++i) residual(i, j, nullptr);
      for (int c = 0; c < interior_.numCells(); ++c)
        if (!interior_.evaluate(c, q, interiorResiduals, nullptr)) return false;
      return true;
    }
    // The positions of a vertex are final when its Jacobian block is handed over. The blocks of
    // the current and the previous row are kept for the cells that a vertex completes.
    std::vector<double> blocks;
    if (interior_.numResiduals() > 0) blocks.assign(static_cast<size_t>(2) * (m + 1) * 3 * P, 0.0);
    auto block = [&](int v) {
      const auto [i, j] = position_[v];
      return blocks.data() + static_cast<size_t>((j & 1) * (m + 1) + i) * 3 * P;
    };
    bool ok = true;
    std::vector<double> d;
    const bool built = layer_.build(parameters[0], q, [&](int i, int j, const double* jq) {
      Eigen::Vector3d g;
      residual(i, j, &g);
      const int node = i + (m + 1) * j;
      double* row = jacobians[0] + static_cast<size_t>(node) * P;
      for (int p = 0; p < P; ++p) row[p] = g[0] * jq[p] + g[1] * jq[P + p] + g[2] * jq[2 * P + p];
      if (slide_ > 0) {
        const Eigen::Matrix<double, 2, 3> proj = tangents_[grid_.vertex(i, j)] * (slide_ / scale_);
        for (int c = 0; c < 2; ++c) {
          double* r = jacobians[0] + static_cast<size_t>(nodes + 2 * node + c) * P;
          for (int p = 0; p < P; ++p) r[p] = proj(c, 0) * jq[p] + proj(c, 1) * jq[P + p] + proj(c, 2) * jq[2 * P + p];
        }
      }
      if (blocks.empty()) return;
      const int v = grid_.vertex(i, j);
      std::copy(jq, jq + 3 * P, block(v));
      for (int c : completes_[v]) {
        if (!interior_.evaluate(c, q, interiorResiduals, &d)) {
          ok = false;
          continue;
        }
        const std::vector<int>& ws = interior_.wishes(c);
        for (size_t w = 0; w < ws.size(); ++w) {
          double* r = jacobians[0] + static_cast<size_t>(interiorOffset_ + ws[w]) * P;
          std::fill(r, r + P, 0.0);
          for (int k = 0; k < 4; ++k) {
            const double* jc = block(interior_.cell(c).corners[k]);
            for (int a = 0; a < 3; ++a) {
              const double f = d[w * 12 + 3 * k + a];
              if (f == 0.0) continue;
              const double* ja = jc + a * P;
              for (int p = 0; p < P; ++p) r[p] += f * ja[p];
            }
          }
        }
      }
    });
    return built && ok; // every cell with wishes is completed by one of its corners (constructor)
  }

private:
  const CauchyLayer& layer_;
  const std::vector<Eigen::Vector3d>& base_;
  const GridLayout& grid_;
  const ThicknessTarget& wish_;
  double scale_;
  const std::vector<Eigen::Vector3d>& normals_;
  double slide_;
  InteriorTerms interior_;
  int interiorOffset_ = 0;
  std::vector<Eigen::Matrix<double, 2, 3>> tangents_; ///< rows: a tangent basis of n_v
  std::vector<std::pair<int, int>> position_;         ///< per vertex: its (i, j) in the grid
  std::vector<std::vector<int>> completes_;           ///< per vertex: the cells it is the last corner of
};

class ProgressCallback : public ceres::IterationCallback {
public:
  ProgressCallback(const LogFn& log, double scale)
      : log_(log), scale_(scale), start_(std::chrono::steady_clock::now()) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed > 1.0 || announced_) {
      announced_ = true;
      std::ostringstream line;
      line.precision(3);
      line << "layer solve: iteration " << s.iteration << ", rms thickness error "
           << std::sqrt(2 * s.cost / std::max(1, count_)) * scale_ << ", step " << s.step_norm << ", " << elapsed
           << " s";
      logMessage(log_, LogLevel::Info, line.str());
    }
    return ceres::SOLVER_CONTINUE;
  }
  int count_ = 1;

private:
  const LogFn& log_;
  double scale_;
  std::chrono::steady_clock::time_point start_;
  bool announced_ = false;
};
} // namespace

double InteriorWish::residual(double t) const {
  double r = 0.0;
  if (std::isfinite(target)) r = t - target;
  if (std::isfinite(lower) && t < lower) r = t - lower;
  if (std::isfinite(upper) && t > upper) r = t - upper;
  return r;
}

std::vector<double> cellThicknessAt(const LayerCell& cell, const std::vector<Eigen::Vector3d>& base,
                                    const std::array<Eigen::Vector3d, 4>& top,
                                    const std::vector<std::pair<double, double>>& uv) {
  std::array<Eigen::Vector3d, 8> corners;
  for (int k = 0; k < 4; ++k) {
    corners[k] = base[cell.corners[k]];
    corners[k + 4] = top[k];
  }
  const CyclidicCell c(corners, cell.t1, cell.t2, cell.t3);
  std::vector<double> t;
  t.reserve(uv.size());
  for (const auto& [u, v] : uv) {
    const double d = (c.point(u, v, 1.0) - c.point(u, v, 0.0)).norm();
    if (!std::isfinite(d)) return {};
    t.push_back(d);
  }
  return t;
}

double maxInteriorThicknessError(const std::vector<Eigen::Vector3d>& base, const std::vector<Eigen::Vector3d>& layer,
                                 const ThicknessTarget& wish) {
  if (wish.interior.empty()) return 0.0;
  const InteriorTerms terms(base, wish, 1.0);
  std::vector<double> r(wish.interior.size(), 0.0);
  for (int c = 0; c < terms.numCells(); ++c)
    if (!terms.evaluate(c, layer, r.data(), nullptr)) return INFINITY;
  double worst = 0;
  for (double x : r) worst = std::max(worst, std::abs(x));
  return worst;
}

double ThicknessTarget::residual(int v, double t) const {
  double r = 0.0;
  if (!target.empty() && std::isfinite(target[v])) r = t - target[v];
  if (!lower.empty() && std::isfinite(lower[v]) && t < lower[v]) r = t - lower[v];
  if (!upper.empty() && std::isfinite(upper[v]) && t > upper[v]) r = t - upper[v];
  return r;
}

std::vector<Eigen::Vector3d> buildCauchyLayer(const std::vector<Eigen::Vector3d>& base, const GridLayout& grid,
                                              const std::vector<double>& params) {
  const CauchyLayer layer(base, grid);
  if (static_cast<int>(params.size()) != layer.numParams())
    throw std::invalid_argument("buildCauchyLayer: expected 3 + m + n parameters");
  std::vector<Eigen::Vector3d> q;
  if (!layer.build(params.data(), q)) throw std::domain_error("buildCauchyLayer: degenerate construction");
  return q;
}

std::vector<double> cauchyParameters(const std::vector<Eigen::Vector3d>& base, const GridLayout& grid,
                                     const std::vector<Eigen::Vector3d>& layer) {
  std::vector<double> x(3 + grid.m + grid.n);
  const Eigen::Vector3d d = layer[grid.vertex(0, 0)] - base[grid.vertex(0, 0)];
  x[0] = d.x();
  x[1] = d.y();
  x[2] = d.z();
  for (int i = 1; i <= grid.m; ++i)
    x[2 + i] = angleOnCircle(base[grid.vertex(i - 1, 0)], base[grid.vertex(i, 0)], layer[grid.vertex(i - 1, 0)],
                             layer[grid.vertex(i, 0)]);
  for (int j = 1; j <= grid.n; ++j)
    x[2 + grid.m + j] = angleOnCircle(base[grid.vertex(0, j - 1)], base[grid.vertex(0, j)],
                                      layer[grid.vertex(0, j - 1)], layer[grid.vertex(0, j)]);
  return x;
}

double layerCircularity(const std::vector<Eigen::Vector3d>& base, const std::vector<Eigen::Vector3d>& layer,
                        const std::vector<std::vector<int>>& faces, const std::vector<std::pair<int, int>>& edges) {
  std::vector<Eigen::Vector3d> all = base;
  all.insert(all.end(), layer.begin(), layer.end());
  const double diag = boundingBoxDiagonal(all);
  double worst = 0;
  for (const auto& f : faces)
    if (f.size() == 4)
      worst = std::max(worst, concyclicityResidual(layer[f[0]], layer[f[1]], layer[f[2]], layer[f[3]]));
  for (const auto& [v, w] : edges) worst = std::max(worst, concyclicityResidual(base[v], base[w], layer[w], layer[v]));
  return diag > 0 ? worst / diag : worst;
}

LayerSolveResult solveGridLayer(const std::vector<Eigen::Vector3d>& base, const GridLayout& grid,
                                const std::vector<Eigen::Vector3d>& initial, const ThicknessTarget& wish,
                                const LayerSolveOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  LayerSolveResult result;
  result.method = "grid Cauchy data (3+m+n parameters) with Miquel closure";
  const CauchyLayer layer(base, grid);
  result.numParameters = layer.numParams();
  std::vector<double> x = cauchyParameters(base, grid, initial);
  const double scale = boundingBoxDiagonal(base);
  // The offset directions n_v: `initial` is a constant-distance offset v + d n_v of the base.
  std::vector<Eigen::Vector3d> normals(base.size(), Eigen::Vector3d::Zero());
  for (size_t v = 0; v < base.size(); ++v) {
    const Eigen::Vector3d d = initial[v] - base[v];
    if (d.norm() > 0) normals[v] = d.normalized();
  }
  ProgressCallback progress(options.log, scale);
  progress.count_ = (grid.m + 1) * (grid.n + 1) + static_cast<int>(wish.interior.size());
  // First with the slide term, which picks the layer that stacks along the offset directions among
  // those meeting the wish; then without it from there, so that a wish that one layer of the family
  // meets exactly (a known circular net) is met exactly. The second result is kept only if its
  // vertical chords do not turn much further from the offset directions (else the thickness fit
  // alone slid the layer sideways again, and its cells would pinch or fold between the vertices).
  auto maxTurningDeg = [&](const std::vector<double>& params) {
    const std::vector<Eigen::Vector3d> q = buildCauchyLayer(base, grid, params);
    double worst = 0;
    for (size_t v = 0; v < base.size(); ++v) {
      const Eigen::Vector3d d = q[v] - base[v];
      worst = std::max(worst, std::atan2(d.cross(normals[v]).norm(), d.dot(normals[v])) * 180.0 / M_PI);
    }
    return worst;
  };
  std::vector<double> weights = {options.slideWeight};
  if (options.slideWeight > 0) weights.push_back(0.0);
  result.iterations = 0;
  std::vector<double> stacked;
  double stackedTurning = 0, stackedCost = 0;
  for (size_t stage = 0; stage < weights.size(); ++stage) {
    ceres::Problem::Options problemOptions;
    problemOptions.cost_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problemOptions);
    problem.AddResidualBlock(new ThicknessCost(layer, base, grid, wish, scale, normals, weights[stage]), nullptr,
                             x.data());
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = options.maxIterations;
    // The layer is exact for any parameters; the tolerances only decide when the thickness fit
    // has stopped improving (relative cost change below 1e-6 per iteration).
    so.function_tolerance = 1e-6;
    so.gradient_tolerance = 1e-16;
    so.parameter_tolerance = 1e-12;
    so.num_threads = 1;
    if (options.progress && options.log) {
      so.callbacks.push_back(&progress);
      so.update_state_every_iteration = false;
    }
    // The second stage stops as soon as it slides (it would be thrown away).
    struct SlideWatch : ceres::IterationCallback {
      std::function<bool()> slid;
      ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
        return slid() ? ceres::SOLVER_ABORT : ceres::SOLVER_CONTINUE;
      }
    } watch;
    const double turningLimit = std::max(2.0 * stackedTurning, stackedTurning + 1.0);
    watch.slid = [&] { return maxTurningDeg(x) > turningLimit; };
    if (stage > 0) {
      so.callbacks.push_back(&watch);
      so.update_state_every_iteration = true;
    }
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    result.iterations += static_cast<int>(summary.iterations.size());
    if (stage == 0) result.initialCost = summary.initial_cost;
    result.finalCost = summary.final_cost;
    result.converged = summary.termination_type == ceres::CONVERGENCE;
    result.message = summary.message;
    if (weights.size() > 1 && stage == 0) {
      stacked = x;
      stackedTurning = maxTurningDeg(x);
      stackedCost = summary.final_cost;
    } else if (stage > 0 && maxTurningDeg(x) > turningLimit) {
      x = stacked;
      result.finalCost = stackedCost;
      result.message = "kept the layer that stacks along the offset directions (the thickness fit alone slid it)";
    }
  }
  result.layer = buildCauchyLayer(base, grid, x);
  double sum = 0;
  int count = 0;
  for (int v = 0; v < static_cast<int>(base.size()); ++v) {
    const double r = std::abs(wish.residual(v, (result.layer[v] - base[v]).norm()));
    result.maxThicknessError = std::max(result.maxThicknessError, r);
    sum += r * r;
    ++count;
  }
  result.rmsThicknessError = count ? std::sqrt(sum / count) : 0.0;
  result.maxInteriorThicknessError = maxInteriorThicknessError(base, result.layer, wish);
  std::vector<std::vector<int>> faces;
  std::vector<std::pair<int, int>> edges;
  for (int j = 0; j <= grid.n; ++j)
    for (int i = 0; i <= grid.m; ++i) {
      if (i < grid.m) edges.emplace_back(grid.vertex(i, j), grid.vertex(i + 1, j));
      if (j < grid.n) edges.emplace_back(grid.vertex(i, j), grid.vertex(i, j + 1));
      if (i < grid.m && j < grid.n)
        faces.push_back({grid.vertex(i, j), grid.vertex(i + 1, j), grid.vertex(i + 1, j + 1), grid.vertex(i, j + 1)});
    }
  result.maxCircularity = layerCircularity(base, result.layer, faces, edges);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

} // namespace dupin
