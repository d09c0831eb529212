// Benchmark: the cyclidic fit (dupin fit --type cyclidic, issue 14) on analytic surfaces or a mesh
// file (docs/benchmarks.md, "Cyclidic fit").
// Usage:
//   dupin_bench_cyclidic_fit [--surface saddle|cap|FILE] [--resolution 60] [--count 2000 | --size H]
//                            [--repeats 3] [--write-surface FILE]
//                            [--proximity W] [--normal W] [--fairness W] [--chord W] [--anchor W]
//                            [--constraint W] [--growth G] [--symmetry-goal S] [--rounds R] [--iterations I]
// saddle: z = (x² − y²)/2 over the disk of radius 1.2 (HyperbolicParaboloid(1, 1, 1.2)); cap: the
// ellipsoid cap (1.2, 1, 0.8) of polar angle 60°. Prints one line per run (network, optimization,
// finish and total seconds, and the quality figures) and the median total.
#include "cas/cyclidic_fit.h"
#include "mesh/polygon_mesh.h"
#include "surface/analytic_surfaces.h"
#include "surface/reference_surface.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

using namespace dupin;

int main(int argc, char** argv) {
  std::string surfaceName = "saddle", writeSurface;
  int resolution = 60, count = 2000, repeats = 3;
  double size = 0;
  CyclidicFitOptions options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string key = argv[i];
    const char* value = argv[i + 1];
    if (key == "--surface")
      surfaceName = value;
    else if (key == "--resolution")
      resolution = std::atoi(value);
    else if (key == "--count")
      count = std::atoi(value);
    else if (key == "--size")
      size = std::atof(value), count = 0;
    else if (key == "--repeats")
      repeats = std::atoi(value);
    else if (key == "--write-surface")
      writeSurface = value;
    else if (key == "--proximity")
      options.proximityWeight = std::atof(value);
    else if (key == "--normal")
      options.normalWeight = std::atof(value);
    else if (key == "--fairness")
      options.fairnessWeight = std::atof(value);
    else if (key == "--chord")
      options.chordWeight = std::atof(value);
    else if (key == "--anchor")
      options.anchorWeight = std::atof(value);
    else if (key == "--constraint")
      options.constraintWeight = std::atof(value);
    else if (key == "--growth")
      options.growth = std::atof(value);
    else if (key == "--symmetry-goal")
      options.symmetryGoal = std::atof(value);
    else if (key == "--rounds")
      options.maxRounds = std::atoi(value);
    else if (key == "--iterations")
      options.iterationsPerRound = std::atoi(value);
    else {
      std::fprintf(stderr, "unknown option %s\n", key.c_str());
      return 2;
    }
  }
  PolygonMesh surface;
  if (surfaceName == "saddle")
    surface = HyperbolicParaboloid(1, 1, 1.2).mesh(resolution);
  else if (surfaceName == "cap")
    surface = EllipsoidCap(1.2, 1, 0.8, M_PI / 3).mesh(resolution);
  else
    surface = triangulateFaces(readSurfaceMesh(surfaceName));
  if (!writeSurface.empty()) writeMesh(writeSurface, surface);
  const auto reference = ReferenceSurface::fromMesh(surface, surfaceName);
  options.network.spacing = size;
  options.count = count;
  std::vector<double> totals;
  for (int r = 0; r < repeats; ++r) {
    const CyclidicFit fit = fitCyclidicCas(surface, *reference, options, surfaceName);
    const CyclidicFitMetrics& m = fit.metrics;
    totals.push_back(m.seconds);
    std::printf("run %d: V %d, network %.3f s, optimization %.3f s (%d iterations, %d rounds), finish %.3f s, total "
                "%.3f s | circularity %.2g, s_cons %.2g, s_symm %.2g, drift %.2g deg, turning max %.3g median %.3g "
                "deg, long arcs %d, vertices %.2g, patches %.2g, normals %.3g deg, coverage %.3g%s\n",
                r + 1, m.numVertices, m.networkSeconds, m.optimizationSeconds, m.iterations, m.rounds, m.finishSeconds,
                m.seconds, m.maxCircularity, m.sCons, m.sSymm, m.frameDriftDeg, m.maxTurningDeg, m.medianTurningDeg,
                m.longArcs, m.maxVertexDistance, m.maxPatchDistance, m.maxNormalDeviationDeg, m.networkCoverage,
                fit.exact() ? "" : " NOT EXACT");
    std::fflush(stdout);
  }
  if (totals.empty()) return 0;
  std::sort(totals.begin(), totals.end());
  std::printf("median total of %d runs: %.3f s\n", repeats, totals[totals.size() / 2]);
  return 0;
}
