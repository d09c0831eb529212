// dupin render FILE -o PNG [--size WxH] [--metric NAME]: an offscreen picture of any dupin output.
#include "cli/cli_common.h"

#include "cas/cas_json.h"
#include "common/error.h"
#include "common/json_file.h"
#include "mesh/polygon_mesh.h"
#include "viz/render.h"
#include "volume/volume_json.h"

#include <nlohmann/json.hpp>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

namespace dupin::cli {

namespace {
struct RenderArgs {
  std::string input, output, size = "1600x1200", metric;
  int subdivision = 3;
  bool noCut = false, noTitle = false;
};

/// "WxH" -> (W, H); InputError otherwise.
std::pair<int, int> parseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 16 || h < 16 ||
      w > 16384 || h > 16384)
    throw InputError("<arguments>", "--size '" + text + "': expected WIDTHxHEIGHT in pixels, e.g. 1600x1200");
  return {w, h};
}

/// "dupin.cas" or "dupin.volume" from a JSON file's "format" key.
std::string jsonFormat(const std::string& path) {
  const nlohmann::json doc = readJsonFile(path); // InputError for unreadable files and bad JSON
  if (!doc.is_object() || !doc.contains("format") || !doc["format"].is_string())
    throw InputError(path, "key 'format': missing (expected a cas.json or volume.json written by dupin)");
  return doc["format"].get<std::string>();
}
} // namespace

CommandRunner registerRender(CLI::App& app, const GlobalOptions& global) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* sub = app.add_subcommand("render", "Render a dupin output to a PNG picture (offscreen)");
  sub->footer("FILE: cas.json (patches coloured by a metric, arcs as tubes, nodes), volume.json (cells cut\n"
              "open in a wedge so that the layers show, coloured by layer 1..L), a .vtu/.vtm file written by dupin,\n"
              "or a polygon mesh (.obj/.off/.ply, e.g. from network or circularize: faces shaded, edges drawn).\n"
              "Rendering needs an X display; where there is none run: xvfb-run -a dupin render FILE -o out.png\n"
              "Example: xvfb-run -a dupin render out/volume.json -o shell.png --metric orthogonality_error");
  sub->add_option("input", args->input, "cas.json, volume.json, .vtu, .vtm, .obj, .off or .ply file")->required();
  sub->add_option("-o,--output", args->output, "PNG file to write")->required();
  sub->add_option("--size", args->size, "Image size in pixels, WIDTHxHEIGHT")->capture_default_str();
  sub->add_option("--metric", args->metric,
                  "Cell array to colour by (cas.json: area, circularity, face, umbilic; volume.json: layer, volume,\n"
                  "orthogonality_error, circularity_error, thickness, iso_curve_circularity, face, umbilic;\n"
                  "meshes: face, sides, circularity (quad meshes); default: one colour)");
  sub->add_option("--subdivision", args->subdivision,
                  "Subdivision level of the Bezier cells of .vtu/.vtm files (cas.json and volume.json are\n"
                  "tessellated from the exact patches to the picture's pixel size)")
      ->capture_default_str()
      ->check(CLI::Range(0, 6));
  sub->add_flag("--no-cut", args->noCut, "volume.json: show every cell (no cut-away)");
  sub->add_flag("--no-title", args->noTitle, "No title text and colour bar");
  return [args, &global]() {
    const auto t0 = std::chrono::steady_clock::now();
    RenderOptions options;
    std::tie(options.width, options.height) = parseSize(args->size);
    options.metric = args->metric;
    options.showTitle = options.showScalarBar = !args->noTitle;
    const std::string ext = std::filesystem::path(args->input).extension().string();
    const std::string name = std::filesystem::path(args->input).filename().string();
    std::string lower = ext;
    for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    RenderScene scene;
    if (lower == ".obj" || lower == ".off" || lower == ".ply") {
      scene = meshScene(readMesh(args->input), args->input); // InputError names the file
    } else if (ext == ".json") {
      const std::string format = jsonFormat(args->input);
      if (format == "dupin.cas") {
        scene = casScene(readCasJson(args->input), name);
      } else if (format == "dupin.volume") {
        VolumeStructure volume = readVolumeJson(args->input);
        computeVolumeMetrics(volume);
        CutAway cut;
        cut.enabled = !args->noCut;
        scene = volumeScene(volume, name, cut);
      } else {
        throw InputError(args->input,
                         "key 'format': '" + format + "' cannot be rendered (expected dupin.cas or dupin.volume)");
      }
    } else {
      scene = fileScene(args->input, args->subdivision);
    }
    const auto t1 = std::chrono::steady_clock::now();
    renderToPng(args->output, scene, options);
    const auto t2 = std::chrono::steady_clock::now();
    auto secs = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  " (%dx%d; %d surface patches or polygons, %d arcs, %d nodes; scene %.2f s, render %.2f s)",
                  options.width, options.height, scene.numSurfaceCells(), scene.numArcs(), scene.numNodes(),
                  secs(t0, t1), secs(t1, t2));
    say(global, "wrote " + args->output + buf);
    return kExitOk;
  };
}

} // namespace dupin::cli
