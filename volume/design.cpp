#include "volume/design.h"

#include "common/format.h"

#include "common/error.h"
#include "common/expression.h"
#include "common/json_file.h"
#include "common/units.h"
#include "mesh/mesh_topology.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <set>
#include <sstream>

namespace dupin {

namespace {
using nlohmann::json;

[[noreturn]] void bad(const std::string& file, const std::string& key, const std::string& what) {
  throw InputError(file, (key.empty() ? std::string("top level: ") : "key '" + key + "': ") + what);
}

void allowOnly(const json& obj, const std::set<std::string>& keys, const std::string& file, const std::string& path) {
  if (!obj.is_object()) bad(file, path, "expected an object");
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (!keys.count(it.key())) {
      std::string allowed;
      for (const auto& k : keys) allowed += (allowed.empty() ? "" : ", ") + k;
      bad(file, (path.empty() ? "" : path + ".") + it.key(), "unknown key (allowed: " + allowed + ")");
    }
}

double number(const json& j, const std::string& file, const std::string& key) {
  if (!j.is_number()) bad(file, key, "expected a number, found " + std::string(j.type_name()));
  const double x = j.get<double>();
  if (!std::isfinite(x)) bad(file, key, "not finite");
  return x;
}

int integer(const json& j, const std::string& file, const std::string& key) {
  if (!j.is_number_integer()) bad(file, key, "expected an integer");
  // Compared as JSON numbers: get<int>() would wrap 4294967297 to 1.
  if (j < std::numeric_limits<int>::min() || j > std::numeric_limits<int>::max())
    bad(file, key, "integer out of range");
  return j.get<int>();
}

bool boolean(const json& j, const std::string& file, const std::string& key) {
  if (!j.is_boolean()) bad(file, key, "expected true or false");
  return j.get<bool>();
}

std::vector<double> numbers(const json& j, size_t count, const std::string& file, const std::string& key) {
  if (!j.is_array() || j.size() != count) bad(file, key, "expected " + std::to_string(count) + " numbers");
  std::vector<double> out;
  for (size_t i = 0; i < count; ++i) out.push_back(number(j[i], file, key + "[" + std::to_string(i) + "]"));
  return out;
}

std::string resolve(const std::string& folder, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() || folder.empty() ? path : (std::filesystem::path(folder) / p).string();
}
} // namespace

std::string LayerWish::describe() const {
  std::ostringstream s;
  switch (kind) {
  case Kind::Constant:
    s << "constant " << value;
    break;
  case Kind::Field:
    s << "per-vertex field";
    break;
  case Kind::Expression:
    s << "expression '" << expression << "'";
    break;
  case Kind::Bounds:
    s << "bounds [" << lower << ", " << upper << "]";
    break;
  }
  return s.str();
}

const std::vector<std::string>& thicknessVariables() {
  static const std::vector<std::string> vars = {"x", "y", "z", "r", "h", "k"};
  return vars;
}

std::vector<std::vector<double>> readThicknessField(const std::string& path, int numVertices, int layers) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open thickness field");
  std::vector<double> values;
  std::string text, token;
  int line = 0;
  while (std::getline(in, text)) {
    ++line;
    const auto hash = text.find('#');
    if (hash != std::string::npos) text.resize(hash);
    std::istringstream ls(text);
    while (ls >> token) {
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0')
        throw InputError(path, "line " + std::to_string(line) + ": not a number: '" + token + "'");
      if (!std::isfinite(v) || !(v > 0))
        throw InputError(path, "line " + std::to_string(line) + ": thickness must be a positive finite number");
      values.push_back(v);
      if (values.size() > static_cast<size_t>(numVertices) * layers) break;
    }
  }
  std::vector<std::vector<double>> out(layers);
  if (static_cast<int>(values.size()) == numVertices) {
    for (auto& l : out) l = values;
  } else if (values.size() == static_cast<size_t>(numVertices) * layers) {
    for (int v = 0; v < numVertices; ++v)
      for (int k = 0; k < layers; ++k) out[k].push_back(values[static_cast<size_t>(v) * layers + k]);
  } else {
    throw InputError(
        path, "expected " + std::to_string(numVertices) + " values (one per vertex) or " +
                  std::to_string(numVertices * layers) + " (one per vertex and layer), found " +
                  (values.size() > static_cast<size_t>(numVertices) * layers ? "more" : std::to_string(values.size())));
  }
  return out;
}

