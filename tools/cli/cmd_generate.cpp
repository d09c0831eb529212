// dupin generate: exact circular nets (surfaces of revolution, Dupin cyclides and their Möbius images).
#include "cli/cli_common.h"

#include "common/error.h"
#include "mesh/circular_nets.h"
#include "mesh/polygon_mesh.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace dupin::cli {

namespace {

constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;
/// The "file" named in errors about the command line.
const char* const kArguments = "<arguments>";

std::string formatList(const std::vector<double>& values) {
  std::ostringstream out;
  for (size_t k = 0; k < values.size(); ++k) out << (k ? "," : "") << values[k];
  return out.str();
}

std::vector<double> toDegrees(const ParameterRange& range) {
  return {range.begin / kRadiansPerDegree, range.end / kRadiansPerDegree};
}

ParameterRange fromDegrees(const std::vector<double>& values) {
  return {values[0] * kRadiansPerDegree, values[1] * kRadiansPerDegree};
}

SphereInversion inversionFrom(const std::vector<double>& values) {
  return {Eigen::Vector3d(values[0], values[1], values[2]), values[3]};
}

/// Values of the options of `dupin generate`, filled by CLI11. The defaults are those of
/// CircularNetSpec, with angles in degrees.
struct GenerateOptions {
  std::string kind;
  std::string output;
  CircularNetSpec defaults;
  int rows = defaults.m;
  int cols = defaults.n;
  std::vector<double> azimuth = toDegrees(defaults.azimuth);
  bool closed = false;
  double radius = defaults.dome.radius;
  double height = defaults.dome.height;
  std::vector<double> polar;
  double waistRadius = defaults.hyperboloid.waistRadius;
  double waistHeight = defaults.hyperboloid.waistHeight;
  double shape = defaults.hyperboloid.shape;
  std::vector<double> zRange = {defaults.hyperboloid.height.begin, defaults.hyperboloid.height.end};
  double majorRadius = defaults.torus.majorRadius;
  double minorRadius = defaults.torus.minorRadius;
  std::vector<double> tube = toDegrees(defaults.torus.tube);
  std::vector<double> mobius;
  std::vector<double> invert;
  const CLI::Option* heightOption = nullptr; ///< to tell whether --height was given
};

/// An option that only makes sense for some kinds.
struct KindOption {
  CLI::Option* option;
  std::vector<CircularNetKind> kinds;
};

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

/// The spec described by the parsed options; throws InputError for options that do not apply.
CircularNetSpec specFrom(const GenerateOptions& o, const std::vector<KindOption>& kindOptions) {
  CircularNetSpec spec;
  try {
    spec.kind = circularNetKindFromString(o.kind);
  } catch (const std::invalid_argument& e) {
    throw InputError(kArguments, e.what());
  }
  for (const KindOption& k : kindOptions)
    if (k.option->count() > 0 && std::find(k.kinds.begin(), k.kinds.end(), spec.kind) == k.kinds.end())
      throw InputError(kArguments, k.option->get_name() + " does not apply to kind " + o.kind);

  spec.m = o.rows;
  spec.n = o.cols;
  spec.azimuth = fromDegrees(o.azimuth);
  spec.closed = o.closed;
  const bool polarGiven = !o.polar.empty();
  switch (spec.kind) {
  case CircularNetKind::Dome:
    spec.dome.radius = o.radius;
    spec.dome.height = o.heightOption->count() > 0 ? o.height : o.radius; // spherical unless --height
    if (polarGiven) spec.dome.polar = fromDegrees(o.polar);
    break;
  case CircularNetKind::Sphere:
    spec.sphere.radius = o.radius;
    if (polarGiven) spec.sphere.polar = fromDegrees(o.polar);
    break;
  case CircularNetKind::Hyperboloid:
    spec.hyperboloid.waistRadius = o.waistRadius;
    spec.hyperboloid.waistHeight = o.waistHeight;
    spec.hyperboloid.shape = o.shape;
    spec.hyperboloid.height = {o.zRange[0], o.zRange[1]};
    break;
  case CircularNetKind::Torus:
  case CircularNetKind::Cyclide:
    spec.torus.majorRadius = o.majorRadius;
    spec.torus.minorRadius = o.minorRadius;
    spec.torus.tube = fromDegrees(o.tube);
    if (!o.mobius.empty()) spec.cyclide.mobius = inversionFrom(o.mobius);
    break;
  }
  if (!o.invert.empty()) spec.inversion = inversionFrom(o.invert);
  if (const std::string problem = spec.validate(); !problem.empty()) throw InputError(kArguments, problem);
  return spec;
}

} // namespace

