#pragma once
/// Variable-distance offset layers: the next layer of a 3D circular net that best matches target
/// thicknesses while keeping every new face exactly circular (paper §5).
#include "common/log.h"
#include "mesh/polygon_mesh.h"
#include "volume/grid_layout.h"

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace dupin {

/// One cell of the layer being solved, as CyclidicCell builds it: its four corners on the layer
/// below in CyclidicCell order ((u, v) = (0,0), (1,0), (0,1), (1,1); vertex indices) and the frame
/// of the layer below at corner (0,0): t1 toward corner (1,0), t2 toward (0,1), t3 the layer
/// normal. The cell's top corners are the new layer's vertices at the same indices.
struct LayerCell {
  std::array<int, 4> corners{};
  Eigen::Vector3d t1, t2, t3;
};

/// A thickness wish inside a cell (issue 13: thickness is a property of the cell, not of the
/// vertex chord): at parameter (u, v) of cell `cell`, for the chord from the bottom face to the top
/// face along the vertical coordinate line (CyclidicCell::shape's thickness). NaN = none.
struct InteriorWish {
  int cell = 0;
  double u = 0.5, v = 0.5;
  double target = NAN, lower = NAN, upper = NAN;
  /// Residual of a thickness t (0 when the wish is met).
  double residual(double t) const;
};

/// Desired thickness of one layer per base vertex (mesh units): either targets, or bounds, or
/// both (a vertex with lower <= upper is penalized only outside [lower, upper]; NaN targets are
/// ignored). Thickness = |q_v - p_v|, the chord of the vertical arc at v. Optionally also inside the
/// cells (`cells`, `interior`): the layer solves then fit those wishes as well, so that a layer
/// cannot meet its wish at the vertices only (thin or thick between them).
struct ThicknessTarget {
  std::vector<double> target;         ///< per vertex; empty = none
  std::vector<double> lower;          ///< per vertex; empty = none
  std::vector<double> upper;          ///< per vertex; empty = none
  std::vector<LayerCell> cells;       ///< the cells of the layer (needed by `interior`)
  std::vector<InteriorWish> interior; ///< wishes inside the cells; empty = vertices only
  /// Residual of a thickness t at vertex v (0 when the wish is met).
  double residual(int v, double t) const;
};

/// The thickness inside `cell` at the sample points (u_i, v_i): bottom corners from `base`, top
/// corners `top` (CyclidicCell order). Empty if the cell cannot be built (degenerate corners).
std::vector<double> cellThicknessAt(const LayerCell& cell, const std::vector<Eigen::Vector3d>& base,
                                    const std::array<Eigen::Vector3d, 4>& top,
                                    const std::vector<std::pair<double, double>>& uv);

/// Largest |residual| of the interior wishes of `wish` for the layer `layer` over `base` (0 if none).
double maxInteriorThicknessError(const std::vector<Eigen::Vector3d>& base, const std::vector<Eigen::Vector3d>& layer,
                                 const ThicknessTarget& wish);

struct LayerSolveOptions {
  int maxIterations = 100;
  /// Weight of the sideways part of each vertical chord (across the offset direction of the layer
  /// below) against the thickness residuals: a layer may meet its wish only as far as it can without
  /// sliding its vertices sideways, which bends the vertical arcs and folds or pinches the cells
  /// between the vertices (issue 13). 0: the thickness wish alone.
  double slideWeight = 0.03;
  LogFn log;            ///< per-iteration progress lines (Info) for solves over a second
  bool progress = true; ///< emit progress lines at all
};

struct LayerSolveResult {
  std::vector<Eigen::Vector3d> layer; ///< per base vertex
  std::string method;                 ///< how the layer was parametrized
  int numParameters = 0;              ///< 3 + m + n on grids
  int iterations = 0;
  double seconds = 0.0;
  double initialCost = 0.0, finalCost = 0.0;
  double maxThicknessError = 0.0, rmsThicknessError = 0.0; ///< of the wish residuals, mesh units
  double maxInteriorThicknessError = 0.0; ///< of the interior wishes (ThicknessTarget::interior), mesh units
  double maxCircularity = 0.0;            ///< new vertical and top faces, relative to the bounding-box diagonal
  bool converged = false;
  /// The layer slid sideways: a vertical chord turns more than 30 degrees from the offset direction
  /// (its cells would fold or pinch); `message` says so.
  bool slid = false;
  std::string message; ///< the solver's termination message
};

/// The layer over a grid built from Cauchy data: a free start point q(0,0) (3 parameters), one
/// circle parameter per step along the first row (m) and the first column (n) — each new
/// vertex lies on the circle through the two base vertices and the previous new vertex — and
/// Miquel closure for every other vertex. Every vertical and top face is circular by
/// construction. `params` = [q00 - p00 (3), s_1..s_m, t_1..t_n].
std::vector<Eigen::Vector3d> buildCauchyLayer(const std::vector<Eigen::Vector3d>& base, const GridLayout& grid,
                                              const std::vector<double>& params);

/// The Cauchy parameters of an existing circular layer (e.g. a constant offset).
std::vector<double> cauchyParameters(const std::vector<Eigen::Vector3d>& base, const GridLayout& grid,
                                     const std::vector<Eigen::Vector3d>& layer);

/// Least-squares fit of the thickness wishes over the 3 + m + n Cauchy parameters (Ceres
/// Levenberg–Marquardt, exact derivatives by forward propagation through the construction),
/// starting from `initial` (a circular layer, e.g. a constant-distance offset).
LayerSolveResult solveGridLayer(const std::vector<Eigen::Vector3d>& base, const GridLayout& grid,
                                const std::vector<Eigen::Vector3d>& initial, const ThicknessTarget& wish,
                                const LayerSolveOptions& options);

/// Largest circularity (relative to the bounding-box diagonal of both layers) of the vertical
/// faces (one per mesh edge) and the faces of `layer`, for the quads `faces` and edges `edges`.
double layerCircularity(const std::vector<Eigen::Vector3d>& base, const std::vector<Eigen::Vector3d>& layer,
                        const std::vector<std::vector<int>>& faces, const std::vector<std::pair<int, int>>& edges);

} // namespace dupin

