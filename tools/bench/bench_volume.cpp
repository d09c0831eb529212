// Benchmarks of 3D cyclidic structures.
// Usage: dupin_bench_volume [N=200] [LAYERS=4] [VAR_N=100] [repeats=3]
//  - an N x N cyclidic CAS extended by LAYERS constant-distance layers: frames and exact cells;
//  - one variable-distance layer over a VAR_N x VAR_N grid (thickness growing with height).
#include "cas/cyclidic_cas.h"
#include "mesh/circular_nets.h"
#include "mesh/mesh_topology.h"
#include "volume/design.h"
#include "volume/layer_solver.h"
#include "volume/volume_structure.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>

using namespace dupin;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}
static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 200;
  const int layers = argc > 2 ? std::atoi(argv[2]) : 4;
  const int vn = argc > 3 ? std::atoi(argv[3]) : 100;
  const int repeats = argc > 4 ? std::atoi(argv[4]) : 3;

  CircularNetSpec spec;
  spec.kind = CircularNetKind::Cyclide;
  spec.m = n;
  spec.n = n;
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
  const auto stack = constantOffsetLayers(cas, std::vector<double>(layers, 0.1));
  std::vector<double> tBuild, tMetrics;
  double sink = 0;
  for (int r = 0; r < repeats; ++r) {
    auto t = Clock::now();
    VolumeStructure vol = buildVolumeStructure(cas, stack, true);
    tBuild.push_back(since(t));
    t = Clock::now();
    computeVolumeMetrics(vol, 3, 2);
    tMetrics.push_back(since(t));
    sink += vol.metrics.totalVolume;
  }
  std::printf("%dx%dx%d cells (%d cells): frames + holonomy + exact cells %.3f s, per-cell metrics %.3f s\n", n, n,
              layers, n * n * layers, median(tBuild), median(tMetrics));

  CircularNetSpec vs;
  vs.kind = CircularNetKind::Dome;
  vs.m = vn;
  vs.n = vn;
  vs.inversion = SphereInversion{Eigen::Vector3d(13.0, -21.0, 17.0), 25.0};
  const PolygonMesh base = generateCircularNet(vs);
  const MeshTopology topo(base);
  const CyclidicCas vcas = buildCyclidicCas(base, CasOptions{});
  ThicknessTarget wish;
  double zmin = 1e300;
  for (const auto& p : base.vertices) zmin = std::min(zmin, p.z());
  for (const auto& p : base.vertices) wish.target.push_back(0.25 + 0.02 * (p.z() - zmin));
  const auto initial = offsetCas(vcas, 0.3).mesh.vertices;
  std::vector<double> tSolve;
  LayerSolveResult last;
  for (int r = 0; r < repeats; ++r) {
    const auto t = Clock::now();
    last = solveLayer(base, topo, initial, wish, ConstrainedLayerOptions{});
    tSolve.push_back(since(t));
  }
  std::printf("variable layer over %dx%d (thickness 0.25 + 0.02 h): %.3f s, %d iterations, %s\n", vn, vn,
              median(tSolve), last.iterations, last.method.c_str());
  std::printf("  max circularity %.2e, thickness error max %.2e rms %.2e\n", last.maxCircularity,
              last.maxThicknessError, last.rmsThicknessError);
  // The same layer as `dupin shell` makes it (buildLayeredStructure: the solve, the cells and their
  // measures), with the wish fitted inside the cells too (default) and at the vertices only.
  LayerWish expression;
  expression.kind = LayerWish::Kind::Expression;
  expression.expression = "0.25 + 0.02 * h";
  for (bool interior : {true, false}) {
    StackOptions so;
    so.interiorWishes = interior;
    so.thicknessTolerance = 1.0;
    std::vector<double> tStack;
    std::vector<LayerReport> reports;
    for (int r = 0; r < repeats; ++r) {
      reports.clear();
      const auto t = Clock::now();
      const VolumeStructure vol = buildLayeredStructure(vcas, {expression}, so, &reports);
      tStack.push_back(since(t));
      sink += vol.metrics.totalVolume;
    }
    std::printf("stacked layer over %dx%d, wish %s: %.3f s (solve %.3f s, %d iterations), thickness error max %.2e "
                "at the vertices, %.2e inside\n",
                vn, vn, interior ? "inside the cells too" : "at the vertices only", median(tStack),
                reports.at(0).seconds, reports.at(0).iterations, reports.at(0).maxThicknessError,
                reports.at(0).maxInteriorThicknessError);
  }
  return sink == 1234.5 ? 1 : 0;
}
