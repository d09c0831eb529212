// dupin info FILE: what a mesh or structure file holds; dupin version: library versions.
#include "cli/cli_common.h"

#include "common/json_file.h"

#include "cas/cas_json.h"
#include "cas/circularity.h"
#include "cas/mean_curvature.h"
#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "viz/cas_vtk.h"
#include "volume/library_info.h"
#include "volume/volume_json.h"

#include <cmath>
#include <cstdio>
#include <iostream>

namespace dupin::cli {

namespace {
bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

void describeMesh(const PolygonMesh& mesh, const std::string& file) {
  MeshRequirements req;
  validateMesh(mesh, req, file);
  const MeshTopology topo(mesh, file);
  int quads = 0, tris = 0, hexes = 0, other = 0;
  for (const auto& f : mesh.faces) {
    if (f.size() == 4)
      ++quads;
    else if (f.size() == 3)
      ++tris;
    else if (f.size() == 6)
      ++hexes;
    else
      ++other;
  }
  const CircularityReport circ = measureCircularity(mesh);
  std::printf("%s\n", file.c_str());
  std::printf("  vertices %d, edges %d, faces %d (quads %d, triangles %d, hexagons %d, other %d)\n", mesh.numVertices(),
              topo.numEdges(), mesh.numFaces(), quads, tris, hexes, other);
  std::printf("  components %d, boundary loops %zu, Euler characteristic %d\n", topo.numComponents(),
              topo.boundaryLoops().size(), topo.eulerCharacteristic());
  if (quads == mesh.numFaces()) {
    std::printf("  singular vertices (quad mesh) %zu, flow lines %zu\n", topo.singularQuadVertices().size(),
                topo.flowLines().size());
    std::printf("  max face circularity %.3g of the diagonal %.6g (face %d)\n", circ.maxRelative, circ.diagonal,
                circ.worstFace);
  }
}

/// One line on the mean curvature per node (docs/cas-json.md, "mean_curvature").
void describeMeanCurvature(const std::vector<double>& values) {
  const MeanCurvatureSummary s = summarizeMeanCurvature(values);
  if (s.defined == 0) {
    std::printf("  mean curvature H: undefined at all %d nodes\n", s.undefined);
    return;
  }
  std::printf("  mean curvature H (along the node normals, 1/units): min %.6g, max %.6g, mean %.6g over %d nodes",
              s.min, s.max, s.mean, s.defined);
  if (s.undefined > 0) std::printf(" (%d undefined)", s.undefined);
  std::printf("\n");
}
} // namespace

/// A cas.json written by `dupin fit` ("kind": "general").
static bool isGeneralCas(const std::string& path) {
  const nlohmann::json doc = readJsonFile(path);
  return doc.is_object() && doc.contains("kind") && doc["kind"] == "general";
}

static void describeGeneralCas(const std::string& path) {
  const nlohmann::json doc = readJsonFile(path);
  auto number = [&](const char* key) -> std::string {
    if (!doc.contains("metrics") || !doc["metrics"].is_object() || !doc["metrics"].contains(key)) return "?";
    const auto& x = doc["metrics"][key];
    if (x.is_number_integer()) return std::to_string(x.get<long long>());
    return x.is_number() ? sci(x.get<double>()) : "—";
  };
  const std::string type = doc.contains("type") && doc["type"].is_string() ? doc["type"].get<std::string>() : "?";
  std::printf("%s\n  general %s CAS (dupin fit): %s vertices, %s arcs, %s faces\n", path.c_str(), type.c_str(),
              number("num_vertices").c_str(), number("num_edges").c_str(), number("num_faces").c_str());
  std::printf("  s_prox %s, s_pl %s deg, s_cons %s, s_ang %s, s_delta_v %s, s_delta_e %s\n", number("s_prox").c_str(),
              number("s_pl_deg").c_str(), number("s_cons").c_str(), number("s_ang").c_str(),
              number("s_delta_v").c_str(), number("s_delta_e").c_str());
  const std::string singular = number("singular_vertices");
  if (singular != "?" && singular != "0")
    std::printf("  %s singular vertices (interior, another valence than the type's; angles 360/k there)\n",
                singular.c_str());
  // The values dupin fit wrote (dupin has no reader that rebuilds a general CAS from its file).
  if (doc.contains("mean_curvature") && doc["mean_curvature"].is_array()) {
    std::vector<double> h;
    for (const auto& x : doc["mean_curvature"]) h.push_back(x.is_number() ? x.get<double>() : NAN);
    describeMeanCurvature(h);
  }
}

CommandRunner registerInfo(CLI::App& app, const GlobalOptions& global) {
  auto file = std::make_shared<std::string>();
  auto libs = std::make_shared<bool>(false);
  CLI::App* sub = app.add_subcommand("info", "Describe a mesh (OBJ/OFF/PLY) or a cas.json, or list library versions");
  sub->add_option("file", *file, "Mesh or cas.json file");
  sub->add_flag("--libraries", *libs, "Print the versions of the libraries dupin was built with");
  return [file, libs, &global]() {
    if (*libs || file->empty()) {
      std::printf("dupin 0.1.0\n");
      for (const auto& l : coreLibraryVersions()) std::printf("  %-13s %s\n", l.name.c_str(), l.version.c_str());
      std::printf("  %-13s %s\n", "VTK", vtkVersionString().c_str());
      if (file->empty()) return kExitOk;
    }
    if (endsWith(*file, "volume.json") || (endsWith(*file, ".json") && file->find("volume") != std::string::npos)) {
      VolumeStructure vol = readVolumeJson(*file);
      computeVolumeMetrics(vol);
      const VolumeMetrics& m = vol.metrics;
      std::printf("%s\n  3D cyclidic structure: %d layers, %d cells, %d vertices\n", file->c_str(), m.numLayers,
                  m.numCells, m.numVertices);
      std::printf("  max face circularity %.3g, holonomy %.3g, cell orthogonality %.3g, volume %.6g\n",
                  m.maxFaceCircularity, m.maxHolonomy, m.maxCellOrthogonalityError, m.totalVolume);
      // Layers numbered 1 .. L (layer 1 on the CAS), as in every summary and file.
      for (int k = 0; k < m.numLayers && k < static_cast<int>(m.layerThicknessMin.size()); ++k)
        std::printf("  layer %d: thickness %.3g .. %.3g\n", k + 1, m.layerThicknessMin[k], m.layerThicknessMax[k]);
    } else if (endsWith(*file, ".json") && isGeneralCas(*file)) {
      describeGeneralCas(*file);
    } else if (endsWith(*file, ".json")) {
      const CyclidicCas cas = readCasJson(*file);
      describeMesh(cas.mesh, *file);
      std::printf("  cyclidic CAS: s_cons %.3g, s_symm %.3g, holonomy %.3g\n", cas.metrics.sCons, cas.metrics.sSymm,
                  cas.metrics.holonomyFace);
      describeMeanCurvature(meanCurvature(cas));
    } else {
      describeMesh(readMesh(*file), *file);
    }
    (void)global;
    return kExitOk;
  };
}

} // namespace dupin::cli
