#include "cas/cyclidic_cas.h"

#include "common/error.h"
#include "mesh/vertex_normals.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace dupin {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

std::string formatDouble(double x) {
  std::ostringstream s;
  s.precision(3);
  s << x;
  return s.str();
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kRadToDeg;
}
} // namespace

CyclidePatch buildFacePatch(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<Frame>& frames,
                            const std::vector<std::int8_t>& labels, int f) {
  const int h0 = topo.faceHalfedge(f);
  const int h1 = topo.next(h0);
  const int v0 = topo.origin(h0), v1 = topo.target(h0), v2 = topo.target(h1), v3 = topo.origin(topo.prev(h0));
  const auto& p = mesh.vertices;
  const int l0 = labels[h0];
  const int l1 = rotateLabel(l0, 1);
  const Frame& f0 = frames[v0];
  const Eigen::Vector3d a01 = labelSign(l0) * f0.col(labelAxis(l0));
  const Eigen::Vector3d a03 = labelSign(l1) * f0.col(labelAxis(l1));
  const Frame f1 = transportFrame(p[v0], p[v1], f0, labelAxis(l0));
  const Eigen::Vector3d a12 = labelSign(l1) * f1.col(labelAxis(l1));
  return CyclidePatch(p[v0], p[v1], p[v2], p[v3], a01, a03, a12);
}

CasMetrics computeCasMetrics(const CyclidicCas& cas, const MeshTopology& topo) {
  CasMetrics m;
  const auto& p = cas.mesh.vertices;
  m.numVertices = cas.mesh.numVertices();
  m.numFaces = cas.mesh.numFaces();
  m.numEdges = topo.numEdges();
  const CircularityReport circ = measureCircularity(cas.mesh);
  m.diagonal = circ.diagonal;
  m.maxCircularity = circ.maxRelative;
  m.worstCircularFace = circ.worstFace;
  m.numSingularVertices = static_cast<int>(topo.singularQuadVertices().size());
  for (const CasEdge& e : cas.edges) {
    const Eigen::Vector3d& nv = cas.frames[e.v].col(2);
    const Eigen::Vector3d& nw = cas.frames[e.w].col(2);
    m.sCons = std::max(m.sCons, (reflectInBisector(p[e.v], p[e.w], e.avw) - e.awv).norm());
    m.sSymm = std::max(m.sSymm, (reflectInBisector(p[e.v], p[e.w], nv) - nw).norm());
    m.sPl = std::max({m.sPl, std::abs(90.0 - angleDeg(e.avw, nv)), std::abs(90.0 - angleDeg(e.awv, nw))});
    if (e.avw.dot(p[e.w] - p[e.v]) <= 0.0) ++m.numLongArcs;
  }
  // s_ang: consecutive edges around a vertex that share a face must meet at 90°.
  for (int v = 0; v < topo.numVertices(); ++v) {
    const auto& fan = topo.fan(v);
    for (size_t i = 0; i + 1 < fan.size() + (topo.isBoundaryVertex(v) ? 0 : 1); ++i) {
      const int h = fan[i], g = fan[(i + 1) % fan.size()];
      const Eigen::Vector3d a =
          cas.edges[topo.edge(h)].v == v ? cas.edges[topo.edge(h)].avw : cas.edges[topo.edge(h)].awv;
      const Eigen::Vector3d b =
          cas.edges[topo.edge(g)].v == v ? cas.edges[topo.edge(g)].avw : cas.edges[topo.edge(g)].awv;
      m.sAng = std::max(m.sAng, std::abs(a.dot(b)));
    }
  }
  const std::vector<Eigen::Vector3d> normals = vertexNormals(cas.mesh);
  double sum = 0;
  int count = 0;
  for (int v = 0; v < m.numVertices; ++v) {
    if (normals[v].squaredNorm() == 0.0) continue;
    const double a = angleDeg(cas.frames[v].col(2), normals[v]);
    m.maxNormalDeviationDeg = std::max(m.maxNormalDeviationDeg, a);
    sum += a;
    ++count;
  }
  m.meanNormalDeviationDeg = count ? sum / count : 0.0;
  m.holonomyFace = cas.holonomy.maxFace;
  m.holonomyCycle = cas.holonomy.maxCycle;
  m.holonomySingular = cas.holonomy.maxSingular;
  m.labelSeamEdges = cas.holonomy.labelSeamEdges;
  for (const auto& patch : cas.patches) {
    m.maxPatchPurity = std::max(m.maxPatchPurity, patch.purityError());
    m.maxPatchOrthogonalityError = std::max(m.maxPatchOrthogonalityError, patch.orthogonalityError(4));
    if (patch.usedUmbilicFallback()) ++m.numUmbilicPatches;
    if (patch.umbilicRootNotFound()) ++m.numUmbilicRootsNotFound;
  }
  if (!cas.patches.empty()) {
    const std::vector<double> mismatch = patchSideMismatch(cas, topo);
    for (int e = 0; e < topo.numEdges(); ++e) {
      if (mismatch[e] > m.maxPatchSideMismatch) {
        m.maxPatchSideMismatch = mismatch[e];
        m.worstTornEdge = mismatch[e] > kTornEdgeTolerance ? e : m.worstTornEdge;
      }
      if (mismatch[e] > kTornEdgeTolerance) m.tornEdges.push_back(e);
    }
    m.numTornEdges = static_cast<int>(m.tornEdges.size());
  }
  return m;
}

