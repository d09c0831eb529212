// Benchmark: circularization of perturbed exact circular nets (docs/benchmarks.md, issue 5).
// Usage:
//   dupin_bench_circularize [--n 48] [--sigma 0.01,0.14] [--seed 1] [--threads 2] [--repeats 3] [--out DIR]
//   dupin_bench_circularize --scaling [--sizes 32,100,316] [--sigma 0.01]
// --fairness W, --fairness-steps S, --rounds R set the CircularizeOptions of those names (W = 0: no f_Δ).
// Inputs: an exact n×n-vertex circular net (a Dupin cyclide patch, CircularNetKind::Cyclide) with
// Gaussian noise of σ × the median edge length on every coordinate. For each σ the noisy input is
// written to DIR/noisy_<σ>.obj (the scipy baseline reads the same file), the time-to-accuracy curve
// (max circularity vs wall time, one row per Levenberg–Marquardt iteration) to DIR/dupin_<σ>.csv
// and printed, followed by a summary. With --repeats R the run with the median total time is shown,
// and every run's curve is written to DIR/dupin_<σ>_run<k>.csv.
#include "cas/circularize.h"
#include "mesh/circular_nets.h"
#include "mesh/polygon_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

using namespace dupin;

namespace {

std::vector<double> parseList(const std::string& s) {
  std::vector<double> v;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) v.push_back(std::atof(item.c_str()));
  return v;
}

double medianEdgeLength(const PolygonMesh& m) {
  std::vector<double> len;
  for (const auto& f : m.faces)
    for (size_t i = 0; i < f.size(); ++i) len.push_back((m.vertices[f[i]] - m.vertices[f[(i + 1) % f.size()]]).norm());
  std::nth_element(len.begin(), len.begin() + len.size() / 2, len.end());
  return len[len.size() / 2];
}

/// The exact n×n-vertex cyclide net and its perturbation by σ × median edge.
std::pair<PolygonMesh, PolygonMesh> makeInput(int n, double sigma, unsigned seed) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Cyclide;
  spec.m = n - 1;
  spec.n = n - 1;
  const PolygonMesh clean = generateCircularNet(spec);
  PolygonMesh noisy = clean;
  std::mt19937 gen(seed);
  std::normal_distribution<double> normal(0.0, sigma * medianEdgeLength(clean));
  for (auto& p : noisy.vertices)
    for (int k = 0; k < 3; ++k) p[k] += normal(gen);
  return {clean, noisy};
}

double firstTimeBelow(const std::vector<CircularizeIteration>& h, double level) {
  for (const auto& it : h)
    if (it.maxCircularity <= level) return it.seconds;
  return -1;
}

std::string tag(double sigma) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", sigma);
  return buf;
}

} // namespace

