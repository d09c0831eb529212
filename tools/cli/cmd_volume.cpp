// dupin volume CAS.json --layers L (--thickness ... | --thickness-field FILE | --design FILE) -o OUTDIR
#include "cli/cli_common.h"

#include "cas/cas_json.h"
#include "common/error.h"
#include "common/expression.h"
#include "mesh/mesh_topology.h"
#include "volume/layer_solver.h"
#include "volume/volume_json.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

namespace dupin::cli {

namespace {
/// What one layer should be: a constant, a per-vertex field, an expression, or bounds.
struct LayerWish {
  enum class Kind { Constant, Field, Expression, Bounds } kind = Kind::Constant;
  double value = 0.0;
  std::vector<double> field;
  std::string expression;
  double lower = 0.0, upper = 0.0;
  std::string describe() const {
    std::ostringstream s;
    switch (kind) {
    case Kind::Constant: s << "constant " << value; break;
    case Kind::Field: s << "per-vertex field"; break;
    case Kind::Expression: s << "expression '" << expression << "'"; break;
    case Kind::Bounds: s << "bounds [" << lower << ", " << upper << "]"; break;
    }
    return s.str();
  }
};

struct VolumeArgs {
  std::string input, outdir, fieldFile, designFile;
  int layers = 0;
  std::vector<double> thickness;
  double tolerance = 1e-10;
};

std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

/// Per-vertex numbers from a text file: N values (every layer) or N lines of L values.
std::vector<std::vector<double>> readField(const std::string& path, int numVertices, int layers) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open thickness field");
  std::vector<double> values;
  std::string token;
  int line = 0;
  std::string text;
  while (std::getline(in, text)) {
    ++line;
    const auto hash = text.find('#');
    if (hash != std::string::npos) text.resize(hash);
    std::istringstream ls(text);
    while (ls >> token) {
      char* end = nullptr;
      const double v = std::strtod(token.c_str(), &end);
      if (end == token.c_str() || *end != '\0') throw InputError(path, "line " + std::to_string(line) + ": not a number: '" + token + "'");
      if (!std::isfinite(v) || !(v > 0)) throw InputError(path, "line " + std::to_string(line) + ": thickness must be a positive finite number");
      values.push_back(v);
    }
  }
  std::vector<std::vector<double>> out(layers);
  if (static_cast<int>(values.size()) == numVertices) {
    for (auto& l : out) l = values;
  } else if (static_cast<int>(values.size()) == numVertices * layers) {
    for (int v = 0; v < numVertices; ++v)
      for (int k = 0; k < layers; ++k) out[k].push_back(values[static_cast<size_t>(v) * layers + k]);
  } else {
    throw InputError(path, "expected " + std::to_string(numVertices) + " values (one per vertex) or " +
                               std::to_string(numVertices * layers) + " (one per vertex and layer), found " +
                               std::to_string(values.size()));
  }
  return out;
}

std::vector<LayerWish> readDesignLayers(const std::string& path, int numVertices) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open design file");
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, std::string("invalid JSON: ") + e.what());
  }
  if (!doc.is_object() || !doc.contains("layers") || !doc["layers"].is_array() || doc["layers"].empty())
    throw InputError(path, "key 'layers': expected a non-empty array of layer descriptions");
  std::vector<LayerWish> out;
  for (size_t k = 0; k < doc["layers"].size(); ++k) {
    const auto& l = doc["layers"][k];
    const std::string key = "layers[" + std::to_string(k) + "]";
    if (!l.is_object()) throw InputError(path, "key '" + key + "': expected an object");
    for (auto it = l.begin(); it != l.end(); ++it)
      if (it.key() != "thickness" && it.key() != "thickness_field" && it.key() != "min" && it.key() != "max")
        throw InputError(path, "key '" + key + "." + it.key() + "': unknown (allowed: thickness, thickness_field, min, max)");
    LayerWish w;
    if (l.contains("thickness")) {
      const auto& t = l["thickness"];
      if (t.is_number()) {
        w.kind = LayerWish::Kind::Constant;
        w.value = t.get<double>();
        if (!(w.value > 0) || !std::isfinite(w.value)) throw InputError(path, "key '" + key + ".thickness': must be positive");
      } else if (t.is_string()) {
        w.kind = LayerWish::Kind::Expression;
        w.expression = t.get<std::string>();
        Expression(w.expression, {"x", "y", "z", "r", "h", "k"}, path + " " + key + ".thickness"); // validate now
      } else {
        throw InputError(path, "key '" + key + ".thickness': expected a number or an expression string");
      }
    } else if (l.contains("thickness_field")) {
      if (!l["thickness_field"].is_string()) throw InputError(path, "key '" + key + ".thickness_field': expected a file name");
      w.kind = LayerWish::Kind::Field;
      w.field = readField(l["thickness_field"].get<std::string>(), numVertices, 1)[0];
    } else if (l.contains("min") && l.contains("max")) {
      if (!l["min"].is_number() || !l["max"].is_number()) throw InputError(path, "key '" + key + ".min/max': expected numbers");
      w.kind = LayerWish::Kind::Bounds;
      w.lower = l["min"].get<double>();
      w.upper = l["max"].get<double>();
      if (!(w.lower > 0) || !(w.upper >= w.lower))
        throw InputError(path, "key '" + key + "': need 0 < min <= max");
    } else {
      throw InputError(path, "key '" + key + "': give 'thickness', 'thickness_field', or both 'min' and 'max'");
    }
    out.push_back(std::move(w));
  }
  return out;
}
} // namespace

