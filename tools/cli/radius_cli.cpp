#include "cli/radius_cli.h"

#include "cli/cli_common.h"

#include "cas/general_cas.h"
#include "common/error.h"

namespace dupin::cli {

void addRadiusOptions(CLI::App* sub, RadiusArgs& args) {
  const char* group = "Radius repetition (quad, paper section 3)";
  sub->add_option("--repeat-radius", args.mode,
                  "along: the edges of each flow line (lattice direction e1) share one radius; across: the edges "
                  "joining each pair of neighbouring flow lines share one radius. The lattice is first turned to "
                  "follow level sets of constant curvature (along) or constant normal curvature across (across)")
      ->check(CLI::IsMember({"along", "across"}))
      ->group(group);
  sub->add_option("--radius-groups", args.options.groups,
                  "Cluster the flow lines (strips) into K radii (K bending dies); 0: one radius per line (strip)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000))
      ->group(group);
  sub->add_option("--radius-weight", args.options.weight,
                  "Weight of f_rad relative to the constraint weight of each round")
      ->capture_default_str()
      ->check(CLI::Range(1e-6, 1e6))
      ->group(group);
  sub->add_option("--transverse-angle-weight", args.options.transverseAngleWeight,
                  "Factor on the angle terms involving the transverse edges (the paper relaxes them for its Figure "
                  "13; relax --goal-ang with it)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0))
      ->group(group);
  sub->add_option("--radius-iterations", args.options.iterationFactor,
                  "Factor on the Levenberg-Marquardt iterations per round (f_rad makes the problem stiffer; 10 "
                  "helps meshes of thousands of vertices)")
      ->capture_default_str()
      ->check(CLI::Range(1, 100))
      ->group(group);
  sub->add_option("--max-radius-spread", args.options.maxSpread,
                  "Largest accepted relative radius spread within a group (goal of the optimization and gate)")
      ->capture_default_str()
      ->check(CLI::Range(1e-15, 1.0))
      ->group(group);
}

void checkRadiusOptions(RadiusArgs& args, const std::string& type, bool initMesh, CLI::App* sub) {
  if (!args.given()) {
    for (const char* name : {"--radius-groups", "--radius-weight", "--transverse-angle-weight", "--radius-iterations",
                             "--max-radius-spread"})
      if (sub->count(name) > 0) throw InputError("<arguments>", std::string(name) + " needs --repeat-radius");
    return;
  }
  if (type != "quad") throw InputError("<arguments>", "--repeat-radius applies to --type quad only");
  if (initMesh)
    throw InputError("<arguments>", "--repeat-radius needs a lattice start (--size or --count), not --init");
  args.options.mode = args.mode == "along" ? RadiusRepetitionMode::Along : RadiusRepetitionMode::Across;
}

std::vector<Eigen::Vector2d> initializeRadiusLevelSets(const RadiusArgs& args, const PolygonMesh& surface,
                                                       const std::vector<Eigen::Vector2d>& uv, const LogFn& log) {
  if (!args.given()) return uv;
  RadiusLevelSets info;
  std::vector<Eigen::Vector2d> out = alignRadiusLevelSets(surface, uv, args.options.mode, &info);
  logMessage(log, LogLevel::Info,
             std::string("fit: level sets of ") +
                 (args.options.mode == RadiusRepetitionMode::Along ? "constant curvature"
                                                                   : "constant normal curvature "
                                                                     "across") +
                 ": lattice turned by " + sci(info.angleDeg) + " deg (variation along the level sets " +
                 sci(info.objective) + ", unturned " + sci(info.objectiveAt0) + "; mean " + sci(info.meanValue) +
                 " per unit length)");
  return out;
}

void enforceRadiusSpread(const RadiusArgs& args, const GeneralCas& cas, const std::string& input, bool accept,
                         const LogFn& log) {
  if (!args.given() || cas.radius.empty()) return;
  const RadiusGroups& r = cas.radius;
  if (r.maxSpread <= args.options.maxSpread) return;
  const auto& worst = r.groups[r.worstGroup];
  std::string message = "the radius-repetitive fit of " + input + " (" + args.mode + ") keeps radii apart: group " +
                        std::to_string(r.worstGroup) + " (" + std::to_string(worst.edges.size()) + " arcs, radius " +
                        sci(worst.radius) + ") spreads by " + sci(r.maxSpread) + " relative (limit " +
                        sci(args.options.maxSpread) + ", --max-radius-spread)";
  if (!accept)
    throw ComputationError(message + "; nothing written (--accept keeps it; more --max-rounds or fewer "
                                     "--radius-groups may close it)");
  logMessage(log, LogLevel::Warning, message + "; written anyway (--accept)");
}

void addRadiusColumns(nlohmann::json& row, const RadiusArgs& args, const GeneralCas& cas) {
  if (!args.given() || cas.radius.empty()) return;
  row["repeat_radius"] = args.mode;
  row["radius_groups"] = cas.radius.groups.size();
  row["distinct_radii"] = cas.radius.distinctRadii(args.options.maxSpread);
  row["max_radius_spread"] = cas.radius.maxSpread;
}

std::string radiusSummary(const RadiusArgs& args, const GeneralCas& cas) {
  if (!args.given() || cas.radius.empty()) return "";
  double lo = INFINITY, hi = 0;
  for (const auto& g : cas.radius.groups) {
    lo = std::min(lo, g.radius);
    hi = std::max(hi, g.radius);
  }
  return "radius repetition (" + args.mode + "): " + std::to_string(cas.radius.groups.size()) + " groups, " +
         std::to_string(cas.radius.distinctRadii(args.options.maxSpread)) + " distinct radii (" + sci(lo) + " to " +
         sci(hi) + "), max spread " + sci(cas.radius.maxSpread) + " (limit " + sci(args.options.maxSpread) +
         "); schedule radii.csv";
}

} // namespace dupin::cli
