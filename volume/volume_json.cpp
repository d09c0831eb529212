#include "volume/volume_json.h"

#include "cas/cas_json.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"

#include <cmath>

namespace dupin {

namespace {
using nlohmann::json;
json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

[[noreturn]] void bad(const std::string& name, const std::string& key, const std::string& what) {
  throw InputError(name, "key '" + key + "': " + what);
}
const json& member(const json& obj, const char* key, const std::string& name) {
  if (!obj.is_object() || !obj.contains(key)) bad(name, key, "missing");
  return obj.at(key);
}
Eigen::Vector3d vector3(const json& j, const std::string& name, const std::string& path) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() || !j[2].is_number())
    bad(name, path, "expected [x, y, z]");
  const Eigen::Vector3d v(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  if (!v.allFinite()) bad(name, path, "not finite");
  return v;
}
} // namespace

json volumeToJson(const VolumeStructure& vol, const std::string& source, const json& extra) {
  json doc;
  doc["format"] = "dupin.volume";
  doc["version"] = kVolumeJsonVersion;
  doc["source"] = source;
  doc["units"] = "input mesh units";
  doc["num_layers"] = vol.numLayers;
  json vertices = json::array();
  for (const auto& p : vol.vertices) vertices.push_back(vec(p));
  doc["vertices"] = std::move(vertices);
  json layers = json::array();
  for (int k = 0; k <= vol.numLayers; ++k) {
    json idx = json::array();
    for (int v = 0; v < vol.numBaseVertices(); ++v) idx.push_back(vol.vertexIndex(k, v));
    layers.push_back(std::move(idx));
  }
  doc["layers"] = std::move(layers);
  doc["faces"] = vol.base.mesh.faces;
  json frames = json::array();
  for (const auto& f : vol.frames) frames.push_back(json::array({vec(f.col(0)), vec(f.col(1)), vec(f.col(2))}));
  doc["frames"] = std::move(frames);
  json edges = json::array();
  for (const auto& e : vol.base.edges)
    edges.push_back(json{{"v", e.v}, {"w", e.w}, {"a_vw", vec(e.avw)}, {"a_wv", vec(e.awv)}});
  doc["base_edges"] = std::move(edges);
  json cells = json::array();
  const int nf = vol.numBaseFaces();
  for (size_t c = 0; c < vol.cells.size(); ++c) {
    const int k = static_cast<int>(c) / nf, f = static_cast<int>(c) % nf;
    const CyclidicCell& cell = vol.cells[c];
    std::vector<json> cps(27), ws(27);
    for (int kk = 0; kk < 3; ++kk)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          const int at = vtkBezierHexIndex(i, j, kk);
          cps[at] = vec(cell.controlPoint(i, j, kk));
          ws[at] = cell.weight(i, j, kk);
        }
    json jc{
        {"vertices", vol.cellVertices(k, f)}, {"layer", k + 1}, {"face", f}, {"control_points", cps}, {"weights", ws}};
    if (c < vol.cellMetrics.size()) {
      const CellMetrics& cm = vol.cellMetrics[c];
      jc["volume"] = cm.volume;
      jc["orthogonality_error"] = cm.orthogonalityError;
      jc["circularity_error"] = cm.circularity;
      jc["thickness"] = cm.thickness;
      jc["iso_curve_circularity"] = cm.isoCurveCircularity;
      jc["min_thickness"] = cm.minThickness;
      jc["max_thickness"] = cm.maxThickness;
      jc["min_jacobian_ratio"] = cm.minJacobianRatio;
      jc["vertical_turning_deg"] = cm.verticalTurningDeg;
    }
    cells.push_back(std::move(jc));
  }
  doc["cells"] = std::move(cells);
  const VolumeMetrics& m = vol.metrics;
  doc["metrics"] = json{{"num_layers", m.numLayers},
                        {"num_vertices", m.numVertices},
                        {"num_cells", m.numCells},
                        {"bounding_box_diagonal", m.diagonal},
                        {"max_face_circularity", m.maxFaceCircularity},
                        {"max_holonomy", m.maxHolonomy},
                        {"max_cell_orthogonality_error", m.maxCellOrthogonalityError},
                        {"max_cell_purity_error", m.maxCellPurityError},
                        {"max_iso_curve_circularity", m.maxIsoCurveCircularity},
                        {"num_umbilic_cells", m.numUmbilicCells},
                        {"total_volume", m.totalVolume},
                        {"min_cell_volume", m.minCellVolume},
                        {"layer_thickness_min", m.layerThicknessMin},
                        {"layer_thickness_max", m.layerThicknessMax},
                        {"max_thickness_error", m.maxThicknessError},
                        {"rms_thickness_error", m.rmsThicknessError},
                        {"num_folded_cells", m.numFoldedCells},
                        {"num_pinched_cells", m.numPinchedCells},
                        {"min_jacobian_ratio", m.minJacobianRatio},
                        {"min_thickness_ratio", m.minThicknessRatio},
                        {"max_vertical_turning_deg", m.maxVerticalTurningDeg}};
  if (!extra.is_null()) doc["solve"] = extra;
  return doc;
}

void writeVolumeJson(const std::string& path, const VolumeStructure& vol, const std::string& source,
                     const json& extra) {
  const json doc = volumeToJson(vol, source, extra);
  writeFileAtomically(path, [&](std::ostream& out) { out << doc.dump() << '\n'; });
}