std::vector<double> patchSideMismatch(const CyclidicCas& cas, const MeshTopology& topo) {
  std::vector<double> out(topo.numEdges(), 0.0);
  // The stored start tangent of halfedge v -> w.
  auto stored = [&](int v, int w) -> Eigen::Vector3d {
    const int h = topo.findHalfedge(v, w);
    const CasEdge& e = cas.edges[topo.edge(h)];
    return e.v == v ? e.avw : e.awv;
  };
  auto compare = [&](int v, int w, const Eigen::Vector3d& derivative) {
    const double len = derivative.norm();
    const int e = topo.edge(topo.findHalfedge(v, w));
    // A vanishing derivative (a corner weight of zero) has no direction: compare nothing there.
    if (!(len > 0.0) || !std::isfinite(len)) return;
    out[e] = std::max(out[e], (derivative / len - stored(v, w)).norm());
  };
  for (int f = 0; f < cas.mesh.numFaces(); ++f) {
    const auto& q = cas.mesh.faces[f];
    const CyclidePatch& patch = cas.patches[f];
    Eigen::Vector3d p, fu, fv;
    patch.evaluate(0, 0, &p, &fu, &fv);
    compare(q[0], q[1], fu);
    compare(q[0], q[3], fv);
    patch.evaluate(1, 0, &p, &fu, &fv);
    compare(q[1], q[0], -fu);
    compare(q[1], q[2], fv);
    patch.evaluate(1, 1, &p, &fu, &fv);
    compare(q[2], q[3], -fu);
    compare(q[2], q[1], -fv);
    patch.evaluate(0, 1, &p, &fu, &fv);
    compare(q[3], q[2], fu);
    compare(q[3], q[0], -fv);
  }
  return out;
}

CyclidicCas casFromFrames(const PolygonMesh& mesh, const std::vector<Frame>& frames,
                          const std::vector<std::int8_t>& labels, bool buildPatches) {
  const MeshTopology topo(mesh);
  CyclidicCas cas;
  cas.mesh = mesh;
  cas.frames = frames;
  cas.labels = labels;
  FrameField field;
  field.frames = frames;
  field.labels = labels;
  field.parent.assign(mesh.vertices.size(), -1);
  cas.holonomy = checkHolonomy(mesh, topo, field);
  cas.edges.resize(topo.numEdges());
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e;
    cas.edges[e] = {topo.origin(h), topo.target(h), field.tangent(topo, h), field.tangent(topo, topo.twin(h))};
  }
  if (buildPatches) {
    cas.patches.reserve(mesh.faces.size());
    for (int f = 0; f < mesh.numFaces(); ++f) cas.patches.push_back(buildFacePatch(mesh, topo, frames, labels, f));
  }
  cas.metrics = computeCasMetrics(cas, topo);
  return cas;
}

