#pragma once
/// Design files (docs/design-json.md): the base of a multilayer shell, its layers and thicknesses,
/// and the outputs to write. Also the layer wishes shared by `dupin volume` and `dupin shell`.
#include "cas/cas_quality.h"
#include "common/log.h"
#include "mesh/circular_nets.h"
#include "surface/curvature_network.h"
#include "volume/layer_solver.h"
#include "volume/volume_structure.h"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace dupin {

/// What one layer should be: a constant, a per-vertex field, an expression of the position, or
/// bounds. Thickness = chord |q_v - p_v| of the vertical arc, mesh units.
struct LayerWish {
  enum class Kind { Constant, Field, Expression, Bounds } kind = Kind::Constant;
  double value = 0.0;
  std::vector<double> field;
  std::string expression; ///< variables x, y, z (vertex of the layer below), r, h, k
  double lower = 0.0, upper = 0.0;
  std::string source; ///< file named in errors
  std::string describe() const;
};

/// The variables an expression may use, in evaluation order.
const std::vector<std::string>& thicknessVariables();

/// Per-vertex numbers from a text file (whitespace separated, '#' comments): N values (every
/// layer) or N*layers values (one line per vertex). Positive and finite; InputError otherwise.
std::vector<std::vector<double>> readThicknessField(const std::string& path, int numVertices, int layers);

/// Parses the "layers" array of a design file. Relative field paths are taken from `folder`.
std::vector<LayerWish> parseLayerWishes(const nlohmann::json& layers, const std::string& file,
                                        const std::string& folder, int numVertices);

/// The per-vertex wish of layer `layer` (0-based) over the vertices `below`.
ThicknessTarget thicknessTargets(const LayerWish& wish, const std::vector<Eigen::Vector3d>& below, double zmin,
                                 int layer);

/// How each layer was made (stored under "solve" in volume.json).
struct LayerReport {
  int layer = 0;
  std::string wish, method;
  int parameters = 0, iterations = 0;
  double seconds = 0.0, maxCircularity = 0.0, maxThicknessError = 0.0, rmsThicknessError = 0.0;
  double maxInteriorThicknessError = 0.0; ///< of the wishes inside the cells (mid-edges, centres)
  int worstVertex = -1;
  nlohmann::json toJson() const; ///< without timings (files stay byte-identical)
};

struct StackOptions {
  double tolerance = 1e-10; ///< required face circularity, relative
  std::string units;        ///< length units for messages (common/units.h); empty: not given
  std::string casSource;    ///< where the CAS came from (a cas.json, a mesh), named in errors about it
  /// A layer whose mean thickness is below `minRelativeThickness` or above `maxRelativeThickness`
  /// times the bounding-box diagonal of the CAS gets a warning (the design's units may be wrong).
  double minRelativeThickness = 1e-4, maxRelativeThickness = 0.2;
  /// A cell thinner inside than this fraction of its corner thickness is refused (pinched).
  double minThicknessRatio = kPinchRatio;
  /// A layer off its thickness is refused: a vertex whose chord misses its target (or leaves its
  /// bounds) by more than this fraction of it, or a cell thinner or thicker anywhere inside (the
  /// chords of its vertical lines) than this fraction below the smallest / above the largest wish
  /// at its corners (their targets, or their bounds).
  double thicknessTolerance = kThicknessTolerance;
  /// Fit the wishes inside the cells too (mid-edges and centres; ThicknessTarget::interior), not
  /// only at the vertices. false: the vertex chords alone (for experiments and comparisons).
  bool interiorWishes = true;
  LogFn log;
};

/// Stacks the layers over the CAS: constant wishes are exact offsets along the frames of the layer
/// below, the others are solved (solveLayer). Throws ComputationError if a layer cannot be made
/// circular to the tolerance, InputError (naming the wish's `source`) if a thickness is absurd
/// (over 1e6 bounding-box diagonals) or the cells fold (an inverted cell); when the cells of the
/// first layer fold even at a thickness of 1e-4 diagonals the CAS itself is the cause, and the error
/// is a ComputationError that says so. Warns (options.log) when a layer's mean thickness is outside
/// [minRelativeThickness, maxRelativeThickness] diagonals. Returns the structure
/// with cells and metrics (thickness errors set).
VolumeStructure buildLayeredStructure(const CyclidicCas& cas, const std::vector<LayerWish>& wishes,
                                      const StackOptions& options, std::vector<LayerReport>* reports);

/// A `generate` recipe: the keys of `dupin generate` (kind, rows, cols, azimuth [deg, deg], closed,
/// radius, height, polar, waist_radius, waist_height, shape, z_range, major_radius, minor_radius,
/// tube, mobius [cx, cy, cz, r], invert [cx, cy, cz, r]); unknown keys are refused.
CircularNetSpec circularNetSpecFromJson(const nlohmann::json& recipe, const std::string& file,
                                        const std::string& keyPrefix);

/// Everything a design file says.
struct Design {
  std::string file, folder;
  std::string name;
  std::string units;                       ///< "units": m, cm, mm, km, ft or in; empty if not given (common/units.h)
  std::optional<std::string> meshPath;     ///< base: a circular mesh file
  std::optional<CircularNetSpec> generate; ///< or a generate recipe
  /// or a reference surface Φ: network (curvature lines) -> circularize (near Φ) -> base mesh
  struct SurfaceBase {
    std::string path;                 ///< triangle mesh: OBJ, OFF, PLY or STL
    NetworkOptions network;           ///< spacing, or rows and cols; smoothing
    double circularTolerance = 1e-10; ///< circularization goal, relative to the diagonal
    /// "min_coverage": refuse a fit whose network covers less of Φ's area than this (kMinCoverage).
    double minCoverage = 0.5; // kMinCoverage (cas/cyclidic_fit.h)
  };
  std::optional<SurfaceBase> surface;
  double casTolerance = 1e-9;
  /// "cas": the quality limits of the CAS (allow_long_arcs, allow_folds, max_turning_deg,
  /// max_normal_deviation_deg, max_patch_distance, accept; cas/cas_quality.h).
  CasQualityLimits casLimits;
  std::vector<LayerWish> layers;
  nlohmann::json layersJson; ///< kept for parsing once the vertex count is known
  double solveTolerance = 1e-10;
  struct Outputs {
    bool cas = true;
    bool vtk = true;
    int subdivide = 0;
    bool vdb = true;
    double voxel = 0.0;       ///< 0: diagonal / 400
    bool isosurfaces = false; ///< also write isosurface_GRID.vtp, the zero isosurface of each level set
    bool tets = false;
    std::string tetSwitches = "pq1.414a";
    double tetMaxVolume = 0.0;
    bool png = true;
    int pngWidth = 1600, pngHeight = 1000;
    bool step = false; ///< shell.step (docs/step.md)
    /// "outputs.step.what": what shell.step holds, a subset of {"patches", "cells", "arcs"}.
    std::vector<std::string> stepWhat{"cells"};
  } outputs;
};

/// Reads and validates a design file; errors name the file and the bad key. The layers are
/// parsed by parseLayerWishes once the base mesh is known (Design::layersJson). `dupin volume`
/// reads design files without a base (`requireBase` false).
Design readDesign(const std::string& path, bool requireBase = true);
/// The same for a parsed document; `path` names the file in errors and relative mesh paths are
/// taken from its folder.
Design designFromJson(const nlohmann::json& doc, const std::string& path, bool requireBase = true);

} // namespace dupin
