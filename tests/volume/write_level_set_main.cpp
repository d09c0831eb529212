// Test helper for test_level_set.py: writes OUTDIR/shell.vdb for a small dome shell and
// OUTDIR/samples.json with points whose level-set signs and values the script checks with an
// independent reader (python3-openvdb).
// Usage: dupin_write_level_set OUTDIR [DX DY DZ]
// (DX, DY, DZ: translate the structure, to check precision far from the origin)
//
// samples.json: {"voxel", "half_width", "layers", "grids": [...names...],
//   "interior": [{"p": [x, y, z], "layer": k}]           cell interior points (layer k is 1-based),
//   "boundary": [{"p": [...], "grids": [names]}]         exact face points on those grids' boundaries,
//   "exterior": [{"p": [...], "grid": name}]}            boundary points + 3 voxels along the outward normal
#include "cas/cyclidic_cas.h"
#include "common/error.h"
#include "mesh/circular_nets.h"
#include "mesh/mesh_topology.h"
#include "volume/level_set.h"
#include "volume/volume_structure.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <string>

using namespace dupin;

namespace {

nlohmann::json point(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

std::string layerGrid(int layer) {
  return "layer_" + std::to_string(layer + 1);
}

} // namespace

int main(int argc, char** argv) {
  if (argc != 2 && argc != 5) {
    std::fprintf(stderr, "usage: %s OUTDIR [DX DY DZ]\n", argv[0]);
    return 2;
  }
  const std::string outdir = argv[1];
  const Eigen::Vector3d offset =
      argc == 5 ? Eigen::Vector3d(std::atof(argv[2]), std::atof(argv[3]), std::atof(argv[4])) : Eigen::Vector3d::Zero();
  try {
    CircularNetSpec spec;
    spec.kind = CircularNetKind::Dome;
    spec.m = 6;
    spec.n = 8;
    PolygonMesh mesh = generateCircularNet(spec);
    for (auto& p : mesh.vertices) p += offset;
    const CyclidicCas cas = buildCyclidicCas(mesh, CasOptions{});
    const VolumeStructure vol = buildVolumeStructure(cas, constantOffsetLayers(cas, {0.5, 0.5}));
    LevelSetOptions options;
    options.voxelSize = 0.1;
    const LevelSetSummary summary = writeShellLevelSets(outdir + "/shell.vdb", vol, options);

    const double voxel = options.voxelSize;
    const int nf = vol.numBaseFaces(), layers = vol.numLayers;
    const MeshTopology topo(cas.mesh);
    // side q of a CAS face runs faces[f][q] -> faces[f][q + 1]; its cell face (CyclidicCell::face numbering)
    const int sideFace[4] = {2, 1, 3, 0};
    // cell faces whose patch normal points into the cell
    const bool inward[6] = {true, false, false, true, true, false};
    std::mt19937_64 rng(20240607);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    nlohmann::json interior = nlohmann::json::array(), boundary = nlohmann::json::array(),
                   exterior = nlohmann::json::array();
    for (int k = 0; k < layers; ++k)
      for (int f = 0; f < nf; ++f) {
        const CyclidicCell& cell = vol.cells[k * nf + f];
        for (int i = 0; i < 3; ++i) {
          const double u = 0.1 + 0.8 * uniform(rng), v = 0.1 + 0.8 * uniform(rng), s = 0.3 + 0.4 * uniform(rng);
          interior.push_back({{"p", point(cell.point(u, v, s))}, {"layer", k + 1}});
        }
        // faces of this cell that lie on some grid's boundary
        std::vector<std::pair<int, std::vector<std::string>>> faces;
        {
          std::vector<std::string> bottom = {layerGrid(k)}, top = {layerGrid(k)};
          if (k == 0)
            bottom.push_back("shell");
          else
            bottom.push_back(layerGrid(k - 1));
          if (k == layers - 1)
            top.push_back("shell");
          else
            top.push_back(layerGrid(k + 1));
          faces.emplace_back(4, bottom);
          faces.emplace_back(5, top);
        }
        int h = topo.faceHalfedge(f);
        for (int q = 0; q < 4; ++q, h = topo.next(h))
          if (topo.face(topo.twin(h)) < 0)
            faces.emplace_back(sideFace[q], std::vector<std::string>{layerGrid(k), "shell"});
        for (const auto& [faceIndex, grids] : faces) {
          const CyclidePatch patch = cell.face(faceIndex);
          for (int i = 0; i < 3; ++i) {
            const double a = uniform(rng), b = uniform(rng);
            const Eigen::Vector3d p = patch.point(a, b);
            const Eigen::Vector3d outward = (inward[faceIndex] ? -1.0 : 1.0) * patch.normal(a, b);
            boundary.push_back({{"p", point(p)}, {"grids", grids}});
            // 3 voxels out of the cell: outside this layer, and outside the shell if on its boundary
            // (a layer interface point is only outside the layer on the cell's side of it)
            exterior.push_back({{"p", point(p + 3.0 * voxel * outward)}, {"grid", layerGrid(k)}});
            for (const auto& g : grids)
              if (g == "shell") exterior.push_back({{"p", point(p + 3.0 * voxel * outward)}, {"grid", "shell"}});
          }
        }
      }
    nlohmann::json names = {"shell"};
    for (int k = 0; k < layers; ++k) names.push_back(layerGrid(k));
    const nlohmann::json doc = {{"voxel", voxel},
                                {"offset", point(offset)},
                                {"half_width", options.halfWidthVoxels},
                                {"layers", layers},
                                {"grids", names},
                                {"subdivisions", {summary.subdivisions.horizontal, summary.subdivisions.vertical}},
                                {"chord_error", summary.chordError},
                                {"interior", interior},
                                {"boundary", boundary},
                                {"exterior", exterior}};
    std::ofstream out(outdir + "/samples.json");
    out << doc.dump(1) << "\n";
    if (!out) throw OutputError(outdir + "/samples.json", "cannot write");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dupin_write_level_set: %s\n", e.what());
    return 1;
  }
  return 0;
}
