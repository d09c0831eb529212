// Benchmark of the shell level sets (OUTDIR/shell.vdb).
// Usage: dupin_bench_level_set [N=100] [LAYERS=3] [DIVISOR=1000] [THICKNESS=0.1] [OUT=/tmp/dupin_bench_shell.vdb]
//   [CHORD=0.1 voxels]
//  an N x N cyclidic CAS (the cyclide vault of bench_volume) with LAYERS constant-distance layers
//  of THICKNESS; voxel = bounding-box diagonal / DIVISOR; times tessellation + meshToLevelSet +
//  write (target: <= 20 s for 100 x 100 x 3 at diagonal / 1000 on 2 cores).
#include "cas/cyclidic_cas.h"
#include "mesh/circular_nets.h"
#include "volume/level_set.h"
#include "volume/volume_structure.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

using namespace dupin;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 100;
  const int layers = argc > 2 ? std::atoi(argv[2]) : 3;
  const double divisor = argc > 3 ? std::atof(argv[3]) : 1000.0;
  const double thickness = argc > 4 ? std::atof(argv[4]) : 0.1;
  const std::string out = argc > 5 ? argv[5] : "/tmp/dupin_bench_shell.vdb";
  const double chordGoal = argc > 6 ? std::atof(argv[6]) : LevelSetOptions{}.maxChordErrorVoxels;

  CircularNetSpec spec;
  spec.kind = CircularNetKind::Cyclide;
  spec.m = n;
  spec.n = n;
  auto t = Clock::now();
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
  const VolumeStructure vol =
      buildVolumeStructure(cas, constantOffsetLayers(cas, std::vector<double>(layers, thickness)));
  const double tBuild = since(t);

  LevelSetOptions options;
  options.voxelSize = vol.metrics.diagonal / divisor;
  options.maxChordErrorVoxels = chordGoal;
  t = Clock::now();
  const LevelSetSummary s = writeShellLevelSets(out, vol, options);
  const double total = since(t);
  std::printf("%dx%dx%d cells, diagonal %.3f, voxel %.5f (diagonal / %g), layer thickness %.3f (%.1f voxels)\n", n, n,
              layers, vol.metrics.diagonal, options.voxelSize, divisor, thickness, thickness / options.voxelSize);
  std::printf("  structure build %.2f s (not counted)\n", tBuild);
  std::printf("  subdivisions %d x %d, chord error %.3f voxels, %lld triangles over %d grids\n",
              s.subdivisions.horizontal, s.subdivisions.vertical, s.chordError / options.voxelSize,
              static_cast<long long>(s.triangles), s.grids);
  std::printf("  voxels: %.3g estimated, %lld active\n", s.estimatedVoxels, static_cast<long long>(s.activeVoxels));
  std::printf("  tessellation %.2f s, meshToLevelSet %.2f s, write %.2f s: total %.2f s\n", s.tessellationSeconds,
              s.meshToVolumeSeconds, s.writeSeconds, total);
  return 0;
}