namespace dupin {

/// Options of the general (any quad mesh) layer solve.
struct ConstrainedLayerOptions {
  int rounds = 6;              ///< penalty rounds; the circularity weight grows x10 per round
  int iterationsPerRound = 15; ///< Levenberg–Marquardt iterations per round
  int polishIterations = 30;   ///< final Gauss–Newton on the circularity constraints alone
  double tolerance = 1e-10;    ///< required max circularity relative to the bounding-box diagonal
  double slideWeight = LayerSolveOptions{}.slideWeight; ///< of the grid Cauchy fit (LayerSolveOptions)
  LogFn log;
};

/// The next layer over any quad mesh (boundaries and singular vertices allowed): unknowns are the
/// new vertex positions; every vertical quad (one per edge) and every new face must be circular
/// (two smooth residuals per quad: coplanarity det(b-a, c-a, d-a) and |d - o|^2 - |a - o|^2 with o
/// the circumcentre of a, b, c). Penalty rounds with growing weights trade thickness wishes against
/// circularity; a final Gauss–Newton solve on the constraints alone projects onto the circular
/// layers, so the result is circular to `tolerance` or the result says it is not.
LayerSolveResult solveConstrainedLayer(const std::vector<Eigen::Vector3d>& base,
                                       const std::vector<std::vector<int>>& faces,
                                       const std::vector<std::pair<int, int>>& edges,
                                       const std::vector<Eigen::Vector3d>& initial, const ThicknessTarget& wish,
                                       const ConstrainedLayerOptions& options);

} // namespace dupin

namespace dupin {

/// The next layer over a quad mesh, by the best available method: on grids the 3 + m + n Cauchy
/// parameters are fitted first (fast, exact family); if that result is circular to
/// `options.tolerance` it is only projected (rounding clean-up), otherwise — and on meshes that
/// are not grids — the constrained solve over all vertices runs from the better of the two starts.
/// `initial` must be a circular layer of constant-distance offsets (v + d n_v); the solve starts from
/// the offset distance along those directions that best meets the wishes, so the result is never
/// worse than the best constant offset. `topo` must be the topology of the base mesh.
LayerSolveResult solveLayer(const PolygonMesh& baseMesh, const MeshTopology& topo,
                            const std::vector<Eigen::Vector3d>& initial, const ThicknessTarget& wish,
                            const ConstrainedLayerOptions& options);

} // namespace dupin