int main(int argc, char** argv) {
  int n = 48, threads = 2, repeats = 1;
  double fairness = CircularizeOptions{}.fairnessWeight;
  int fairnessSteps = CircularizeOptions{}.fairnessSteps, rounds = CircularizeOptions{}.maxRounds;
  unsigned seed = 1;
  bool scaling = false;
  std::vector<double> sigmas = {0.01, 0.14};
  std::vector<double> sizes = {32, 100, 316};
  std::string out = ".";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--n")
      n = std::atoi(next().c_str());
    else if (a == "--sigma")
      sigmas = parseList(next());
    else if (a == "--seed")
      seed = static_cast<unsigned>(std::atoi(next().c_str()));
    else if (a == "--threads")
      threads = std::atoi(next().c_str());
    else if (a == "--out")
      out = next();
    else if (a == "--scaling")
      scaling = true;
    else if (a == "--sizes")
      sizes = parseList(next());
    else if (a == "--repeats")
      repeats = std::max(1, std::atoi(next().c_str()));
    else if (a == "--fairness")
      fairness = std::atof(next().c_str());
    else if (a == "--fairness-steps")
      fairnessSteps = std::atoi(next().c_str());
    else if (a == "--rounds")
      rounds = std::atoi(next().c_str());
    else {
      std::fprintf(stderr, "unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  CircularizeOptions options;
  options.threads = threads;
  options.fairnessWeight = fairness;
  options.fairnessSteps = fairnessSteps;
  options.maxRounds = rounds;

  if (scaling) {
    std::printf("scaling: cyclide nets with sigma = %g of the median edge, %d threads\n", sigmas[0], threads);
    std::printf("%9s %9s %7s %6s %10s %10s %12s %10s %8s\n", "vertices", "faces", "rounds", "iters", "t(1e-10) s",
                "total s", "max circ.", "max move", "failed");
    for (double s : sizes) {
      const auto [clean, noisy] = makeInput(static_cast<int>(s), sigmas[0], seed);
      const CircularizeResult r = circularize(noisy, nullptr, options);
      std::printf("%9d %9d %7d %6d %10.3f %10.3f %12.3g %10.3g %8zu\n", noisy.numVertices(), noisy.numFaces(), r.rounds,
                  r.iterations, firstTimeBelow(r.history, 1e-10), r.seconds, r.maxCircularity, r.maxMove,
                  r.failedFaces.size());
      std::fflush(stdout);
    }
    return 0;
  }

  for (double sigma : sigmas) {
    const auto [clean, noisy] = makeInput(n, sigma, seed);
    writeMesh(out + "/clean_" + tag(sigma) + ".obj", clean);
    writeMesh(out + "/noisy_" + tag(sigma) + ".obj", noisy);
    const CircularityCheck before = checkCircularity(noisy, options.tolerance);
    std::vector<CircularizeResult> runs;
    for (int k = 0; k < repeats; ++k) {
      runs.push_back(circularize(noisy, nullptr, options));
      // every run's curve, for medians of the time to each accuracy level
      std::ofstream run(out + "/dupin_" + tag(sigma) + "_run" + std::to_string(k + 1) + ".csv");
      run << "seconds,max_circularity\n";
      run.precision(17);
      for (const auto& it : runs.back().history) run << it.seconds << ',' << it.maxCircularity << '\n';
    }
    std::sort(runs.begin(), runs.end(), [](const auto& a, const auto& b) { return a.seconds < b.seconds; });
    const CircularizeResult& r = runs[runs.size() / 2];
    std::ofstream csv(out + "/dupin_" + tag(sigma) + ".csv");
    csv << "seconds,max_circularity,round,iteration\n";
    csv.precision(17);
    std::printf("sigma %g: %d vertices, %d faces, input max circularity %.3g\n", sigma, noisy.numVertices(),
                noisy.numFaces(), before.maxCircularity);
    std::printf("  %8s %5s %5s %12s %12s\n", "seconds", "round", "iter", "max circ.", "max move");
    for (const auto& it : r.history) {
      csv << it.seconds << ',' << it.maxCircularity << ',' << it.round << ',' << it.iteration << '\n';
      std::printf("  %8.4f %5d %5d %12.3g %12.3g\n", it.seconds, it.round, it.iteration, it.maxCircularity,
                  it.maxDistance);
    }
    double rmsToClean = 0;
    for (int v = 0; v < noisy.numVertices(); ++v)
      rmsToClean += (r.mesh.vertices[v] - clean.vertices[v]).squaredNorm() / noisy.numVertices();
    std::vector<double> times;
    for (const auto& run : runs) times.push_back(run.seconds);
    std::printf("  time to 1e-10: %.3f s; total of %d runs: min %.3f, median %.3f, max %.3f s\n",
                firstTimeBelow(r.history, 1e-10), repeats, times.front(), times[times.size() / 2], times.back());
    std::printf("  result: %s\n  converged %d, %.3f s, max circularity %.3g (face %d), failed faces %zu, max move "
                "%.3g, shortest edge %.3g median, rms distance to the clean net %.3g median edges\n",
                r.message.c_str(), r.converged ? 1 : 0, r.seconds, r.maxCircularity, r.worstFace, r.failedFaces.size(),
                r.maxMove, r.shortestEdge, std::sqrt(rmsToClean) / medianEdgeLength(clean));
    std::fflush(stdout);
  }
  return 0;
}