CyclidicCas buildCyclidicCas(const PolygonMesh& input, const CasOptions& options, const std::string& file,
                             const LogFn& log) {
  MeshRequirements req;
  req.faceSize = 4;
  validateMesh(input, req, file);
  PolygonMesh mesh = input;
  {
    const PolygonMesh before = mesh;
    if (!orientFacesConsistently(mesh)) throw InputError(file, "the mesh is not orientable");
    if (mesh.faces != before.faces) logMessage(log, LogLevel::Warning, "faces were reoriented consistently");
  }
  const MeshTopology topo(mesh, file);
  const CircularityReport circ = measureCircularity(mesh);
  logMessage(log, LogLevel::Debug,
             "circularity: worst face " + std::to_string(circ.worstFace) + ", residual " +
                 formatDouble(circ.maxRelative) + " of the bounding-box diagonal");
  if (circ.maxRelative > options.tolerance) {
    throw InputError(file, "face " + std::to_string(circ.worstFace) + " is not circular: its residual is " +
                               formatDouble(circ.maxRelative) + " of the bounding-box diagonal (tolerance " +
                               formatDouble(options.tolerance) +
                               "); a cyclidic CAS needs a circular mesh (raise --tolerance or circularize it first)");
  }
  const std::vector<int> roots = chooseRoots(mesh, topo);
  std::vector<Frame> start = options.startFrames == StartFrameChoice::MeshNormals
                                 ? meshNormalStartFrames(mesh, topo, roots)
                                 : bestStartFrames(mesh, topo, roots);
  if (options.reference) {
    const ReferenceFrameResult fit = referenceStartFrames(mesh, topo, roots, start, *options.reference);
    logMessage(log, LogLevel::Debug,
               "start frames for the reference: rms residual " + formatDouble(fit.initialRms) + " -> " +
                   formatDouble(fit.finalRms) + " in " + std::to_string(fit.iterations) + " iterations (" +
                   std::to_string(fit.numVertexSamples) + " vertices, " + std::to_string(fit.numEdgeSamples) +
                   " arcs, " + std::to_string(fit.numFaceSamples) + " patches sampled)");
    start = fit.startFrames;
  }
  const FrameField field = propagateFrames(mesh, topo, roots, start);

  CyclidicCas cas;
  cas.mesh = std::move(mesh);
  cas.frames = field.frames;
  cas.labels = field.labels;
  cas.holonomy = checkHolonomy(cas.mesh, topo, field);
  cas.edges.resize(topo.numEdges());
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e;
    cas.edges[e] = {topo.origin(h), topo.target(h), field.tangent(topo, h), field.tangent(topo, topo.twin(h))};
  }
  if (options.buildPatches) {
    cas.patches.reserve(cas.mesh.faces.size());
    for (int f = 0; f < cas.mesh.numFaces(); ++f)
      cas.patches.push_back(buildFacePatch(cas.mesh, topo, cas.frames, cas.labels, f));
  }
  cas.metrics = computeCasMetrics(cas, topo);
  const auto& h = cas.holonomy;
  if (!h.singular.empty())
    logMessage(log, LogLevel::Warning,
               std::to_string(h.singular.size()) +
                   " singular vertices (valence != 4): the frames turn by a quarter "
                   "turn around each; " +
                   std::to_string(h.labelSeamEdges) + " edges lie on the seams");
  if (h.maxCycle > 1e-9)
    logMessage(log, LogLevel::Warning,
               "frames do not close up around a loop through edge " + std::to_string(h.worstCycleEdge) + " (mismatch " +
                   formatDouble(h.maxCycle) + "): holonomy of a non-contractible loop");
  if (!options.allowTornEdges) refuseTornEdges(cas, file);
  return cas;
}