CommandRunner registerGenerate(CLI::App& app, const GlobalOptions& global) {
  CLI::App* sub = app.add_subcommand(
      "generate", "Generate an exact circular net: a quad mesh whose faces are exactly circular (four concyclic "
                  "vertices), sampled along the meridians (rows) and parallels (columns) of a surface of revolution "
                  "about the z axis, optionally mapped by a sphere inversion. Lengths in metres, angles in degrees.");
  sub->footer("Kinds:\n"
              "  dome         elliptic dome (spherical cap unless --height differs from --radius) with an opening\n"
              "               at the apex; polar angle t from the apex, base circle on z = 0 at t = 90\n"
              "  hyperboloid  hyperboloid of one sheet, r(z) = waist-radius * sqrt(1 + ((z - waist-height)/shape)^2)\n"
              "  torus        torus patch; tube angle 0 = outer equator, 90 = crown, 180 = inner equator\n"
              "  cyclide      Dupin cyclide patch: the torus patch mapped by --mobius (principal grid)\n"
              "  sphere       spherical-coordinate grid (polar angle from +z, azimuth)\n"
              "Faces are counter-clockwise seen from outside; after an inversion they are reversed, so that they stay\n"
              "counter-clockwise around the image of the outward normal.\n"
              "Examples:\n"
              "  dupin generate dome -o dome.obj\n"
              "  dupin generate hyperboloid --closed --rows 12 --cols 48 -o tower.ply\n"
              "  dupin generate torus --invert 30,0,20,25 -o cyclide.off");
  auto o = std::make_shared<GenerateOptions>();
  const std::vector<std::string> kindNames = {"dome", "hyperboloid", "torus", "cyclide", "sphere"};
  sub->add_option("KIND", o->kind, "dome, hyperboloid, torus, cyclide or sphere")
      ->required()
      ->check(CLI::IsMember(kindNames));
  sub->add_option("-o,--output", o->output, "Output mesh; format by extension: .obj, .off or .ply")
      ->required()
      ->type_name("FILE");

  const char* grid = "Grid (all kinds)";
  sub->add_option("--rows", o->rows, "Faces along the meridians (m >= 1)")
      ->capture_default_str()
      ->type_name("M")
      ->group(grid);
  sub->add_option("--cols", o->cols, "Faces along the parallels (n >= 1; >= 3 with --closed)")
      ->capture_default_str()
      ->type_name("N")
      ->group(grid);
  sub->add_option("--azimuth", o->azimuth, "Azimuth range around z, degrees from +x towards +y, shorter than 360")
      ->expected(2)
      ->delimiter(',')
      ->default_str(formatList(o->azimuth))
      ->type_name("BEGIN,END")
      ->group(grid);
  sub->add_flag("--closed", o->closed, "Full 360-degree ring: the grid wraps around (END of --azimuth ignored)")
      ->group(grid);
  sub->add_option("--invert", o->invert,
                  "Apply the inversion in the sphere with centre (CX,CY,CZ) and radius R (m) to all points; the "
                  "centre must not lie on the patch")
      ->expected(4)
      ->delimiter(',')
      ->type_name("CX,CY,CZ,R")
      ->group(grid);

  const CircularNetSpec& d = o->defaults;
  std::vector<KindOption> kindOptions;
  using Kind = CircularNetKind;
  o->heightOption = sub->add_option("--height", o->height, "dome: vertical semi-axis, m (default: --radius)")
                        ->type_name("H")
                        ->group("Dome and sphere");
  kindOptions.push_back({sub->get_option("--height"), {Kind::Dome}});
  kindOptions.push_back({sub->add_option("--radius", o->radius, "dome: base radius; sphere: radius, m")
                             ->capture_default_str()
                             ->type_name("R")
                             ->group("Dome and sphere"),
                         {Kind::Dome, Kind::Sphere}});
  kindOptions.push_back({sub->add_option("--polar", o->polar,
                                         "Polar angle range from the apex, degrees, inside (0, 180) (default " +
                                             formatList(toDegrees(d.dome.polar)) + " for dome, " +
                                             formatList(toDegrees(d.sphere.polar)) + " for sphere)")
                             ->expected(2)
                             ->delimiter(',')
                             ->type_name("BEGIN,END")
                             ->group("Dome and sphere"),
                         {Kind::Dome, Kind::Sphere}});
  const char* hyperboloid = "Hyperboloid";
  kindOptions.push_back({sub->add_option("--waist-radius", o->waistRadius, "Radius of the narrowest section, m")
                             ->capture_default_str()
                             ->type_name("R")
                             ->group(hyperboloid),
                         {Kind::Hyperboloid}});
  kindOptions.push_back({sub->add_option("--waist-height", o->waistHeight, "Height of the narrowest section, m")
                             ->capture_default_str()
                             ->type_name("Z")
                             ->group(hyperboloid),
                         {Kind::Hyperboloid}});
  kindOptions.push_back({sub->add_option("--shape", o->shape, "Vertical semi-axis, m (smaller = more curved)")
                             ->capture_default_str()
                             ->type_name("C")
                             ->group(hyperboloid),
                         {Kind::Hyperboloid}});
  kindOptions.push_back({sub->add_option("--z-range", o->zRange, "Height range, m")
                             ->expected(2)
                             ->delimiter(',')
                             ->default_str(formatList(o->zRange))
                             ->type_name("BEGIN,END")
                             ->group(hyperboloid),
                         {Kind::Hyperboloid}});
  const char* torus = "Torus and cyclide";
  kindOptions.push_back(
      {sub->add_option("--major-radius", o->majorRadius, "Distance of the tube centre from the axis, m")
           ->capture_default_str()
           ->type_name("R")
           ->group(torus),
       {Kind::Torus, Kind::Cyclide}});
  kindOptions.push_back({sub->add_option("--minor-radius", o->minorRadius, "Tube radius, m (< major radius)")
                             ->capture_default_str()
                             ->type_name("R")
                             ->group(torus),
                         {Kind::Torus, Kind::Cyclide}});
  kindOptions.push_back({sub->add_option("--tube", o->tube, "Tube angle range, degrees, shorter than 360")
                             ->expected(2)
                             ->delimiter(',')
                             ->default_str(formatList(o->tube))
                             ->type_name("BEGIN,END")
                             ->group(torus),
                         {Kind::Torus, Kind::Cyclide}});
  const SphereInversion& mobius = d.cyclide.mobius;
  kindOptions.push_back(
      {sub->add_option("--mobius", o->mobius,
                       "cyclide: the inversion (centre, radius; m) mapping the torus patch to the cyclide; its centre "
                       "must not lie on the torus patch")
           ->expected(4)
           ->delimiter(',')
           ->default_str(formatList({mobius.centre.x(), mobius.centre.y(), mobius.centre.z(), mobius.radius}))
           ->type_name("CX,CY,CZ,R")
           ->group(torus),
       {Kind::Cyclide}});

  return [o, kindOptions, &global]() {
    const std::string ext = lowerExtension(o->output);
    if (ext != ".obj" && ext != ".off" && ext != ".ply")
      throw InputError(kArguments, "output file '" + o->output + "' must end in .obj, .off or .ply");
    const CircularNetSpec spec = specFrom(*o, kindOptions);
    PolygonMesh mesh;
    try {
      mesh = generateCircularNet(spec);
    } catch (const std::invalid_argument& e) {
      throw InputError(kArguments, e.what());
    }
    writeMesh(o->output, mesh);
    say(global, "wrote " + o->output + ": " + o->kind + " circular net, " + std::to_string(mesh.numVertices()) +
                    " vertices, " + std::to_string(mesh.numFaces()) + " quads");
    return static_cast<int>(kExitOk);
  };
}

} // namespace dupin::cli