VolumeStructure volumeFromJson(const json& doc, const std::string& name) {
  if (!doc.is_object()) throw InputError(name, "not a dupin volume.json file (top level is not an object)");
  const json& format = member(doc, "format", name);
  if (!format.is_string() || format.get<std::string>() != "dupin.volume")
    bad(name, "format", "expected \"dupin.volume\"");
  const json& version = member(doc, "version", name);
  if (!version.is_number_integer() || version != kVolumeJsonVersion) bad(name, "version", "unsupported version");
  const json& layers = member(doc, "layers", name);
  if (!layers.is_array() || layers.size() < 2) bad(name, "layers", "expected at least two vertex layers");
  // Derived keys are recomputed, not read, but must still say what the documented format says.
  if (doc.contains("num_layers") && (!doc["num_layers"].is_number_integer() ||
                                     doc["num_layers"].get<long long>() != static_cast<long long>(layers.size()) - 1))
    bad(name, "num_layers", "expected the integer " + std::to_string(layers.size() - 1) + " (vertex layers minus one)");
  const json& verts = member(doc, "vertices", name);
  if (!verts.is_array()) bad(name, "vertices", "expected an array");
  std::vector<Eigen::Vector3d> all;
  for (size_t i = 0; i < verts.size(); ++i)
    all.push_back(vector3(verts[i], name, "vertices[" + std::to_string(i) + "]"));
  auto layerVertices = [&](size_t k) {
    const json& idx = layers[k];
    if (!idx.is_array()) bad(name, "layers[" + std::to_string(k) + "]", "expected vertex indices");
    std::vector<Eigen::Vector3d> out;
    for (const auto& i : idx) {
      if (!i.is_number_integer() || i.get<long long>() < 0 || i.get<long long>() >= static_cast<long long>(all.size()))
        bad(name, "layers[" + std::to_string(k) + "]", "vertex index out of range");
      out.push_back(all[i.get<size_t>()]);
    }
    return out;
  };
  // The base CAS in cas.json form: reuse its reader for validation and label recovery.
  const json& frames = member(doc, "frames", name);
  if (!frames.is_array() || frames.size() != all.size()) bad(name, "frames", "expected one frame per vertex");
  json cas;
  cas["format"] = "dupin.cas";
  cas["version"] = kCasJsonVersion;
  json baseVerts = json::array(), baseFrames = json::array();
  if (!layers[0].is_array()) bad(name, "layers[0]", "expected vertex indices");
  for (const auto& i : layers[0]) {
    if (!i.is_number_integer() || i.get<long long>() < 0 || i.get<size_t>() >= all.size())
      bad(name, "layers[0]", "vertex index out of range");
    baseVerts.push_back(verts[i.get<size_t>()]);
    baseFrames.push_back(frames[i.get<size_t>()]);
  }
  cas["vertices"] = baseVerts;
  cas["faces"] = member(doc, "faces", name);
  cas["frames"] = baseFrames;
  cas["edges"] = member(doc, "base_edges", name);
  const CyclidicCas base = casFromJson(cas, name);
  std::vector<std::vector<Eigen::Vector3d>> upper;
  for (size_t k = 1; k < layers.size(); ++k) {
    upper.push_back(layerVertices(k));
    if (upper.back().size() != base.mesh.vertices.size())
      bad(name, "layers[" + std::to_string(k) + "]", "wrong length");
  }
  if (doc.contains("cells")) {
    const json& cells = doc["cells"];
    const size_t expected = (layers.size() - 1) * base.mesh.faces.size();
    if (!cells.is_array() || (!cells.empty() && cells.size() != expected)) // empty: a structure read without cells
      bad(name, "cells", "expected one cell per face and layer (" + std::to_string(expected) + ")");
    for (size_t c = 0; c < cells.size(); ++c) {
      const json& cell = cells[c];
      if (!cell.is_object() || !cell.contains("vertices") || !cell["vertices"].is_array() ||
          cell["vertices"].size() != 8)
        bad(name, "cells[" + std::to_string(c) + "]", "expected an object with 8 vertices");
    }
  }
  VolumeStructure vol;
  try {
    vol = buildVolumeStructure(base, upper, doc.contains("cells"));
  } catch (const InputError& e) {
    throw e.withFile(name); // it works on memory and names no file (found by fuzzing)
  }
  // The stored frames must be the propagated ones: vertex i of layer k is vertices[layers[k][i]]. The
  // frames above the base are checked only here, so their shape too (found by fuzzing).
  const size_t n = base.mesh.vertices.size();
  for (size_t v = 0; v < vol.frames.size(); ++v) {
    const size_t index = layers[v / n][v % n].get<size_t>();
    const std::string path = "frames[" + std::to_string(index) + "]";
    const json& stored = frames[index];
    if (!stored.is_array() || stored.size() != 3) bad(name, path, "expected [e1, e2, n]");
    Frame f;
    for (int c = 0; c < 3; ++c) f.col(c) = vector3(stored[c], name, path + "[" + std::to_string(c) + "]");
    if (frameDistance(f, vol.frames[v]) > 1e-9) bad(name, path, "does not match the frame propagated from the base");
  }
  return vol;
}

VolumeStructure readVolumeJson(const std::string& path) {
  const json doc = readJsonFile(path);
  return volumeFromJson(doc, path);
}

} // namespace dupin