std::vector<LayerWish> parseLayerWishes(const json& layers, const std::string& file, const std::string& folder,
                                        int numVertices) {
  if (!layers.is_array() || layers.empty()) bad(file, "layers", "expected a non-empty array of layer descriptions");
  std::vector<LayerWish> out;
  for (size_t k = 0; k < layers.size(); ++k) {
    const json& l = layers[k];
    const std::string key = "layers[" + std::to_string(k) + "]";
    allowOnly(l, {"thickness", "thickness_field", "min", "max"}, file, key);
    LayerWish w;
    w.source = file;
    if (l.contains("thickness")) {
      const json& t = l["thickness"];
      if (t.is_number()) {
        w.value = number(t, file, key + ".thickness");
        if (!(w.value > 0)) bad(file, key + ".thickness", "must be positive");
      } else if (t.is_string()) {
        w.kind = LayerWish::Kind::Expression;
        w.expression = t.get<std::string>();
        try {
          Expression(w.expression, thicknessVariables(), file); // validate now
        } catch (const InputError& e) {
          bad(file, key + ".thickness", e.reason()); // file() is the file alone (found by fuzzing)
        }
      } else {
        bad(file, key + ".thickness", "expected a number or an expression string");
      }
    } else if (l.contains("thickness_field")) {
      if (!l["thickness_field"].is_string()) bad(file, key + ".thickness_field", "expected a file name");
      w.kind = LayerWish::Kind::Field;
      w.field = readThicknessField(resolve(folder, l["thickness_field"].get<std::string>()), numVertices, 1)[0];
    } else if (l.contains("min") && l.contains("max")) {
      w.kind = LayerWish::Kind::Bounds;
      w.lower = number(l["min"], file, key + ".min");
      w.upper = number(l["max"], file, key + ".max");
      if (!(w.lower > 0) || !(w.upper >= w.lower)) bad(file, key, "need 0 < min <= max");
    } else {
      bad(file, key, "give 'thickness', 'thickness_field', or both 'min' and 'max'");
    }
    out.push_back(std::move(w));
  }
  return out;
}

ThicknessTarget thicknessTargets(const LayerWish& w, const std::vector<Eigen::Vector3d>& below, double zmin,
                                 int layer) {
  const int n = static_cast<int>(below.size());
  ThicknessTarget target;
  switch (w.kind) {
  case LayerWish::Kind::Constant:
    target.target.assign(n, w.value);
    break;
  case LayerWish::Kind::Field:
    target.target = w.field;
    break;
  case LayerWish::Kind::Bounds:
    target.lower.assign(n, w.lower);
    target.upper.assign(n, w.upper);
    break;
  case LayerWish::Kind::Expression: {
    const Expression e(w.expression, thicknessVariables(), w.source);
    for (const auto& p : below) {
      const double t = e.evaluate({p.x(), p.y(), p.z(), std::hypot(p.x(), p.y()), p.z() - zmin, double(layer)});
      if (!std::isfinite(t) || !(t > 0))
        throw InputError(w.source, "layer " + std::to_string(layer + 1) + ": expression '" + w.expression +
                                       "' gives a " + (std::isfinite(t) ? "non-positive" : "non-finite") +
                                       " thickness " + formatShort(t) + " at (" + formatShort(p.x()) + ", " +
                                       formatShort(p.y()) + ", " + formatShort(p.z()) + ")");
      target.target.push_back(t);
    }
    break;
  }
  }
  if (static_cast<int>(target.target.size()) != n && !target.target.empty())
    throw InputError(w.source, "thickness field has the wrong number of values");
  return target;
}

namespace {
/// The wishes inside the cells of layer `layer` over `below` (issue 13): at the centre of every
/// cell and the midpoint of every edge (once). An expression is evaluated where the sample's vertical line leaves the
/// layer below; per-vertex thicknesses say nothing about the inside of a cell except that it should
/// stay within the values at its corners (bounds); bounds hold inside as at the vertices.
void addInteriorWishes(ThicknessTarget& target, const LayerWish& w, const CyclidicCas& cas, const MeshTopology& topo,
                       const std::vector<Eigen::Vector3d>& below, const std::vector<Frame>& frames, double zmin,
                       int layer) {
  if (w.kind == LayerWish::Kind::Constant) return; // an exact offset: as thick inside as at its corners
  // (u, v) of the centre and of the mid-edges, each edge's once (from the first cell that has it);
  // the mid-edge sample of (fv[a], fv[b]).
  static const std::array<std::pair<double, double>, 4> kMidEdges = {{{0.5, 0.0}, {1.0, 0.5}, {0.5, 1.0}, {0.0, 0.5}}};
  std::set<std::pair<int, int>> sampledEdges;
  std::unique_ptr<Expression> e;
  if (w.kind == LayerWish::Kind::Expression)
    e = std::make_unique<Expression>(w.expression, thicknessVariables(), w.source);
  for (int f = 0; f < cas.mesh.numFaces(); ++f) {
    const auto& fv = cas.mesh.faces[f];
    if (fv.size() != 4) continue;
    LayerCell cell;
    cell.corners = {fv[0], fv[1], fv[3], fv[2]};
    const int l0 = cas.labels[topo.faceHalfedge(f)], l1 = rotateLabel(l0, 1);
    const Frame& f0 = frames[fv[0]];
    cell.t1 = labelSign(l0) * f0.col(labelAxis(l0));
    cell.t2 = labelSign(l1) * f0.col(labelAxis(l1));
    cell.t3 = f0.col(2);
    const int c = static_cast<int>(target.cells.size());
    target.cells.push_back(cell);
    std::array<double, 4> lo, hi;
    for (int k = 0; k < 4; ++k) {
      const int v = cell.corners[k];
      lo[k] = target.target.empty() ? target.lower[v] : target.target[v];
      hi[k] = target.target.empty() ? target.upper[v] : target.target[v];
    }
    // The bottom face does not depend on the top corners: any top gives the sample points.
    std::unique_ptr<CyclidicCell> bottom;
    if (e) {
      std::array<Eigen::Vector3d, 8> corners;
      for (int k = 0; k < 4; ++k) {
        corners[k] = below[cell.corners[k]];
        corners[k + 4] = below[cell.corners[k]] + hi[k] * frames[cell.corners[k]].col(2);
      }
      bottom = std::make_unique<CyclidicCell>(corners, cell.t1, cell.t2, cell.t3);
    }
    std::vector<std::pair<double, double>> samples = {{0.5, 0.5}};
    for (int k = 0; k < 4; ++k) // the edges fv[k] -> fv[k+1] lie at v = 0, u = 1, v = 1, u = 0
      if (sampledEdges.insert(std::minmax(fv[k], fv[(k + 1) % 4])).second) samples.push_back(kMidEdges[k]);
    for (const auto& [u, v] : samples) {
      InteriorWish iw;
      iw.cell = c;
      iw.u = u;
      iw.v = v;
      if (e) {
        const Eigen::Vector3d p = bottom->point(u, v, 0.0);
        const double t = e->evaluate({p.x(), p.y(), p.z(), std::hypot(p.x(), p.y()), p.z() - zmin, double(layer)});
        if (!std::isfinite(t) || !(t > 0))
          throw InputError(w.source, "layer " + std::to_string(layer + 1) + ": expression '" + w.expression +
                                         "' gives a " + (std::isfinite(t) ? "non-positive" : "non-finite") +
                                         " thickness " + formatShort(t) + " inside the cell over face " +
                                         std::to_string(f) + ", at (" + formatShort(p.x()) + ", " + formatShort(p.y()) +
                                         ", " + formatShort(p.z()) + ")");
        iw.target = t;
      } else {
        iw.lower = *std::min_element(lo.begin(), lo.end());
        iw.upper = *std::max_element(hi.begin(), hi.end());
      }
      target.interior.push_back(iw);
    }
  }
}
} // namespace

