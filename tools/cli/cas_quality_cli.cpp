#include "cli/cas_quality_cli.h"

#include "cli/cli_common.h"

#include <cmath>

namespace dupin::cli {

void addCasQualityOptions(CLI::App* sub, CasQualityLimits& limits, bool withReference, bool withAccept) {
  sub->add_flag("--allow-long-arcs", limits.allowLongArcs,
                "Accept arcs of 180 degrees or more (refused by default: a wild CAS)");
  sub->add_flag("--allow-folds", limits.allowFolds,
                "Accept self-crossing quads and folded patches (refused by default)");
  if (withReference) {
    sub->add_option("--max-turning", limits.maxTurningDeg,
                    "With a reference: largest accepted angle between an arc's start tangent and its chord, degrees")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 180.0));
    sub->add_option("--max-normal-deviation", limits.maxNormalDeviationDeg,
                    "With a reference: largest accepted angle between the CAS's normals (nodes and patch samples) "
                    "and the reference's, degrees")
        ->capture_default_str()
        ->check(CLI::Range(0.0, 180.0));
    sub->add_option("--max-patch-distance", limits.maxPatchDistance,
                    "With a reference: largest accepted distance of a patch sample from it, relative to its "
                    "bounding-box diagonal")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
  }
  if (withAccept)
    sub->add_flag("--accept", limits.accept, "Keep a CAS that breaks a quality limit (each is warned about)");
}

std::vector<TableRow> casQualityRows(const CasQuality& q, const CasQualityLimits& limits) {
  std::vector<TableRow> rows;
  auto judge = [](bool ok, const std::string& limit) { return ok ? "ok (" + limit + ")" : "OVER (" + limit + ")"; };
  rows.push_back(
      {"arc turning (deg)", sci(q.maxTurningDeg),
       "median " + sci(q.medianTurningDeg) + ", edge " + std::to_string(q.worstTurningEdge) +
           (q.hasReference ? "; " + judge(q.maxTurningDeg <= limits.maxTurningDeg, "max " + sci(limits.maxTurningDeg))
                           : std::string())});
  rows.push_back({"arcs of 180 deg or more", std::to_string(q.numLongArcs),
                  limits.allowLongArcs ? "allowed" : judge(q.numLongArcs == 0, "none allowed")});
  rows.push_back(
      {"crossed quads / folded", std::to_string(q.numCrossedQuads) + " / " + std::to_string(q.numFoldedPatches),
       "min Jacobian ratio " + sci(q.minJacobianRatio) + " (face " + std::to_string(q.worstJacobianFace) + "); " +
           (limits.allowFolds ? "allowed" : judge(q.numCrossedQuads == 0 && q.numFoldedPatches == 0, "none allowed"))});
  if (q.hasReference) {
    rows.push_back({"normals vs reference (deg)", sci(q.maxNormalDeviationDeg()),
                    "nodes " + sci(q.maxNodeNormalDeviationDeg) + " (vertex " +
                        std::to_string(q.worstNodeNormalVertex) + "), patches " + sci(q.maxPatchNormalDeviationDeg) +
                        " (face " + std::to_string(q.worstPatchNormalFace) + "); " +
                        judge(q.maxNormalDeviationDeg() <= limits.maxNormalDeviationDeg,
                              "max " + sci(limits.maxNormalDeviationDeg))});
    rows.push_back({"patch distance to ref.", sci(q.maxPatchDistance),
                    "face " + std::to_string(q.worstPatchDistanceFace) + ", nodes " + sci(q.maxNodeDistance) + "; " +
                        judge(q.maxPatchDistance <= limits.maxPatchDistance, "max " + sci(limits.maxPatchDistance))});
    if (std::isfinite(q.areaRatio)) rows.push_back({"patch area / ref. area", sci(q.areaRatio), "reported, not gated"});
  }
  return rows;
}

} // namespace dupin::cli