namespace {
/// What explains the torn edges of a structure, most specific first.
std::vector<std::string> tornEdgeCauses(const CyclidicCas& cas) {
  const CasMetrics& m = cas.metrics;
  const HolonomyReport& h = cas.holonomy;
  std::vector<std::string> out;
  std::vector<const HolonomyReport::SingularVertex*> interior;
  for (const auto& sv : h.singular)
    if (!sv.boundary) interior.push_back(&sv);
  if (!interior.empty()) {
    std::ostringstream s;
    s << "a cyclidic CAS cannot close around the singular vertices";
    for (size_t i = 0; i < interior.size() && i < 8; ++i)
      s << " " << interior[i]->vertex << " (valence " << interior[i]->valence << ")";
    s << " - its arcs there must meet at right angles";
    out.push_back(s.str());
  }
  // A frame mismatch explains a tangent mismatch of about its size.
  if (h.maxFace > 0.1 * m.maxPatchSideMismatch)
    out.push_back("face " + std::to_string(h.worstFace) + " is not exactly circular (its frames close up to " +
                  formatDouble(h.maxFace) + ")");
  if (h.maxCycle > 0.1 * m.maxPatchSideMismatch)
    out.push_back("the frames do not close up around a loop (holonomy " + formatDouble(h.maxCycle) + " at edge " +
                  std::to_string(h.worstCycleEdge) + ")");
  if (m.maxPatchSideMismatch > 1.9 || out.empty())
    out.push_back("patches run along the other arc of an edge's circle (arcs that turn the long way; " +
                  std::to_string(m.numLongArcs) + " arcs of 180 deg or more)");
  return out;
}
} // namespace
std::string describeTornEdges(const CyclidicCas& cas) {
  const CasMetrics& m = cas.metrics;
  if (m.numTornEdges == 0) return "";
  std::ostringstream msg;
  msg << m.numTornEdges << " edges are torn: the patches on either side of edge " << m.worstTornEdge << " (vertices "
      << cas.edges[m.worstTornEdge].v << "-" << cas.edges[m.worstTornEdge].w << ") leave it "
      << formatDouble(2.0 * std::asin(std::min(1.0, m.maxPatchSideMismatch / 2.0)) * kRadToDeg)
      << " deg apart, so they meet in two different curves (edges";
  for (size_t i = 0; i < m.tornEdges.size() && i < 8; ++i) msg << " " << m.tornEdges[i];
  if (m.tornEdges.size() > 8) msg << " ...";
  msg << ")";
  for (const std::string& cause : tornEdgeCauses(cas)) msg << "; " << cause;
  return msg.str();
}

void refuseTornEdges(const CyclidicCas& cas, const std::string& file) {
  if (cas.metrics.numTornEdges == 0) return;
  const HolonomyReport& h = cas.holonomy;
  const double mismatch = cas.metrics.maxPatchSideMismatch;
  std::string advice;
  if (std::any_of(h.singular.begin(), h.singular.end(), [](const auto& s) { return !s.boundary; }))
    advice += "use a net without interior vertices of valence 3 or 5 (or split it there), ";
  if (h.maxFace > 0.1 * mismatch) advice += "make the faces circular (dupin circularize, a smaller --tolerance), ";
  if (h.maxCycle > 0.1 * mismatch) advice += "cut the ring open along a row of edges, ";
  if (advice.empty() || mismatch > 1.9) advice += "fit the net to its surface (dupin fit --type cyclidic), ";
  throw ComputationError((file.empty() ? std::string() : file + ": ") + describeTornEdges(cas) + ". To fix it, " +
                         advice +
                         "or pass --allow-torn-edges to write it anyway with the torn edges listed in cas.json");
}

CyclidicCas offsetCas(const CyclidicCas& cas, double distance) {
  PolygonMesh mesh = cas.mesh;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) mesh.vertices[v] += distance * cas.frames[v].col(2);
  return casFromFrames(mesh, cas.frames, cas.labels, !cas.patches.empty());
}

} // namespace dupin