json LayerReport::toJson() const {
  return json{{"layer", layer},
              {"wish", wish},
              {"method", method},
              {"parameters", parameters},
              {"iterations", iterations},
              {"max_circularity", maxCircularity},
              {"max_thickness_error", maxThicknessError},
              {"rms_thickness_error", rmsThicknessError},
              {"max_interior_thickness_error", maxInteriorThicknessError},
              {"worst_vertex", worstVertex}};
}

VolumeStructure buildLayeredStructure(const CyclidicCas& cas, const std::vector<LayerWish>& wishes,
                                      const StackOptions& options, std::vector<LayerReport>* reports) {
  const int n = cas.mesh.numVertices();
  const MeshTopology topo(cas.mesh);
  double zmin = INFINITY;
  for (const auto& p : cas.mesh.vertices) zmin = std::min(zmin, p.z());
  const double diagonal = boundingBoxDiagonal(cas.mesh.vertices);
  constexpr double kMaxRelativeThickness = 1e6;
  std::vector<std::vector<Eigen::Vector3d>> layers;
  PolygonMesh below = cas.mesh;
  std::vector<Frame> frames = cas.frames;
  double maxErr = 0, sumSq = 0;
  std::vector<ThicknessTarget> targets;
  std::vector<std::vector<int>> offVertices(wishes.size()); // vertices off their wish, per layer
  for (size_t k = 0; k < wishes.size(); ++k) {
    const auto t0 = std::chrono::steady_clock::now();
    const LayerWish& w = wishes[k];
    ThicknessTarget target = thicknessTargets(w, below.vertices, zmin, static_cast<int>(k));
    addInteriorWishes(target, w, cas, topo, below.vertices, frames, zmin, static_cast<int>(k));
    targets.push_back(target);
    // Far beyond any fold; the coordinates would overflow in the cell geometry (squares of lengths).
    const double largest =
        std::max(target.target.empty() ? 0.0 : *std::max_element(target.target.begin(), target.target.end()),
                 target.upper.empty() ? 0.0 : *std::max_element(target.upper.begin(), target.upper.end()));
    if (largest > kMaxRelativeThickness * diagonal)
      throw InputError(w.source, "layer " + std::to_string(k + 1) + ": thickness " + formatShort(largest) +
                                     " is absurd (more than " + formatShort(kMaxRelativeThickness) +
                                     " times the bounding-box diagonal " + formatShort(diagonal) + " of the CAS)");
    double mean = 0;
    for (int v = 0; v < n; ++v)
      mean += (target.target.empty() ? 0.5 * (target.lower[v] + target.upper[v]) : target.target[v]) / n;
    if (diagonal > 0 &&
        (mean < options.minRelativeThickness * diagonal || mean > options.maxRelativeThickness * diagonal))
      logMessage(options.log, LogLevel::Warning,
                 "layer " + std::to_string(k + 1) + ": a thickness of " + formatLength(mean, options.units) + " is " +
                     formatShort(mean / diagonal) + " of the size of the structure (bounding-box diagonal " +
                     formatLength(diagonal, options.units) + "; expected " + formatShort(options.minRelativeThickness) +
                     " .. " + formatShort(options.maxRelativeThickness) + "): " +
                     (options.units.empty() ? "are the thickness and the model in the same units? (say which with "
                                              "\"units\" in the design or --units)"
                                            : "are the model's coordinates really in " + options.units + "?"));
    std::vector<Eigen::Vector3d> initial(n);
    for (int v = 0; v < n; ++v) initial[v] = below.vertices[v] + mean * frames[v].col(2);
    LayerReport rep;
    rep.layer = static_cast<int>(k) + 1;
    rep.wish = w.describe();
    std::vector<Eigen::Vector3d> layer;
    if (w.kind == LayerWish::Kind::Constant) {
      layer = initial; // exact constant-distance offset of the layer below
      rep.method = "constant-distance offset (exact)";
    } else {
      logMessage(options.log, LogLevel::Info, "layer " + std::to_string(k + 1) + ": solving for " + w.describe());
      ConstrainedLayerOptions lo;
      lo.tolerance = options.tolerance;
      lo.log = options.log;
      ThicknessTarget vertexWishes;
      if (!options.interiorWishes) { // the solve sees the vertices only; the interior is still measured
        vertexWishes = target;
        vertexWishes.cells.clear();
        vertexWishes.interior.clear();
      }
      const LayerSolveResult r = solveLayer(below, topo, initial, options.interiorWishes ? target : vertexWishes, lo);
      rep.method = r.method;
      rep.parameters = r.numParameters;
      rep.iterations = r.iterations;
      rep.maxCircularity = r.maxCircularity;
      rep.maxInteriorThicknessError = options.interiorWishes
                                          ? r.maxInteriorThicknessError
                                          : maxInteriorThicknessError(below.vertices, r.layer, target);
      if (r.maxCircularity > options.tolerance)
        throw ComputationError("layer " + std::to_string(k + 1) + ": could not make every face circular (residual " +
                               formatShort(r.maxCircularity) + " > tolerance " + formatShort(options.tolerance) + ")");
      if (r.slid)
        throw ComputationError("layer " + std::to_string(k + 1) + ": " + r.message + "; ask for a smoother thickness");
      layer = r.layer;
    }
    double lsum = 0;
    for (int v = 0; v < n; ++v) {
      const double e = std::abs(target.residual(v, (layer[v] - below.vertices[v]).norm()));
      const double scale = target.target.empty() ? target.upper[v] : target.target[v];
      if (e > options.thicknessTolerance * scale) offVertices[k].push_back(v);
      if (e > rep.maxThicknessError) rep.worstVertex = v;
      rep.maxThicknessError = std::max(rep.maxThicknessError, e);
      lsum += e * e;
    }
    rep.rmsThicknessError = std::sqrt(lsum / n);
    rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    maxErr = std::max(maxErr, rep.maxThicknessError);
    sumSq += lsum;
    logMessage(options.log, LogLevel::Info,
               "layer " + std::to_string(k + 1) + ": " + rep.method + ", thickness error max " +
                   formatShort(rep.maxThicknessError) + ", rms " + formatShort(rep.rmsThicknessError) +
                   (target.interior.empty() ? std::string()
                                            : ", inside the cells max " + formatShort(rep.maxInteriorThicknessError)) +
                   " (" + formatShort(rep.seconds) + " s)");
    if (rep.maxThicknessError > 0.01 * mean)
      logMessage(options.log, LogLevel::Warning,
                 "layer " + std::to_string(k + 1) + ": the wish cannot be met exactly by a circular layer: error " +
                     formatShort(rep.maxThicknessError) + " at vertex " + std::to_string(rep.worstVertex));
    if (reports) reports->push_back(rep);
    for (int v = 0; v < n; ++v) frames[v] = transportFrame(below.vertices[v], layer[v], frames[v], 2);
    below.vertices = layer;
    layers.push_back(std::move(layer));
  }
  VolumeStructure vol = buildVolumeStructure(cas, layers);
  computeVolumeMetrics(vol);
  // Never return an invalid structure: no cell may fold (a Jacobian <= 0 anywhere inside, not only
  // a negative volume) or pinch (thinner inside than kPinchRatio of its corner thickness).
  const int nf = vol.numBaseFaces();
  const double pinchRatio = options.minThicknessRatio;
  std::vector<int> folded, pinched;
  for (size_t c = 0; c < vol.cellMetrics.size(); ++c) {
    const CellMetrics& cm = vol.cellMetrics[c];
    if (cm.folded())
      folded.push_back(static_cast<int>(c));
    else if (cm.thickness > 0 && cm.minThickness < pinchRatio * cm.thickness)
      pinched.push_back(static_cast<int>(c));
  }
  auto cellList = [&](const std::vector<int>& cells, int layer) {
    std::string s;
    int shown = 0, total = 0;
    for (int c : cells) {
      if (layer >= 0 && c / nf != layer) continue;
      ++total;
      if (shown < 5) s += (shown++ ? ", " : "") + std::to_string(c % nf);
    }
    if (total > shown) s += ", ... (" + std::to_string(total) + " cells)";
    return s;
  };
  auto layerRange = [&](int layer) {
    return formatLength(vol.metrics.layerThicknessMin[layer], options.units) + " .. " +
           formatLength(vol.metrics.layerThicknessMax[layer], options.units);
  };
  if (!folded.empty()) {
    // Who is to blame? A cell of the first layer that folds even over a hair-thin exact offset
    // (1e-4 diagonals) is folded by its CAS patch (a wild arc, a crossed face), at any thickness.
    std::vector<int> foldedByCas;
    if (folded.front() < nf) {
      std::vector<Eigen::Vector3d> thin(n);
      for (int v = 0; v < n; ++v) thin[v] = cas.mesh.vertices[v] + 1e-4 * diagonal * cas.frames[v].col(2);
      VolumeStructure probe = buildVolumeStructure(cas, {thin});
      computeVolumeMetrics(probe);
      for (int c : folded)
        if (c < nf && probe.cellMetrics[c].folded()) foldedByCas.push_back(c);
    }
    if (!foldedByCas.empty())
      throw ComputationError(
          "the cyclidic CAS" + (options.casSource.empty() ? std::string() : " of " + options.casSource) +
          " cannot carry layers: the cells over face(s) " + cellList(foldedByCas, 0) +
          " fold at any thickness (even at " + formatLength(1e-4 * diagonal, options.units) +
          "), so the thickness is not the cause: " +
          (cas.metrics.numLongArcs > 0
               ? "the CAS has " + std::to_string(cas.metrics.numLongArcs) + " arcs of 180 degrees or more and "
               : std::string()) +
          "its patches fold (a crossed face or wild arcs): the base mesh is not a fair circular mesh");
    const int c = folded.front(), layer = c / nf;
    const CellMetrics& cm = vol.cellMetrics[c];
    const std::string what = "layer " + std::to_string(layer + 1) + ": the cells over face(s) " +
                             cellList(folded, layer) + " fold inside (Jacobian ratio " +
                             formatShort(cm.minJacobianRatio) + ", volume " + formatShort(cm.volume) +
                             "; thickness across the layer's cells " + layerRange(layer) + ")";
    // A constant layer is an exact offset: it folds only when it is thicker than a radius of
    // curvature of the layer below (bad input). A solved layer is judged against the exact offset
    // at its mean thickness: if that folds there too, the thickness is too large (bad input);
    // if not, no circular layer near the wish is a valid offset (the computation cannot meet it).
    bool offsetFolds = wishes[layer].kind == LayerWish::Kind::Constant;
    if (!offsetFolds) {
      double mean = 0;
      for (int v = 0; v < n; ++v)
        mean += (vol.vertices[vol.vertexIndex(layer + 1, v)] - vol.vertices[vol.vertexIndex(layer, v)]).norm() / n;
      std::vector<std::vector<Eigen::Vector3d>> probeLayers(layers.begin(), layers.begin() + layer);
      std::vector<Eigen::Vector3d> offset(n);
      for (int v = 0; v < n; ++v) {
        const int i = vol.vertexIndex(layer, v);
        offset[v] = vol.vertices[i] + mean * vol.frames[i].col(2);
      }
      probeLayers.push_back(std::move(offset));
      VolumeStructure probe = buildVolumeStructure(cas, probeLayers);
      computeVolumeMetrics(probe);
      for (int f = 0; f < nf && !offsetFolds; ++f) offsetFolds = probe.cellMetrics[layer * nf + f].folded();
    }
    if (offsetFolds)
      throw InputError(wishes[layer].source, what + ": the layers fold (cells inverted); ask for thinner layers");
    throw ComputationError(what + ": no circular layer near the wish '" + wishes[layer].describe() +
                           "' is a valid offset here; ask for a smoother or more constant thickness");
  }
  if (!pinched.empty()) {
    const int c = pinched.front(), layer = c / nf;
    const CellMetrics& cm = vol.cellMetrics[c];
    throw ComputationError("layer " + std::to_string(layer + 1) + ": the cells over face(s) " +
                           cellList(pinched, layer) + " pinch: " + formatLength(cm.minThickness, options.units) +
                           " thick inside where their corners are " + formatLength(cm.thickness, options.units) +
                           " apart (less than " + formatShort(pinchRatio) + " of it); the layer reaches only " +
                           layerRange(layer) + " across its cells for the wish '" + wishes[layer].describe() +
                           "'; ask for a smoother thickness, or accept thinner cells with --min-thickness-ratio");
  }
  // Never a layer off its thickness: at the vertices, and across every cell (its vertical chords
  // on the sampling grid) against the smallest and largest wish at its corners.
  const double tol = options.thicknessTolerance;
  for (int layer = 0; layer < static_cast<int>(wishes.size()); ++layer) {
    const ThicknessTarget& t = targets[layer];
    std::vector<int> off;
    double worstRatio = 1.0, worstThickness = 0.0, worstLo = 0.0, worstHi = 0.0;
    for (int f = 0; f < nf; ++f) {
      const CellMetrics& cm = vol.cellMetrics[layer * nf + f];
      double lo = INFINITY, hi = 0.0;
      for (int v : cas.mesh.faces[f]) {
        lo = std::min(lo, t.target.empty() ? t.lower[v] : t.target[v]);
        hi = std::max(hi, t.target.empty() ? t.upper[v] : t.target[v]);
      }
      const double below = cm.minThickness / lo, above = cm.maxThickness / hi;
      if (below < 1.0 - tol || above > 1.0 + tol) {
        off.push_back(layer * nf + f);
        const double ratio = std::max(1.0 / below, above); // how far off, > 1
        if (ratio > worstRatio) {
          worstRatio = ratio;
          worstThickness = 1.0 / below > above ? cm.minThickness : cm.maxThickness;
          worstLo = lo;
          worstHi = hi;
        }
      }
    }
    const std::string what = "layer " + std::to_string(layer + 1) + " is off its thickness";
    const std::string relax =
        "; ask for a smoother thickness, or accept it with --thickness-tolerance (now " + formatShort(tol) + ")";
    if (!offVertices[layer].empty()) {
      const int v = offVertices[layer].front();
      throw ComputationError(what + ": at " + std::to_string(offVertices[layer].size()) + " vertices (first: vertex " +
                             std::to_string(v) + ") the layer misses the wish '" + wishes[layer].describe() +
                             "' by more than " + formatShort(100 * tol) + " %; it reaches " + layerRange(layer) +
                             relax);
    }
    if (!off.empty()) {
      std::ostringstream range;
      range << formatLength(worstLo, options.units);
      if (worstHi != worstLo) range << " .. " << formatLength(worstHi, options.units);
      throw ComputationError(what + ": the cells over face(s) " + cellList(off, layer) + " are " +
                             formatLength(worstThickness, options.units) +
                             " thick inside where their corners ask for " + range.str() + " (more than " +
                             formatShort(100 * tol) + " % off); the layer reaches " + layerRange(layer) +
                             " across its cells for the wish '" + wishes[layer].describe() + "'" + relax);
    }
  }
  vol.metrics.maxThicknessError = maxErr;
  vol.metrics.rmsThicknessError =
      n && !wishes.empty() ? std::sqrt(sumSq / (static_cast<double>(n) * wishes.size())) : 0.0;
  return vol;
}

