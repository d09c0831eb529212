// Benchmark: frame propagation plus exact patch construction on a large circular grid.
// Usage: dupin_bench_cas [N=1000] [repeats=5]. Prints the median of `repeats` runs. Also times the
// other start-frame choices: the mesh-normal fit and the reference-surface fit (the reference is
// the same surface generated at 2N x 2N and triangulated; building its tree is not timed).
#include "cas/cyclidic_cas.h"
#include "cas/frame_field.h"
#include "cas/reference_frames.h"
#include "mesh/circular_nets.h"
#include "mesh/mesh_topology.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace dupin;
using Clock = std::chrono::steady_clock;

static double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

static double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 1000;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 5;
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Cyclide;
  spec.m = n;
  spec.n = n;
  const PolygonMesh mesh = generateCircularNet(spec);
  const MeshTopology topo(mesh);
  const int faces = mesh.numFaces();
  CircularNetSpec fine = spec;
  fine.m = 2 * n;
  fine.n = 2 * n;
  const auto reference = ReferenceSurface::fromMesh(generateCircularNet(fine));
  std::vector<double> tStart, tProp, tPatch, tHol, tMeshNormal, tReference;
  double sink = 0;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    const std::vector<int> roots = chooseRoots(mesh, topo);
    const std::vector<Frame> start = bestStartFrames(mesh, topo, roots);
    const auto t1 = Clock::now();
    const FrameField field = propagateFrames(mesh, topo, roots, start);
    const auto t2 = Clock::now();
    std::vector<CyclidePatch> patches;
    patches.reserve(faces);
    for (int f = 0; f < faces; ++f) patches.push_back(buildFacePatch(mesh, topo, field.frames, field.labels, f));
    const auto t3 = Clock::now();
    const HolonomyReport hol = checkHolonomy(mesh, topo, field);
    const auto t4 = Clock::now();
    const std::vector<Frame> old = meshNormalStartFrames(mesh, topo, roots);
    const auto t5 = Clock::now();
    const ReferenceFrameResult fit = referenceStartFrames(mesh, topo, roots, start, *reference);
    const auto t6 = Clock::now();
    sink += patches.back().weight(1, 1) + hol.maxFace + old[0](0, 0) + fit.startFrames[0](0, 0);
    tMeshNormal.push_back(seconds(t4, t5));
    tReference.push_back(seconds(t5, t6));
    tStart.push_back(seconds(t0, t1));
    tProp.push_back(seconds(t1, t2));
    tPatch.push_back(seconds(t2, t3));
    tHol.push_back(seconds(t3, t4));
  }
  const double prop = median(tProp), patch = median(tPatch);
  std::printf("grid %dx%d faces=%d repeats=%d (median seconds, one thread)\n", n, n, faces, repeats);
  std::printf("  start frame (flow circles, closed form)   %8.3f s\n", median(tStart));
  std::printf("  start frame (mesh normals, closed form)   %8.3f s\n", median(tMeshNormal));
  std::printf("  start frame (reference surface, Ceres)    %8.3f s\n", median(tReference));
  std::printf("  frame propagation                         %8.3f s\n", prop);
  std::printf("  patch construction                        %8.3f s\n", patch);
  std::printf("  holonomy check (all faces)                %8.3f s\n", median(tHol));
  std::printf("  propagation + patches                     %8.3f s  = %.2f million faces/s\n", prop + patch,
              faces / (prop + patch) / 1e6);
  return sink == 12345.678 ? 1 : 0;
}
