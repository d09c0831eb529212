#pragma once
/// Quality of a cyclidic CAS as architecture, not as algebra: how much its arcs turn, whether its
/// patches fold, and — against a reference surface — how far its patches and normals stray from
/// the surface (issue 14). The measures are reported by `dupin cas`, `dupin fit --type cyclidic`
/// and `dupin shell`, and gated: a CAS that breaks a limit is refused (ComputationError, exit 3)
/// unless the limit is relaxed. Definitions and default limits: docs/cas-json.md, "Quality".
#include "cas/cyclidic_cas.h"
#include "common/log.h"
#include "mesh/polygon_mesh.h"

#include <string>
#include <vector>

namespace dupin {

class ReferenceSurface;

/// Measures of one patch, sampled on an n × n grid of (u, v) = (i, j) / (n − 1) (corners and
/// sides included).
struct PatchQuality {
  /// The circular quad crosses itself: its corners are not in convex position on their circle
  /// (the turns (p_i+1 − p_i) × (p_i+2 − p_i+1) do not all point the same way).
  bool crossed = false;
  /// The patch folds: at some sample its normal f_u × f_v points against the bilinear blend of the
  /// four corner frame normals n_v (or vanishes), i.e. minJacobianRatio <= 0.
  bool folded = false;
  /// min over the samples of ⟨f_u × f_v, ñ⟩ / mean |f_u × f_v| with ñ the normalized blend of the
  /// corner frame normals: 1 for a flat square, <= 0 where the patch folds.
  double minJacobianRatio = 0.0;
  /// Area of the patch (Gauss–Legendre quadrature of |f_u × f_v|), mesh units².
  double area = 0.0;
  /// With a reference: the largest distance of a sample from the reference, relative to the
  /// reference's bounding-box diagonal, and the largest angle (degrees) between the patch normal
  /// and the reference normal at the closest point (after the orientation flip, per connected
  /// component, that makes its node normals agree best with the reference). 0 without a reference.
  double maxDistance = 0.0;
  double maxNormalDeviationDeg = 0.0;
};

/// Quality measures of a cyclidic CAS. Angles in degrees; distances relative to the reference's
/// bounding-box diagonal.
struct CasQuality {
  int samplesPerSide = 0;
  // Arcs (per edge of MeshTopology(cas.mesh), the order of cas.edges).
  /// Turning angle of each arc: the angle between its start tangent a_vw and its chord w − v (half
  /// its central angle); >= 90° is an arc of 180° or more.
  std::vector<double> turningDeg;
  double maxTurningDeg = 0.0, medianTurningDeg = 0.0;
  int worstTurningEdge = -1;
  int numLongArcs = 0; ///< arcs of 180° or more (turning >= 90°)
  // Patches (per face).
  std::vector<PatchQuality> patches;
  int numCrossedQuads = 0, numFoldedPatches = 0;
  double minJacobianRatio = 0.0; ///< over all patches
  int worstJacobianFace = -1;
  double patchArea = 0.0; ///< sum of the patch areas, mesh units²

  // Against a reference surface (all 0 / -1 / empty when hasReference is false).
  bool hasReference = false;
  double referenceDiagonal = 0.0;
  /// The normals of a component point away from the reference's (that component is flipped).
  bool normalsFlipped = false;
  /// Per vertex: the angle between the frame normal n_v and the reference normal at the closest
  /// point, and the distance of the vertex from the reference.
  std::vector<double> nodeNormalDeviationDeg, nodeDistance;
  double maxNodeNormalDeviationDeg = 0.0, maxNodeDistance = 0.0;
  int worstNodeNormalVertex = -1;
  double maxPatchNormalDeviationDeg = 0.0, maxPatchDistance = 0.0;
  int worstPatchNormalFace = -1, worstPatchDistanceFace = -1;
  /// Area of the reference surface (mesh units²; 0 when unknown) and patchArea / referenceArea
  /// (NaN when unknown). A ratio near 1 with small patch distances means the CAS covers the
  /// reference; it is not a coverage by itself when the patches stray.
  double referenceArea = 0.0;
  double areaRatio = 0.0;

  /// Largest normal deviation of nodes and patch samples.
  double maxNormalDeviationDeg() const {
    return maxNodeNormalDeviationDeg > maxPatchNormalDeviationDeg ? maxNodeNormalDeviationDeg
                                                                  : maxPatchNormalDeviationDeg;
  }
};

struct CasQualityOptions {
  /// Samples per patch side for folds, distances and normals (>= 2).
  int samplesPerSide = 9;
  /// Area of the reference surface (e.g. surfaceArea() of its mesh); 0 = unknown (no area ratio).
  double referenceArea = 0.0;
};

/// Measures `cas` (which must have its patches), against `reference` if it is not null.
CasQuality measureCasQuality(const CyclidicCas& cas, const ReferenceSurface* reference = nullptr,
                             const CasQualityOptions& options = {});

/// Area of a polygon mesh: the sum of the areas of the triangles of triangulateFaces().
double surfaceArea(const PolygonMesh& mesh);

/// The limits a CAS must meet. Defaults (docs/cas-json.md): no arc of 180° or more and no
/// crossed or folded patch, always; with a reference also turning <= 15°, normal deviation <= 5°
/// (nodes and patch samples) and patch samples within 1% of the reference's diagonal.
struct CasQualityLimits {
  bool allowLongArcs = false;         ///< --allow-long-arcs / "allow_long_arcs"
  bool allowFolds = false;            ///< --allow-folds / "allow_folds"
  double maxTurningDeg = 15.0;        ///< --max-turning / "max_turning_deg" (with a reference)
  double maxNormalDeviationDeg = 5.0; ///< --max-normal-deviation / "max_normal_deviation_deg" (with a reference)
  double maxPatchDistance = 0.01;     ///< --max-patch-distance / "max_patch_distance" (with a reference)
  bool accept = false;                ///< --accept / "accept": keep a CAS that breaks limits (warned)
};

/// How enforceCasQuality names the setting that relaxes a limit.
enum class QualityHintStyle {
  CommandLine, ///< "--max-turning DEG"
  DesignJson   ///< "\"cas\": {\"max_turning_deg\": DEG}"
};

/// One broken limit: what is wrong (naming the worst elements and values) and how to relax it.
struct QualityViolation {
  std::string what;  ///< e.g. "3 arcs of 180 degrees or more (edges 12 (201 deg), 40 (190 deg))"
  std::string relax; ///< e.g. "--allow-long-arcs"
};

/// The limits that `quality` breaks (empty: none). The reference limits apply only when
/// quality.hasReference.
std::vector<QualityViolation> casQualityViolations(const CasQuality& quality, const CasQualityLimits& limits,
                                                   QualityHintStyle style = QualityHintStyle::CommandLine);

/// The gate: throws ComputationError "SUBJECT is not a fair CAS: V1 [relax: FLAG1]; V2 [...];
/// refused (--accept keeps it anyway)" if `quality` breaks a limit, unless limits.accept — then
/// each violation is logged as a warning and the function returns. `subject` names the CAS (e.g.
/// "the cyclidic CAS of mesh.obj"); `offerAccept` false leaves the accept hint out (commands
/// without --accept). Returns the violations (empty when the CAS is fair).
std::vector<QualityViolation> enforceCasQuality(const CasQuality& quality, const CasQualityLimits& limits,
                                                const std::string& subject,
                                                QualityHintStyle style = QualityHintStyle::CommandLine,
                                                const LogFn& log = {}, bool offerAccept = true);

} // namespace dupin
