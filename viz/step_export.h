#pragma once
/// Exact CAD export: cyclide patches, cyclidic cells and circular arcs as a STEP file through
/// OpenCASCADE (issue 16, docs/step.md). The only code that includes OpenCASCADE.
///
/// Patches become rational B-spline surfaces of degree 2 x 2 with one Bézier span and positive
/// weights (STEP and most CAD kernels refuse weights <= 0); a patch whose weights have mixed signs
/// is split by de Casteljau in homogeneous coordinates until every piece has weights of one sign
/// (then negated if negative): the same surface, the same parametrization (a piece over
/// [u0, u1] x [v0, v1] of the patch has exactly these knots). Cells become closed
/// solids bounded by their six faces (sewn, checked with BRepCheck_Analyzer); arcs trimmed circles
/// or straight lines. Every group (a layer) is a named assembly; every element a named part.
#include "cas/cyclidic_cas.h"
#include "common/log.h"
#include "geometry/circular_arc.h"
#include "geometry/cyclide_patch.h"
#include "volume/volume_structure.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace dupin {

/// A rational biquadratic Bézier patch in homogeneous form: h[i + 3 j] = (W_ij X_ij, W_ij),
/// i along u. Weights of any sign; W = 0 is a control point at infinity.
struct RationalBiquadratic {
  std::array<Eigen::Vector4d, 9> h;

  /// The patch of a cyclide (exactly its homogeneous control points and weights).
  static RationalBiquadratic fromCyclide(const CyclidePatch& patch);
  /// Point at (u, v) (evaluated in homogeneous form, then divided).
  Eigen::Vector3d point(double u, double v) const;
  double weight(int i, int j) const { return h[i + 3 * j][3]; }
  /// The same surface restricted to [u0, u1] x [v0, v1], reparametrized to [0, 1]^2 (de Casteljau).
  RationalBiquadratic restricted(double u0, double u1, double v0, double v1) const;
};

/// A piece of a patch with positive weights: `patch` over [0, 1]^2 equals the original patch over
/// [u0, u1] x [v0, v1] (affine map).
struct PositivePiece {
  RationalBiquadratic patch;
  double u0 = 0.0, u1 = 1.0, v0 = 0.0, v1 = 1.0;
};

/// Pieces of `patch` whose weights are all positive, with smallest/largest weight of each piece at
/// least `minWeightRatio`: the patch itself (negated if all its weights are negative) when it has
/// them, else halves in u or v (where the offending weights are) recursively, at most `maxDepth`
/// splits deep. Throws ComputationError when that is not enough (the denominator vanishes in the
/// patch: a point at infinity).
std::vector<PositivePiece> positiveWeightPieces(const RationalBiquadratic& patch, double minWeightRatio = 1e-3,
                                                int maxDepth = 12);

/// What to export.
struct StepContents {
  bool patches = true; ///< the faces of every vertex layer as surfaces
  bool cells = true;   ///< every cell as a closed solid (volume.json only)
  bool arcs = true;    ///< the arcs (horizontal per vertex layer, vertical per cell layer)
};

/// A named rational biquadratic patch (a cyclide face, later also strips' cones).
struct NamedPatch {
  std::string name;
  RationalBiquadratic patch;
};
/// A closed cell bounded by six patches (CyclidicCell::face order).
struct NamedCell {
  std::string name;
  std::array<RationalBiquadratic, 6> faces;
};
struct NamedArc {
  std::string name;
  CircularArc arc;
};
/// A named group of elements (a layer); written as one assembly of parts.
template <class T>
struct NamedGroup {
  std::string name;
  std::vector<T> items;
};

/// Everything a STEP file will hold, independent of where it came from.
struct StepModel {
  std::vector<NamedGroup<NamedPatch>> patchGroups;
  std::vector<NamedGroup<NamedCell>> cellGroups;
  std::vector<NamedGroup<NamedArc>> arcGroups;
  double diagonal = 0.0; ///< bounding-box diagonal of the structure (sets the tolerances)
};

/// The model of a cyclidic CAS: group "layer 0 patches" (parts "layer 0 face F"), "layer 0 arcs"
/// (parts "layer 0 edge E"). `contents.cells` is ignored (a CAS has no cells).
StepModel stepModelFromCas(const CyclidicCas& cas, const StepContents& contents);
/// The model of a 3D structure: per vertex layer k "layer k patches" / "layer k arcs", per cell layer
/// L = 1 .. numLayers "layer L cells" (parts "layer L cell F", F the CAS face below) and "layer L vertical arcs" (parts
/// "layer L vertex V"). Needs the cells (InputError otherwise).
StepModel stepModelFromVolume(const VolumeStructure& volume, const StepContents& contents);

struct StepExportOptions {
  /// Check every solid with BRepCheck_Analyzer (refuse invalid ones with ComputationError).
  bool checkSolids = true;
  /// Sewing tolerance relative to the diagonal.
  double sewingTolerance = 1e-7;
  std::string productName = "dupin"; ///< STEP product name of the file
  /// Length unit of the coordinates (a name of lengthUnits(): m, cm, mm, km, ft, in; empty = m).
  /// Written as the file's unit; coordinates are not scaled.
  std::string units;
  /// Worker threads building the solids (OpenCASCADE modelling on independent shapes); >= 1.
  int threads = 1;
};

struct StepExportSummary {
  int numPatches = 0, numPatchFaces = 0; ///< patches and the B-spline faces written for them
  int numSplitPatches = 0;               ///< patches written as several positive-weight pieces
  int numNegatedPatches = 0;             ///< patches whose weights were all negated
  int numCells = 0, numCellFaces = 0;
  int numArcs = 0, numStraightArcs = 0;
  double minWeightRatio = 1.0; ///< smallest min/max weight ratio of a written surface
};

/// Writes the model to `path` (atomically: a temporary beside it, renamed at the end). Progress and
/// OpenCASCADE's messages go to `log` (OpenCASCADE's own printers are silenced). Throws OutputError
/// if the file cannot be written, ComputationError if a cell does not make a valid closed solid.
StepExportSummary writeStep(const std::string& path, const StepModel& model, const StepExportOptions& options = {},
                            const LogFn& log = {});

} // namespace dupin