CircularNetSpec circularNetSpecFromJson(const json& r, const std::string& file, const std::string& prefix) {
  allowOnly(r,
            {"kind", "rows", "cols", "azimuth", "closed", "radius", "height", "polar", "waist_radius", "waist_height",
             "shape", "z_range", "major_radius", "minor_radius", "tube", "mobius", "invert"},
            file, prefix);
  auto key = [&](const char* k) { return prefix + "." + k; };
  constexpr double kDeg = M_PI / 180.0;
  CircularNetSpec s;
  if (!r.contains("kind") || !r["kind"].is_string())
    bad(file, key("kind"), "expected one of dome, hyperboloid, torus, cyclide, sphere");
  try {
    s.kind = circularNetKindFromString(r["kind"].get<std::string>());
  } catch (const std::invalid_argument& e) {
    bad(file, key("kind"), e.what());
  }
  if (r.contains("rows")) s.m = integer(r["rows"], file, key("rows"));
  if (r.contains("cols")) s.n = integer(r["cols"], file, key("cols"));
  if (r.contains("azimuth")) {
    const auto a = numbers(r["azimuth"], 2, file, key("azimuth"));
    s.azimuth = {a[0] * kDeg, a[1] * kDeg};
  }
  if (r.contains("closed")) s.closed = boolean(r["closed"], file, key("closed"));
  const bool sphere = s.kind == CircularNetKind::Sphere;
  if (r.contains("radius")) {
    const double v = number(r["radius"], file, key("radius"));
    if (sphere)
      s.sphere.radius = v;
    else {
      s.dome.radius = v;
      if (!r.contains("height")) s.dome.height = v;
    }
  }
  if (r.contains("height")) s.dome.height = number(r["height"], file, key("height"));
  if (r.contains("polar")) {
    const auto a = numbers(r["polar"], 2, file, key("polar"));
    (sphere ? s.sphere.polar : s.dome.polar) = {a[0] * kDeg, a[1] * kDeg};
  }
  if (r.contains("waist_radius")) s.hyperboloid.waistRadius = number(r["waist_radius"], file, key("waist_radius"));
  if (r.contains("waist_height")) s.hyperboloid.waistHeight = number(r["waist_height"], file, key("waist_height"));
  if (r.contains("shape")) s.hyperboloid.shape = number(r["shape"], file, key("shape"));
  if (r.contains("z_range")) {
    const auto a = numbers(r["z_range"], 2, file, key("z_range"));
    s.hyperboloid.height = {a[0], a[1]};
  }
  if (r.contains("major_radius")) s.torus.majorRadius = number(r["major_radius"], file, key("major_radius"));
  if (r.contains("minor_radius")) s.torus.minorRadius = number(r["minor_radius"], file, key("minor_radius"));
  if (r.contains("tube")) {
    const auto a = numbers(r["tube"], 2, file, key("tube"));
    s.torus.tube = {a[0] * kDeg, a[1] * kDeg};
  }
  if (r.contains("mobius")) {
    const auto a = numbers(r["mobius"], 4, file, key("mobius"));
    s.cyclide.mobius = SphereInversion{Eigen::Vector3d(a[0], a[1], a[2]), a[3]};
  }
  if (r.contains("invert")) {
    const auto a = numbers(r["invert"], 4, file, key("invert"));
    s.inversion = SphereInversion{Eigen::Vector3d(a[0], a[1], a[2]), a[3]};
  }
  const std::string problem = s.validate();
  if (!problem.empty()) bad(file, prefix, problem);
  return s;
}

