// Benchmark of the degree-of-freedom experiments (docs/benchmarks.md, "dupin dof").
// Usage: dupin_bench_dof [N=100] [LAYERS=1] [METHOD=sparse|dense] [KIND=cyclide]
// One run of layerDof() over an N x N circular grid of KIND (quarter turns, as in the tests):
// unknowns, measured d.o.f. against the exact count LAYERS (3 + 2N), the gap and the singular
// values around it, the time of the whole experiment and of the rank step, and peak memory
// (getrusage maxrss, whole process).
#include "mesh/circular_nets.h"
#include "volume/dof.h"
#include "volume/sparse_rank.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <sys/resource.h>

using namespace dupin;

/// User + system CPU seconds of this process so far.
static double cpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_utime.tv_sec + usage.ru_stime.tv_sec + 1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 100;
  const int layers = argc > 2 ? std::atoi(argv[2]) : 1;
  const bool dense = argc > 3 && std::strcmp(argv[3], "dense") == 0;
  CircularNetSpec spec;
  spec.kind = argc > 4 ? circularNetKindFromString(argv[4]) : CircularNetKind::Cyclide;
  spec.m = n;
  spec.n = n;
  spec.azimuth = ParameterRange::degrees(0, 90);
  spec.torus.tube = ParameterRange::degrees(0, 90);
  const PolygonMesh mesh = generateCircularNet(spec);
  DofOptions options;
  options.method = dense ? DofMethod::Dense : DofMethod::Sparse;
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = cpuSeconds();
  const DofResult r = layerDof(mesh, layers, options);
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int expected = layers * (3 + 2 * n);
  std::printf("%s %dx%d L=%d %s: unknowns %d equations %d dof %d (exact %d, %s) gap %.3g sigma_max %.6g "
              "sigma_r %.6g sigma_r+1 %.3g iterations %d%s | %.2f s (rank %.2f s, cpu %.2f s), peak %.0f MiB\n",
              toString(spec.kind).c_str(), n, n, layers, r.method.c_str(), r.unknowns, r.equations, r.dof, expected,
              r.dof == expected ? "ok" : "WRONG", r.gap, r.sigmaMax, r.sigma(r.rank), r.sigma(r.rank + 1), r.iterations,
              r.converged ? "" : " (not converged)", secs, r.seconds, cpuSeconds() - cpu0, peakMemoryMiB());
  return r.dof == expected ? 0 : 1;
}
