#include "volume/layer_solver.h"

#include "mesh/mesh_topology.h"
#include "mesh/polygon_mesh.h"

#include <ceres/ceres.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

namespace dupin {

namespace {
template <class T>
using V3 = Eigen::Matrix<T, 3, 1>;

/// Two residuals that vanish iff a, b, c, d are concyclic (near non-degenerate quads), scaled by a
/// reference length L so that they are unit-free.
template <class T>
void quadResiduals(const V3<T>& a, const V3<T>& b, const V3<T>& c, const V3<T>& d, double L, T* r) {
  const V3<T> u = b - a, v = c - a, w = d - a;
  r[0] = u.cross(v).dot(w) / T(L * L * L);
  const V3<T> n = u.cross(v);
  const V3<T> o = a + (u.squaredNorm() * v - v.squaredNorm() * u).cross(n) / (T(2) * n.squaredNorm());
  r[1] = ((d - o).squaredNorm() - (a - o).squaredNorm()) / T(L * L);
}

/// Vertical quad (p_v, p_w, q_w, q_v): base points fixed.
struct VerticalQuad {
  Eigen::Vector3d pv, pw;
  double L;
  const double* weight;
  template <class T>
  bool operator()(const T* qw, const T* qv, T* r) const {
    const V3<T> a = pv.cast<T>(), b = pw.cast<T>();
    const V3<T> c(qw[0], qw[1], qw[2]), d(qv[0], qv[1], qv[2]);
    quadResiduals<T>(a, b, c, d, L, r);
    r[0] *= T(*weight);
    r[1] *= T(*weight);
    return true;
  }
};

struct TopQuad {
  double L;
  const double* weight;
  template <class T>
  bool operator()(const T* a, const T* b, const T* c, const T* d, T* r) const {
    quadResiduals<T>(V3<T>(a[0], a[1], a[2]), V3<T>(b[0], b[1], b[2]), V3<T>(c[0], c[1], c[2]), V3<T>(d[0], d[1], d[2]),
                     L, r);
    r[0] *= T(*weight);
    r[1] *= T(*weight);
    return true;
  }
};

/// Thickness wish at one vertex (hinge for bounds), scaled by L.
class ThicknessResidual : public ceres::SizedCostFunction<1, 3> {
public:
  ThicknessResidual(const ThicknessTarget& wish, int v, const Eigen::Vector3d& p, double L)
      : wish_(wish), v_(v), p_(p), L_(L) {}
  bool Evaluate(double const* const* x, double* r, double** jac) const override {
    const Eigen::Vector3d d = Eigen::Vector3d(x[0][0], x[0][1], x[0][2]) - p_;
    const double t = d.norm();
    const double res = wish_.residual(v_, t);
    r[0] = res / L_;
    if (jac && jac[0]) {
      const Eigen::Vector3d g = (res != 0.0 && t > 0) ? Eigen::Vector3d(d / (t * L_)) : Eigen::Vector3d::Zero();
      jac[0][0] = g.x();
      jac[0][1] = g.y();
      jac[0][2] = g.z();
    }
    return true;
  }

private:
  const ThicknessTarget& wish_;
  int v_;
  Eigen::Vector3d p_;
  double L_;
};

/// The wishes inside one cell (ThicknessTarget::interior) as functions of its four top corners,
/// differentiated by Ceres' forward differences (the cell is exact for any corners).
struct CellInterior {
  const std::vector<Eigen::Vector3d>* base;
  const ThicknessTarget* wish;
  int cell;
  std::vector<int> wishes; ///< indices into wish->interior
  std::vector<std::pair<double, double>> uv;
  double L;
  bool operator()(const double* a, const double* b, const double* c, const double* d, double* r) const {
    const std::array<Eigen::Vector3d, 4> top = {Eigen::Vector3d(a), Eigen::Vector3d(b), Eigen::Vector3d(c),
                                                Eigen::Vector3d(d)};
    const std::vector<double> t = cellThicknessAt(wish->cells[cell], *base, top, uv);
    if (t.empty()) return false;
    for (size_t i = 0; i < wishes.size(); ++i) r[i] = wish->interior[wishes[i]].residual(t[i]) / L;
    return true;
  }
};

double maxAbs(const std::vector<double>& r) {
  double m = 0;
  for (double x : r) m = std::max(m, std::abs(x));
  return m;
}
} // namespace

LayerSolveResult solveConstrainedLayer(const std::vector<Eigen::Vector3d>& base,
                                       const std::vector<std::vector<int>>& faces,
                                       const std::vector<std::pair<int, int>>& edges,
                                       const std::vector<Eigen::Vector3d>& initial, const ThicknessTarget& wish,
                                       const ConstrainedLayerOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  LayerSolveResult result;
  result.method = "constrained Gauss-Newton over all vertices (penalty rounds + projection)";
  const int n = static_cast<int>(base.size());
  result.numParameters = 3 * n;
  double L = 0;
  for (const auto& [v, w] : edges) L += (base[v] - base[w]).norm();
  L = edges.empty() ? 1.0 : L / edges.size();
  std::vector<double> x(3 * n);
  for (int v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) x[3 * v + k] = initial[v][k];

  double weight = 1.0;
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  std::vector<ceres::ResidualBlockId> constraintIds, thicknessIds;
  for (const auto& [v, w] : edges) {
    auto* cost = new ceres::AutoDiffCostFunction<VerticalQuad, 2, 3, 3>(new VerticalQuad{base[v], base[w], L, &weight});
    constraintIds.push_back(problem.AddResidualBlock(cost, nullptr, &x[3 * w], &x[3 * v]));
  }
  for (const auto& f : faces) {
    if (f.size() != 4) continue;
    auto* cost = new ceres::AutoDiffCostFunction<TopQuad, 2, 3, 3, 3, 3>(new TopQuad{L, &weight});
    constraintIds.push_back(
        problem.AddResidualBlock(cost, nullptr, &x[3 * f[0]], &x[3 * f[1]], &x[3 * f[2]], &x[3 * f[3]]));
  }
  for (int v = 0; v < n; ++v)
    thicknessIds.push_back(problem.AddResidualBlock(new ThicknessResidual(wish, v, base[v], L), nullptr, &x[3 * v]));
  {
    std::vector<CellInterior> cells(wish.cells.size());
    for (size_t w = 0; w < wish.interior.size(); ++w) {
      const InteriorWish& iw = wish.interior[w];
      if (iw.cell < 0 || iw.cell >= static_cast<int>(wish.cells.size()))
        throw std::invalid_argument("ThicknessTarget: interior wish names a cell that is not listed");
      cells[iw.cell].wishes.push_back(static_cast<int>(w));
      cells[iw.cell].uv.emplace_back(iw.u, iw.v);
    }
    for (size_t c = 0; c < cells.size(); ++c) {
      if (cells[c].wishes.empty()) continue;
      CellInterior* f = new CellInterior(cells[c]);
      f->base = &base;
      f->wish = &wish;
      f->cell = static_cast<int>(c);
      f->L = L;
      const auto& k = wish.cells[c].corners;
      auto* cost = new ceres::NumericDiffCostFunction<CellInterior, ceres::FORWARD, ceres::DYNAMIC, 3, 3, 3, 3>(
          f, ceres::TAKE_OWNERSHIP, static_cast<int>(f->wishes.size()));
      thicknessIds.push_back(
          problem.AddResidualBlock(cost, nullptr, &x[3 * k[0]], &x[3 * k[1]], &x[3 * k[2]], &x[3 * k[3]]));
    }
  }

  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  // One thread: Ceres sums cost and gradient per thread, so with more threads the rounding (and,
  // with the interior wishes' many small blocks, the vertices at 1e-8) depended on --threads.
  so.num_threads = 1;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-20;
  so.parameter_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;

  auto evaluate = [&](const std::vector<ceres::ResidualBlockId>& ids) {
    ceres::Problem::EvaluateOptions eo;
    eo.residual_blocks = ids;
    eo.apply_loss_function = false;
    std::vector<double> r;
    problem.Evaluate(eo, nullptr, &r, nullptr, nullptr);
    return r;
  };
  auto log = [&](const std::string& s) { logMessage(options.log, LogLevel::Info, s); };
  ceres::Solver::Summary summary;
  for (int round = 0; round < options.rounds; ++round) {
    so.max_num_iterations = options.iterationsPerRound;
    ceres::Solve(so, &problem, &summary);
    result.iterations += static_cast<int>(summary.iterations.size());
    if (round == 0) result.initialCost = summary.initial_cost;
    const double c = maxAbs(evaluate(constraintIds)) / weight;
    std::ostringstream line;
    line.precision(3);
    line << "layer solve: round " << round + 1 << "/" << options.rounds << ", circularity weight " << weight
         << ", max constraint residual " << c << ", cost " << summary.final_cost;
    log(line.str());
    if (c < 1e-13) break; // already circular: more weight would only slow the thickness fit
    weight *= 10.0;
  }
  // Projection: the constraints alone (thickness terms removed), from the current point.
  for (auto id : thicknessIds) problem.RemoveResidualBlock(id);
  weight = 1.0;
  so.max_num_iterations = options.polishIterations;
  so.function_tolerance = 1e-30;
  so.parameter_tolerance = 1e-16;
  ceres::Solve(so, &problem, &summary);
  result.iterations += static_cast<int>(summary.iterations.size());
  result.finalCost = summary.final_cost;
  result.message = summary.message;

  result.layer.resize(n);
  for (int v = 0; v < n; ++v) result.layer[v] = Eigen::Vector3d(x[3 * v], x[3 * v + 1], x[3 * v + 2]);
  double sum = 0;
  for (int v = 0; v < n; ++v) {
    const double r = std::abs(wish.residual(v, (result.layer[v] - base[v]).norm()));
    result.maxThicknessError = std::max(result.maxThicknessError, r);
    sum += r * r;
  }
  result.rmsThicknessError = n ? std::sqrt(sum / n) : 0.0;
  result.maxInteriorThicknessError = maxInteriorThicknessError(base, result.layer, wish);
  result.maxCircularity = layerCircularity(base, result.layer, faces, edges);
  result.converged = result.maxCircularity <= options.tolerance;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

} // namespace dupin

namespace dupin {

LayerSolveResult solveLayer(const PolygonMesh& baseMesh, const MeshTopology& topo,
                            const std::vector<Eigen::Vector3d>& initial, const ThicknessTarget& wish,
                            const ConstrainedLayerOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<std::pair<int, int>> edges;
  edges.reserve(topo.numEdges());
  for (int e = 0; e < topo.numEdges(); ++e) edges.emplace_back(topo.origin(2 * e), topo.target(2 * e));
  const auto& base = baseMesh.vertices;
  // Re-centre the start: the constant-distance offset (along the directions of `initial`, an offset
  // layer) that best meets the wishes. Its thickness is d at every vertex, so this is a 1D problem.
  std::vector<Eigen::Vector3d> start = initial;
  {
    const int n = static_cast<int>(base.size());
    double lo = INFINITY, hi = 0;
    for (const auto* list : {&wish.target, &wish.lower, &wish.upper})
      for (double t : *list)
        if (std::isfinite(t)) {
          lo = std::min(lo, t);
          hi = std::max(hi, t);
        }
    if (lo <= hi && lo > 0) {
      auto cost = [&](double d) {
        double c = 0;
        for (int v = 0; v < n; ++v) c += std::pow(wish.residual(v, d), 2);
        return c;
      };
      double best = lo, bestCost = cost(lo);
      for (int i = 1; i <= 200; ++i) {
        const double d = lo + (hi - lo) * i / 200.0;
        if (cost(d) < bestCost) {
          bestCost = cost(d);
          best = d;
        }
      }
      double a = std::max(lo, best - (hi - lo) / 200.0), b = std::min(hi, best + (hi - lo) / 200.0);
      for (int it = 0; it < 100; ++it) {
        const double m1 = a + 0.381966 * (b - a), m2 = a + 0.618034 * (b - a);
        if (cost(m1) <= cost(m2))
          b = m2;
        else
          a = m1;
      }
      best = 0.5 * (a + b);
      // A flat minimum (bounds that a constant offset meets): take the middle of the flat range.
      const double flat = cost(best) + 1e-24 * n;
      double first = INFINITY, last = -INFINITY;
      for (int i = 0; i <= 200; ++i) {
        const double d = lo + (hi - lo) * i / 200.0;
        if (cost(d) <= flat) {
          first = std::min(first, d);
          last = std::max(last, d);
        }
      }
      if (first < last) best = 0.5 * (first + last);
      for (int v = 0; v < n; ++v) {
        const Eigen::Vector3d dir = initial[v] - base[v];
        const double len = dir.norm();
        if (len > 0) start[v] = base[v] + (best / len) * dir;
      }
    }
  }
  std::string method;
  int cauchyIterations = 0;
  // A layer must stack along the offset directions: its vertical chords may turn away from them
  // (variable thickness needs some of that) but not slide sideways. The Cauchy family has flat
  // directions (the start point can slide along the surface) that the thickness fit alone does
  // not see; a result that slid is rejected and the constrained solve, which moves little, used.
  auto stacksProperly = [&](const std::vector<Eigen::Vector3d>& layer) {
    const double cosLimit = std::cos(30.0 * M_PI / 180.0);
    for (size_t v = 0; v < base.size(); ++v) {
      const Eigen::Vector3d dir = (initial[v] - base[v]).normalized();
      const Eigen::Vector3d chord = layer[v] - base[v];
      if (!(chord.dot(dir) > cosLimit * chord.norm())) return false;
    }
    return true;
  };
  if (const auto grid = detectGrid(topo)) {
    LayerSolveOptions lo;
    lo.log = options.log;
    lo.slideWeight = options.slideWeight;
    const LayerSolveResult cauchy = solveGridLayer(base, *grid, start, wish, lo);
    cauchyIterations = cauchy.iterations;
    std::ostringstream line;
    line.precision(3);
    line << "layer solve: Cauchy data fit (" << cauchy.iterations << " iterations), rms thickness error "
         << cauchy.rmsThicknessError << ", circularity " << cauchy.maxCircularity;
    logMessage(options.log, LogLevel::Debug, line.str());
    // Exact by construction (Miquel closure) when the construction was stable: accept results at
    // rounding level; project slightly inexact ones (rounding amplified along the grid) onto the
    // circular layers; restart badly amplified ones with the constrained solve.
    constexpr double kRoundingLevel = 1e-13;
    const bool cauchyStacks = stacksProperly(cauchy.layer);
    if (!cauchyStacks)
      logMessage(options.log, LogLevel::Debug, "layer solve: the Cauchy fit slid sideways; constrained solve");
    if (cauchyStacks && cauchy.maxCircularity <= std::min(kRoundingLevel, options.tolerance)) {
      LayerSolveResult r = cauchy;
      r.converged = true;
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return r;
    }
    if (cauchyStacks && cauchy.maxCircularity < 1e-6) {
      ConstrainedLayerOptions projectOnly = options;
      projectOnly.rounds = 0;
      LayerSolveResult r = solveConstrainedLayer(base, baseMesh.faces, edges, cauchy.layer, wish, projectOnly);
      r.method = cauchy.method + ", projected onto the circular layers";
      r.numParameters = cauchy.numParameters;
      r.iterations += cauchyIterations;
      r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (r.maxCircularity <= options.tolerance && stacksProperly(r.layer)) return r;
    }
    // The construction is unstable for these data (errors grow along the grid) or slid: restart from
    // the constant-offset start with the constrained solve.
    method = cauchyStacks ? "grid Cauchy data unstable here; " : "grid Cauchy fit slid sideways; ";
  }
  LayerSolveResult r = solveConstrainedLayer(base, baseMesh.faces, edges, start, wish, options);
  r.method = method + r.method;
  if (!stacksProperly(r.layer)) {
    r.converged = false;
    r.slid = true;
    r.message = "the layer slid sideways (a vertical arc turns more than 30 degrees from the offset direction)";
  }
  r.iterations += cauchyIterations;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

} // namespace dupin