Design readDesign(const std::string& path, bool requireBase) {
  return designFromJson(readJsonFile(path), path, requireBase);
}

Design designFromJson(const json& doc, const std::string& path, bool requireBase) {
  Design d;
  d.file = path;
  d.folder = std::filesystem::path(path).parent_path().string();
  allowOnly(doc, {"name", "units", "base", "cas", "layers", "solver", "outputs"}, path, "");
  if (doc.contains("name")) {
    if (!doc["name"].is_string()) bad(path, "name", "expected a string");
    d.name = doc["name"].get<std::string>();
  }
  if (doc.contains("units")) {
    std::string all;
    for (const auto& u : lengthUnits()) all += (all.empty() ? "" : ", ") + u;
    if (!doc["units"].is_string() || !isLengthUnit(doc["units"].get<std::string>()))
      bad(path, "units", "expected the length unit of the coordinates: one of " + all);
    d.units = doc["units"].get<std::string>();
  }
  if (!doc.contains("base") && requireBase)
    bad(path, "base", "missing (give {\"mesh\": FILE}, {\"generate\": {...}} or {\"surface\": FILE, ...})");
  const json& base = doc.contains("base") ? doc["base"] : json::object({{"mesh", ""}});
  if (!base.is_object()) bad(path, "base", "expected an object");
  allowOnly(
      base,
      {"mesh", "generate", "surface", "spacing", "rows", "cols", "smoothing", "circularize_tolerance", "min_coverage"},
      path, "base");
  if (base.contains("mesh") + base.contains("generate") + base.contains("surface") != 1)
    bad(path, "base", "give exactly one of 'mesh', 'generate' and 'surface'");
  if (!base.contains("surface"))
    for (const char* key : {"spacing", "rows", "cols", "smoothing", "circularize_tolerance", "min_coverage"})
      if (base.contains(key)) bad(path, std::string("base.") + key, "only applies to a 'surface' base");
  if (base.contains("mesh")) {
    if (!base["mesh"].is_string()) bad(path, "base.mesh", "expected a file name");
    d.meshPath = resolve(d.folder, base["mesh"].get<std::string>());
  } else if (base.contains("generate")) {
    d.generate = circularNetSpecFromJson(base["generate"], path, "base.generate");
  } else {
    if (!base["surface"].is_string()) bad(path, "base.surface", "expected a file name");
    Design::SurfaceBase surface;
    surface.path = resolve(d.folder, base["surface"].get<std::string>());
    if (base.contains("spacing") == (base.contains("rows") || base.contains("cols")))
      bad(path, "base", "a surface base needs 'spacing', or 'rows' and 'cols'");
    if (base.contains("spacing")) {
      surface.network.spacing = number(base["spacing"], path, "base.spacing");
      if (!(surface.network.spacing > 0)) bad(path, "base.spacing", "must be a positive length");
    } else {
      if (!base.contains("rows") || !base.contains("cols")) bad(path, "base", "give both 'rows' and 'cols'");
      for (const char* key : {"rows", "cols"}) {
        const json& value = base[key];
        if (!value.is_number_integer() || value < 1 || value > 100000)
          bad(path, std::string("base.") + key, "expected an integer in 1 .. 100000");
      }
      surface.network.rows = base["rows"].get<int>();
      surface.network.cols = base["cols"].get<int>();
    }
    if (base.contains("smoothing")) {
      surface.network.smoothingRings = number(base["smoothing"], path, "base.smoothing");
      if (!(surface.network.smoothingRings >= 0 && surface.network.smoothingRings <= 100))
        bad(path, "base.smoothing", "must be in 0 .. 100 (mean edge lengths)");
    }
    if (base.contains("circularize_tolerance")) {
      surface.circularTolerance = number(base["circularize_tolerance"], path, "base.circularize_tolerance");
      if (!(surface.circularTolerance >= 1e-16 && surface.circularTolerance <= 0.1))
        bad(path, "base.circularize_tolerance", "must be in 1e-16 .. 0.1");
    }
    if (base.contains("min_coverage")) {
      surface.minCoverage = number(base["min_coverage"], path, "base.min_coverage");
      if (!(surface.minCoverage >= 0 && surface.minCoverage <= 1)) bad(path, "base.min_coverage", "must be in 0 .. 1");
    }
    d.surface = surface;
  }
  if (doc.contains("cas")) {
    const json& c = doc["cas"];
    allowOnly(c,
              {"tolerance", "allow_long_arcs", "allow_folds", "max_turning_deg", "max_normal_deviation_deg",
               "max_patch_distance", "accept"},
              path, "cas");
    if (c.contains("tolerance")) {
      d.casTolerance = number(c["tolerance"], path, "cas.tolerance");
      if (!(d.casTolerance > 0 && d.casTolerance < 1)) bad(path, "cas.tolerance", "must be in (0, 1)");
    }
    CasQualityLimits& q = d.casLimits;
    if (c.contains("allow_long_arcs")) q.allowLongArcs = boolean(c["allow_long_arcs"], path, "cas.allow_long_arcs");
    if (c.contains("allow_folds")) q.allowFolds = boolean(c["allow_folds"], path, "cas.allow_folds");
    if (c.contains("accept")) q.accept = boolean(c["accept"], path, "cas.accept");
    auto angle = [&](const char* key, double& out) {
      if (!c.contains(key)) return;
      out = number(c[key], path, std::string("cas.") + key);
      if (!(out >= 0 && out <= 180)) bad(path, std::string("cas.") + key, "must be in 0 .. 180 (degrees)");
    };
    angle("max_turning_deg", q.maxTurningDeg);
    angle("max_normal_deviation_deg", q.maxNormalDeviationDeg);
    if (c.contains("max_patch_distance")) {
      q.maxPatchDistance = number(c["max_patch_distance"], path, "cas.max_patch_distance");
      if (!(q.maxPatchDistance >= 0)) bad(path, "cas.max_patch_distance", "must be >= 0 (fraction of the diagonal)");
    }
  }
  if (!doc.contains("layers")) bad(path, "layers", "missing");
  d.layersJson = doc["layers"];
  if (!d.layersJson.is_array() || d.layersJson.empty()) bad(path, "layers", "expected a non-empty array");
  if (doc.contains("solver")) {
    allowOnly(doc["solver"], {"tolerance"}, path, "solver");
    if (doc["solver"].contains("tolerance")) {
      d.solveTolerance = number(doc["solver"]["tolerance"], path, "solver.tolerance");
      if (!(d.solveTolerance >= 1e-16 && d.solveTolerance <= 1e-3))
        bad(path, "solver.tolerance", "must be in [1e-16, 1e-3]");
    }
  }
  if (doc.contains("outputs")) {
    const json& o = doc["outputs"];
    allowOnly(o, {"cas", "vtk", "vdb", "tets", "png", "step"}, path, "outputs");
    auto section = [&](const char* name, bool& enabled, const std::set<std::string>& keys) -> const json* {
      if (!o.contains(name)) return nullptr;
      const json& s = o[name];
      if (s.is_boolean()) {
        enabled = s.get<bool>();
        return nullptr;
      }
      allowOnly(s, keys, path, std::string("outputs.") + name);
      enabled = true;
      return &s;
    };
    section("cas", d.outputs.cas, {});
    if (const json* s = section("vtk", d.outputs.vtk, {"subdivide"}))
      if (s->contains("subdivide")) {
        d.outputs.subdivide = integer((*s)["subdivide"], path, "outputs.vtk.subdivide");
        if (d.outputs.subdivide < 0 || d.outputs.subdivide > 16) bad(path, "outputs.vtk.subdivide", "must be in 0..16");
      }
    if (const json* s = section("vdb", d.outputs.vdb, {"voxel", "isosurfaces"})) {
      if (s->contains("voxel")) {
        d.outputs.voxel = number((*s)["voxel"], path, "outputs.vdb.voxel");
        if (!(d.outputs.voxel > 0)) bad(path, "outputs.vdb.voxel", "must be positive");
      }
      if (s->contains("isosurfaces"))
        d.outputs.isosurfaces = boolean((*s)["isosurfaces"], path, "outputs.vdb.isosurfaces");
    }
    if (const json* s = section("tets", d.outputs.tets, {"switches", "max_volume"})) {
      if (s->contains("switches")) {
        if (!(*s)["switches"].is_string()) bad(path, "outputs.tets.switches", "expected a string of TetGen switches");
        d.outputs.tetSwitches = (*s)["switches"].get<std::string>();
      }
      if (s->contains("max_volume"))
        d.outputs.tetMaxVolume = number((*s)["max_volume"], path, "outputs.tets.max_volume");
    }
    if (const json* s = section("step", d.outputs.step, {"what"}); s && s->contains("what")) {
      const json& w = (*s)["what"];
      if (!w.is_array() || w.empty())
        bad(path, "outputs.step.what", "expected a list of \"patches\", \"cells\", \"arcs\"");
      d.outputs.stepWhat.clear();
      for (const json& e : w) {
        if (!e.is_string() || (e != "patches" && e != "cells" && e != "arcs"))
          bad(path, "outputs.step.what", "expected a list of \"patches\", \"cells\", \"arcs\"");
        d.outputs.stepWhat.push_back(e.get<std::string>());
      }
    }
    if (const json* s = section("png", d.outputs.png, {"size"}))
      if (s->contains("size")) {
        const auto sz = numbers((*s)["size"], 2, path, "outputs.png.size");
        if (sz[0] < 64 || sz[1] < 64 || sz[0] > 8192 || sz[1] > 8192)
          bad(path, "outputs.png.size", "must be within 64..8192");
        d.outputs.pngWidth = static_cast<int>(sz[0]);
        d.outputs.pngHeight = static_cast<int>(sz[1]);
      }
  }
  return d;
}

} // namespace dupin