CommandRunner registerVolume(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<VolumeArgs>();
  CLI::App* sub = app.add_subcommand("volume", "Extend a cyclidic CAS to a 3D cyclidic structure (layers of cyclidic cells)");
  sub->footer(
      "Thickness (mesh units, measured as the chord |q_v - p_v| of each vertical arc):\n"
      "  --thickness 0.3            every layer 0.3 (exact constant-distance offsets)\n"
      "  --thickness 0.3,0.2,0.4    one value per layer\n"
      "  --thickness-field F.txt    per-vertex targets: N numbers, or N lines of L numbers\n"
      "  --design D.json            {\"layers\": [{\"thickness\": 0.3}, {\"thickness\": \"0.2 + 0.01*h\"},\n"
      "                              {\"min\": 0.2, \"max\": 0.4}, {\"thickness_field\": \"f.txt\"}]}\n"
      "  expressions may use x, y, z (vertex of the layer below), r = sqrt(x^2+y^2), h = z - min z, k = layer\n"
      "Variable layers are solved so that every face stays circular (a constraint, checked to --tolerance);\n"
      "the thickness error is reported. Writes OUTDIR/volume.json (docs/volume-json.md).");
  sub->add_option("input", args->input, "cas.json written by 'dupin cas'")->required();
  sub->add_option("-o,--output", args->outdir, "Output folder")->required();
  sub->add_option("--layers", args->layers, "Number of cell layers")->check(CLI::Range(1, 1000));
  auto* th = sub->add_option("--thickness", args->thickness, "Thickness per layer (one value, or one per layer)")->delimiter(',');
  auto* tf = sub->add_option("--thickness-field", args->fieldFile, "Per-vertex thickness targets (text file)");
  auto* de = sub->add_option("--design", args->designFile, "Design file with per-layer thickness descriptions");
  th->excludes(tf)->excludes(de);
  tf->excludes(de);
  sub->add_option("--tolerance", args->tolerance, "Required face circularity, relative to the bounding-box diagonal")
      ->capture_default_str()
      ->check(CLI::Range(1e-16, 1e-3));
  return [args, &global]() {
    const auto t0 = std::chrono::steady_clock::now();
    const LogFn log = terminalLogger(global);
    ensureDirectory(args->outdir);
    const CyclidicCas cas = readCasJson(args->input);
    const int n = cas.mesh.numVertices();
    std::vector<LayerWish> wishes;
    if (!args->designFile.empty()) {
      wishes = readDesignLayers(args->designFile, n);
      if (args->layers && args->layers != static_cast<int>(wishes.size()))
        throw InputError(args->designFile, "describes " + std::to_string(wishes.size()) + " layers but --layers is " +
                                               std::to_string(args->layers));
    } else if (!args->fieldFile.empty()) {
      const int L = args->layers ? args->layers : 1;
      for (auto& f : readField(args->fieldFile, n, L)) {
        LayerWish w;
        w.kind = LayerWish::Kind::Field;
        w.field = std::move(f);
        wishes.push_back(std::move(w));
      }
    } else if (!args->thickness.empty()) {
      const int L = args->layers ? args->layers : static_cast<int>(args->thickness.size());
      if (args->thickness.size() != 1 && static_cast<int>(args->thickness.size()) != L)
        throw InputError("<arguments>", "--thickness needs one value or one per layer (" + std::to_string(L) + ")");
      for (int k = 0; k < L; ++k) {
        LayerWish w;
        w.value = args->thickness.size() == 1 ? args->thickness[0] : args->thickness[k];
        if (!(w.value > 0)) throw InputError("<arguments>", "--thickness values must be positive");
        wishes.push_back(w);
      }
    } else {
      throw InputError("<arguments>", "give the thickness: --thickness, --thickness-field or --design");
    }
    const MeshTopology topo(cas.mesh, args->input);
    double zmin = INFINITY;
    for (const auto& p : cas.mesh.vertices) zmin = std::min(zmin, p.z());

    std::vector<std::vector<Eigen::Vector3d>> layers;
    nlohmann::json solveInfo = nlohmann::json::array();
    double maxErr = 0, sumSq = 0;
    int count = 0;
    PolygonMesh below = cas.mesh;
    std::vector<Frame> belowFrames = cas.frames;
    for (size_t k = 0; k < wishes.size(); ++k) {
      const LayerWish& w = wishes[k];
      ThicknessTarget target;
      if (w.kind == LayerWish::Kind::Bounds) {
        target.lower.assign(n, w.lower);
        target.upper.assign(n, w.upper);
      } else if (w.kind == LayerWish::Kind::Constant) {
        target.target.assign(n, w.value);
      } else if (w.kind == LayerWish::Kind::Field) {
        target.target = w.field;
      } else {
        const Expression e(w.expression, {"x", "y", "z", "r", "h", "k"}, args->designFile);
        for (const auto& p : below.vertices) {
          const double t = e.evaluate({p.x(), p.y(), p.z(), std::hypot(p.x(), p.y()), p.z() - zmin, double(k)});
          if (!std::isfinite(t) || !(t > 0))
            throw InputError(args->designFile, "layer " + std::to_string(k + 1) + ": expression '" + w.expression +
                                                   "' gives a non-positive thickness " + sci(t) + " at (" + sci(p.x()) +
                                                   ", " + sci(p.y()) + ", " + sci(p.z()) + ")");
          target.target.push_back(t);
        }
      }
      double mean = 0;
      for (int v = 0; v < n; ++v)
        mean += (target.target.empty() ? 0.5 * (target.lower[v] + target.upper[v]) : target.target[v]) / n;
      std::vector<Eigen::Vector3d> initial(n);
      for (int v = 0; v < n; ++v) initial[v] = below.vertices[v] + mean * belowFrames[v].col(2);
      nlohmann::json info{{"layer", k + 1}, {"wish", w.describe()}};
      std::vector<Eigen::Vector3d> layer;
      if (w.kind == LayerWish::Kind::Constant) {
        layer = initial; // exact constant-distance offset of the layer below
        info["method"] = "constant-distance offset (exact)";
      } else {
        say(global, "layer " + std::to_string(k + 1) + ": solving for " + w.describe() + " ...");
        ConstrainedLayerOptions options;
        options.tolerance = args->tolerance;
        options.log = log;
        const LayerSolveResult r = solveLayer(below, topo, initial, target, options);
        info["method"] = r.method;
        info["parameters"] = r.numParameters;
        info["iterations"] = r.iterations;
        say(global, "layer " + std::to_string(k + 1) + ": solved in " + sci(r.seconds) + " s, " +
                        std::to_string(r.iterations) + " iterations");
        info["max_circularity"] = r.maxCircularity;
        if (r.maxCircularity > args->tolerance)
          throw ComputationError("layer " + std::to_string(k + 1) + ": could not make every face circular (residual " +
                                   sci(r.maxCircularity) + " > tolerance " + sci(args->tolerance) + "); nothing written");
        layer = r.layer;
      }
      double lmax = 0, lsum = 0;
      int worst = 0;
      for (int v = 0; v < n; ++v) {
        const double e = std::abs(target.residual(v, (layer[v] - below.vertices[v]).norm()));
        if (e > lmax) worst = v;
        lmax = std::max(lmax, e);
        lsum += e * e;
      }
      if (lmax > 0.01 * mean)
        logMessage(log, LogLevel::Warning,
                   "layer " + std::to_string(k + 1) + ": the wish cannot be met exactly by a circular layer: error " +
                       sci(lmax) + " at vertex " + std::to_string(worst) + " (thickness there " +
                       sci((layer[worst] - below.vertices[worst]).norm()) + ")");
      info["max_thickness_error"] = lmax;
      info["rms_thickness_error"] = std::sqrt(lsum / n);
      maxErr = std::max(maxErr, lmax);
      sumSq += lsum;
      count += n;
      say(global, "layer " + std::to_string(k + 1) + ": " + info["method"].get<std::string>() + ", thickness error max " +
                      sci(lmax) + ", rms " + sci(std::sqrt(lsum / n)));
      solveInfo.push_back(info);
      // frames of the new layer: carried up the vertical edges
      for (int v = 0; v < n; ++v) belowFrames[v] = transportFrame(below.vertices[v], layer[v], belowFrames[v], 2);
      below.vertices = layer;
      layers.push_back(std::move(layer));
    }
    VolumeStructure vol = buildVolumeStructure(cas, layers);
    computeVolumeMetrics(vol);
    vol.metrics.maxThicknessError = maxErr;
    vol.metrics.rmsThicknessError = count ? std::sqrt(sumSq / count) : 0.0;
    const VolumeMetrics& m = vol.metrics;
    if (!global.quiet) {
      std::printf("3D cyclidic structure: %d layers, %d cells, %d vertices (diagonal %s)\n", m.numLayers, m.numCells,
                  m.numVertices, sci(m.diagonal).c_str());
      std::printf("  %-30s %s\n", "max face circularity", sci(m.maxFaceCircularity).c_str());
      std::printf("  %-30s %s\n", "max holonomy (all faces)", sci(m.maxHolonomy).c_str());
      std::printf("  %-30s %s\n", "max cell orthogonality error", sci(m.maxCellOrthogonalityError).c_str());
      std::printf("  %-30s %s\n", "max iso-curve circularity", sci(m.maxIsoCurveCircularity).c_str());
      std::printf("  %-30s %s (min cell %s)\n", "total volume", sci(m.totalVolume).c_str(), sci(m.minCellVolume).c_str());
      std::printf("  %-30s max %s, rms %s\n", "thickness error", sci(m.maxThicknessError).c_str(),
                  sci(m.rmsThicknessError).c_str());
      for (int k = 0; k < m.numLayers; ++k)
        std::printf("  layer %-24d thickness %s .. %s\n", k + 1, sci(m.layerThicknessMin[k]).c_str(),
                    sci(m.layerThicknessMax[k]).c_str());
    }
    const std::string out = args->outdir + "/volume.json";
    writeVolumeJson(out, vol, args->input, solveInfo);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    say(global, "wrote " + out + " (" + sci(secs) + " s)");
    return kExitOk;
  };
}

} // namespace dupin::cli
