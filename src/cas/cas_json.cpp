#include "cas/cas_json.h"

#include "cas/cas_quality.h"
#include "cas/mean_curvature.h"

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/json_file.h"
#include "mesh/mesh_topology.h"

#include <cmath>

namespace dupin {

namespace {
using nlohmann::json;

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json metricsJson(const CasMetrics& m) {
  return json{{"num_vertices", m.numVertices},
              {"num_edges", m.numEdges},
              {"num_faces", m.numFaces},
              {"num_singular_vertices", m.numSingularVertices},
              {"num_umbilic_patches", m.numUmbilicPatches},
              {"num_long_arcs", m.numLongArcs},
              {"bounding_box_diagonal", m.diagonal},
              {"max_face_circularity", m.maxCircularity},
              {"worst_circular_face", m.worstCircularFace},
              {"s_pl_deg", m.sPl},
              {"s_cons", m.sCons},
              {"s_symm", m.sSymm},
              {"s_ang", m.sAng},
              {"holonomy_face", m.holonomyFace},
              {"holonomy_cycle", m.holonomyCycle},
              {"holonomy_singular", m.holonomySingular},
              {"label_seam_edges", m.labelSeamEdges},
              {"max_normal_deviation_deg", m.maxNormalDeviationDeg},
              {"mean_normal_deviation_deg", m.meanNormalDeviationDeg},
              {"max_patch_purity_error", m.maxPatchPurity},
              {"max_patch_orthogonality_error", m.maxPatchOrthogonalityError},
              {"num_umbilic_roots_not_found", m.numUmbilicRootsNotFound},
              {"max_patch_side_mismatch", m.maxPatchSideMismatch},
              {"num_torn_edges", m.numTornEdges},
              {"torn_edges", m.tornEdges}};
}

json finiteOrNull(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

/// The quality measures (cas_quality.h) added to the metrics; the reference ones are null
/// without a reference.
void addQualityJson(json& m, const CasQuality& q) {
  m["quality_samples_per_side"] = q.samplesPerSide;
  m["max_turning_deg"] = q.maxTurningDeg;
  m["median_turning_deg"] = q.medianTurningDeg;
  m["worst_turning_edge"] = q.worstTurningEdge;
  m["num_crossed_quads"] = q.numCrossedQuads;
  m["num_folded_patches"] = q.numFoldedPatches;
  m["min_patch_jacobian_ratio"] = finiteOrNull(q.minJacobianRatio);
  m["worst_jacobian_face"] = q.worstJacobianFace;
  m["patch_area"] = q.patchArea;
  const bool r = q.hasReference;
  m["max_node_normal_deviation_ref_deg"] = r ? json(q.maxNodeNormalDeviationDeg) : json(nullptr);
  m["worst_node_normal_vertex"] = r ? json(q.worstNodeNormalVertex) : json(nullptr);
  m["max_node_distance_ref"] = r ? json(q.maxNodeDistance) : json(nullptr);
  m["max_patch_normal_deviation_ref_deg"] = r ? json(q.maxPatchNormalDeviationDeg) : json(nullptr);
  m["worst_patch_normal_face"] = r ? json(q.worstPatchNormalFace) : json(nullptr);
  m["max_patch_distance_ref"] = r ? json(q.maxPatchDistance) : json(nullptr);
  m["worst_patch_distance_face"] = r ? json(q.worstPatchDistanceFace) : json(nullptr);
  m["reference_area"] = r && q.referenceArea > 0 ? json(q.referenceArea) : json(nullptr);
  m["area_ratio"] = r ? finiteOrNull(q.areaRatio) : json(nullptr);
}

[[noreturn]] void bad(const std::string& name, const std::string& key, const std::string& what) {
  throw InputError(name, "key '" + key + "': " + what);
}

const json& member(const json& obj, const char* key, const std::string& name, const std::string& path) {
  if (!obj.is_object()) bad(name, path, "expected an object");
  auto it = obj.find(key);
  if (it == obj.end()) bad(name, path.empty() ? key : path + "." + key, "missing");
  return *it;
}

double number(const json& j, const std::string& name, const std::string& path) {
  if (!j.is_number()) bad(name, path, "expected a number, found " + std::string(j.type_name()));
  const double x = j.get<double>();
  if (!std::isfinite(x)) bad(name, path, "not a finite number");
  return x;
}

Eigen::Vector3d vector3(const json& j, const std::string& name, const std::string& path) {
  if (!j.is_array() || j.size() != 3) bad(name, path, "expected [x, y, z]");
  return {number(j[0], name, path + "[0]"), number(j[1], name, path + "[1]"), number(j[2], name, path + "[2]")};
}
} // namespace

json casToJson(const CyclidicCas& cas, const std::string& source, const CasQuality* quality,
               const std::string& reference) {
  json doc;
  doc["format"] = "dupin.cas";
  doc["version"] = kCasJsonVersion;
  doc["source"] = source;
  doc["units"] = "input mesh units";
  json vertices = json::array();
  for (const auto& p : cas.mesh.vertices) vertices.push_back(vec(p));
  doc["vertices"] = std::move(vertices);
  doc["faces"] = cas.mesh.faces;
  json frames = json::array();
  for (const auto& f : cas.frames) frames.push_back(json::array({vec(f.col(0)), vec(f.col(1)), vec(f.col(2))}));
  doc["frames"] = std::move(frames);
  json edges = json::array();
  for (const auto& e : cas.edges)
    edges.push_back(json{{"v", e.v}, {"w", e.w}, {"a_vw", vec(e.avw)}, {"a_wv", vec(e.awv)}});
  doc["edges"] = std::move(edges);
  doc["mean_curvature"] = meanCurvatureToJson(meanCurvature(cas));
  json patches = json::array();
  for (size_t f = 0; f < cas.patches.size(); ++f) {
    const auto& patch = cas.patches[f];
    json cps = json::array(), ws = json::array();
    for (int i = 0; i < 3; ++i) {
      json row = json::array(), wrow = json::array();
      for (int j = 0; j < 3; ++j) {
        row.push_back(vec(patch.controlPoint(i, j)));
        wrow.push_back(patch.weight(i, j));
      }
      cps.push_back(std::move(row));
      ws.push_back(std::move(wrow));
    }
    patches.push_back(json{{"face", f}, {"control_points", std::move(cps)}, {"weights", std::move(ws)}});
  }
  doc["patches"] = std::move(patches);
  doc["metrics"] = metricsJson(cas.metrics);
  if (quality)
    addQualityJson(doc["metrics"], *quality);
  else if (cas.patches.size() == cas.mesh.faces.size())
    addQualityJson(doc["metrics"], measureCasQuality(cas));
  doc["metrics"]["reference_surface"] = quality && quality->hasReference ? json(reference) : json(nullptr);
  return doc;
}

void writeCasJson(const std::string& path, const CyclidicCas& cas, const std::string& source, const CasQuality* quality,
                  const std::string& reference) {
  const json doc = casToJson(cas, source, quality, reference);
  writeFileAtomically(path, [&](std::ostream& out) { out << doc.dump() << '\n'; });
}

CyclidicCas casFromJson(const json& doc, const std::string& name) {
  if (!doc.is_object()) throw InputError(name, "not a dupin cas.json file (top level is not an object)");
  const json& format = member(doc, "format", name, "");
  if (!format.is_string() || format.get<std::string>() != "dupin.cas") bad(name, "format", "expected \"dupin.cas\"");
  const json& version = member(doc, "version", name, "");
  if (!version.is_number_integer() || version != kCasJsonVersion)
    bad(name, "version", "unsupported version (this dupin reads version " + std::to_string(kCasJsonVersion) + ")");

  PolygonMesh mesh;
  const json& verts = member(doc, "vertices", name, "");
  if (!verts.is_array() || verts.empty()) bad(name, "vertices", "expected a non-empty array");
  for (size_t i = 0; i < verts.size(); ++i)
    mesh.vertices.push_back(vector3(verts[i], name, "vertices[" + std::to_string(i) + "]"));
  const json& faces = member(doc, "faces", name, "");
  if (!faces.is_array() || faces.empty()) bad(name, "faces", "expected a non-empty array");
  for (size_t f = 0; f < faces.size(); ++f) {
    const std::string path = "faces[" + std::to_string(f) + "]";
    if (!faces[f].is_array()) bad(name, path, "expected a list of vertex indices");
    std::vector<int> face;
    for (const auto& idx : faces[f]) {
      if (!idx.is_number_integer()) bad(name, path, "vertex indices must be integers");
      const long long k = idx.get<long long>();
      if (k < 0 || k >= static_cast<long long>(mesh.vertices.size())) bad(name, path, "vertex index out of range");
      face.push_back(static_cast<int>(k));
    }
    mesh.faces.push_back(std::move(face));
  }
  MeshRequirements req;
  req.faceSize = 4;
  validateMesh(mesh, req, name);
  const json& frames = member(doc, "frames", name, "");
  if (!frames.is_array() || frames.size() != mesh.vertices.size())
    bad(name, "frames", "expected one frame per vertex (" + std::to_string(mesh.vertices.size()) + ")");
  std::vector<Frame> fr(mesh.vertices.size());
  for (size_t v = 0; v < frames.size(); ++v) {
    const std::string path = "frames[" + std::to_string(v) + "]";
    if (!frames[v].is_array() || frames[v].size() != 3) bad(name, path, "expected [e1, e2, n]");
    for (int c = 0; c < 3; ++c) fr[v].col(c) = vector3(frames[v][c], name, path + "[" + std::to_string(c) + "]");
    if (orthonormalityError(fr[v]) > 1e-9) bad(name, path, "frame is not orthonormal");
  }
  const MeshTopology topo(mesh, name);
  // Recover the axis labels from the stored edge tangents.
  const json& edges = member(doc, "edges", name, "");
  if (!edges.is_array() || static_cast<int>(edges.size()) != topo.numEdges())
    bad(name, "edges", "expected one entry per edge (" + std::to_string(topo.numEdges()) + ")");
  std::vector<std::int8_t> labels(topo.numHalfedges(), 0);
  auto labelOf = [&](int v, const Eigen::Vector3d& a, const std::string& path) {
    int best = 0;
    double bestDot = -2;
    for (int l = 0; l < 4; ++l) {
      const double d = labelSign(l) * fr[v].col(labelAxis(l)).dot(a);
      if (d > bestDot) {
        bestDot = d;
        best = l;
      }
    }
    if (bestDot < 1.0 - 1e-9) bad(name, path, "edge tangent is not an axis of the vertex frame");
    return static_cast<std::int8_t>(best);
  };
  for (size_t e = 0; e < edges.size(); ++e) {
    const std::string path = "edges[" + std::to_string(e) + "]";
    const json& ed = edges[e];
    const json& jv = member(ed, "v", name, path);
    const json& jw = member(ed, "w", name, path);
    if (!jv.is_number_integer() || !jw.is_number_integer()) bad(name, path, "v and w must be integers");
    const long long v = jv.get<long long>(), w = jw.get<long long>();
    if (v < 0 || w < 0 || v >= mesh.numVertices() || w >= mesh.numVertices())
      bad(name, path, "vertex index out of range");
    const int h = topo.findHalfedge(static_cast<int>(v), static_cast<int>(w));
    if (h < 0) bad(name, path, "no such edge in the faces");
    labels[h] =
        labelOf(static_cast<int>(v), vector3(member(ed, "a_vw", name, path), name, path + ".a_vw"), path + ".a_vw");
    labels[topo.twin(h)] =
        labelOf(static_cast<int>(w), vector3(member(ed, "a_wv", name, path), name, path + ".a_wv"), path + ".a_wv");
  }
  return casFromFrames(mesh, fr, labels, doc.contains("patches"));
}

CyclidicCas readCasJson(const std::string& path) {
  const json doc = readJsonFile(path);
  return casFromJson(doc, path);
}

} // namespace dupin
