#pragma once
/// Planar glass panels of a cyclidic CAS (paper §4): the four vertices of every face of a cyclidic
/// CAS are concyclic, hence coplanar, so each cyclide patch can be replaced by the flat quad through
/// its corners. Measures per panel (planarity, size, the gap to the patch it replaces), the panel
/// flattened isometrically into its plane, and a cutting sheet that lays the flat outlines out
/// without overlaps. Definitions: docs/panels.md.
#include "cas/cyclidic_cas.h"
#include "geometry/cyclide_patch.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace dupin {

/// How the gap between a panel and its patch is measured.
struct PanelOptions {
  /// The patch is sampled on the (n + 1) × (n + 1) grid of parameters (i/n, j/n), i, j = 0 .. n
  /// (corners and sides included); the largest distance found is then refined by a local search in
  /// (u, v) around the best sample (step 1/n halved down to 1e-7).
  int samplesPerSide = 16;
};

/// One planar panel: the flat quad through the four corners of a face of a cyclidic structure.
/// Lengths in mesh units unless said otherwise.
struct Panel {
  int layer = 0; ///< vertex layer: 0 = the CAS, k = the top of cell layer k of a 3D structure
  int face = -1; ///< face index of the CAS
  /// Corners in the face's (counter-clockwise) order, exact positions from the structure, and their
  /// vertex indices in it (CAS vertices, or k·N + v in a 3D structure).
  std::array<Eigen::Vector3d, 4> vertices;
  std::array<int, 4> vertexIds{{-1, -1, -1, -1}};
  /// The least-squares plane of the corners: through their centroid, unit normal oriented like the
  /// structure's frame normals at the corners (the side the faces are counter-clockwise from).
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::UnitZ();
  /// Orthonormal basis of the plane: xAxis along the first edge (v1 − v0, projected), yAxis = normal × xAxis.
  Eigen::Vector3d xAxis = Eigen::Vector3d::UnitX(), yAxis = Eigen::Vector3d::UnitY();
  double planeDistance = 0.0;          ///< largest distance of a corner from the plane
  double planarity = 0.0;              ///< planeDistance / the structure's bounding-box diagonal
  std::array<double, 4> edgeLengths{}; ///< |v_{i+1} − v_i|, i = 0 .. 3 (3D)
  std::array<double, 2> diagonals{};   ///< |v2 − v0|, |v3 − v1| (3D)
  double area = 0.0;                   ///< area of the flat quad (its outline, shoelace formula), mesh units²
  double circumradius = 0.0;           ///< radius of the circle through the flat corners (least squares)
  bool crossed = false;                ///< the outline crosses itself (corners not in convex position)
  /// The panel in its plane: corner i at ((v_i − c)·xAxis, (v_i − c)·yAxis), c the centroid. A
  /// rotation of the plane to z = 0, so the six distances between the corners are kept (up to the
  /// corners' distance from the plane). Counter-clockwise seen from the side the normal points to.
  std::array<Eigen::Vector2d, 4> outline;
  /// Gap to the patch: the largest distance from a point of the cyclide patch to the panel (the flat
  /// quad, interior included), i.e. the one-sided Hausdorff distance patch → panel; and at which
  /// patch parameter (u, v) it was found. Sag: the largest distance of a patch point from the plane
  /// (the height of the patch over the glass). gap >= sag; they differ where the patch's sides bow
  /// out beyond the panel's straight edges. Both 0 until measurePanelGap().
  double gap = 0.0, sag = 0.0;
  Eigen::Vector2d gapParameter = Eigen::Vector2d::Zero();
};

/// Summary over a set of panels; "worst" entries index the panel vector.
struct PanelSummary {
  int numPanels = 0, numLayers = 0, numCrossed = 0;
  double diagonal = 0.0; ///< bounding-box diagonal of the structure, mesh units
  double maxPlanarity = 0.0;
  int worstPlanarityPanel = -1;
  double maxGap = 0.0, maxSag = 0.0; ///< mesh units
  int worstGapPanel = -1;
  double minEdge = 0.0, maxEdge = 0.0, minArea = 0.0, maxArea = 0.0, totalArea = 0.0, maxCircumradius = 0.0;
};

/// Distance from `point` to the flat quad of `panel` (interior included): |height over the plane| if
/// its projection falls inside the outline, else the distance to the nearest outline edge in 3D.
double distanceToPanel(const Panel& panel, const Eigen::Vector3d& point);

/// The panel through four corners: best-fit plane (oriented along `up`, e.g. the sum of the corner
/// normals), planarity relative to `diagonal`, edge lengths, diagonals, area, circumradius and the
/// flat outline. No gap yet.
Panel makePanel(const std::array<Eigen::Vector3d, 4>& corners, const Eigen::Vector3d& up, double diagonal);

/// Measures gap and sag of `panel` against the patch over it (PanelOptions::samplesPerSide).
void measurePanelGap(Panel& panel, const CyclidePatch& patch, const PanelOptions& options = {});

/// One panel per face of a cyclidic CAS (layer 0), gap measured against cas.patches (required: the
/// CAS must have been built with its patches). Relative to the bounding-box diagonal of the CAS.
std::vector<Panel> casPanels(const CyclidicCas& cas, const PanelOptions& options = {});

PanelSummary summarizePanels(const std::vector<Panel>& panels, double diagonal);

/// The panels above `maxPlanarity` (relative), worst first.
std::vector<int> nonPlanarPanels(const std::vector<Panel>& panels, double maxPlanarity);

/// Throws ComputationError naming `file`, the worst panels (layer, face, planarity) and the option
/// that relaxes the limit (--max-planarity) if a panel is not planar to `maxPlanarity` of the
/// diagonal; likewise for crossed outlines (--allow-crossed) unless `allowCrossed`.
void refuseBadPanels(const std::vector<Panel>& panels, double maxPlanarity, bool allowCrossed, const std::string& file);

/// The cutting sheet: every panel's outline placed in the sheet's plane (x to the right, y down, as
/// in SVG), rotated (never mirrored) so that its bounding box is smallest, packed into shelves
/// (rows) without overlaps, each vertex layer starting on a new shelf below a heading.
struct PanelSheetOptions {
  /// Space between panels and around the sheet, mesh units; 0 = 4% of the median longest panel edge.
  double margin = 0.0;
  /// Width of the sheet, mesh units; 0 = about square (the square root of the panels' total
  /// bounding-box area, at least the widest panel).
  double width = 0.0;
};

struct PanelSheet {
  struct Placement {
    std::array<Eigen::Vector2d, 4> outline; ///< corners in sheet coordinates (same order as Panel::vertices)
    Eigen::Vector2d labelPosition;          ///< the centroid of the outline
    double labelSize = 0.0;                 ///< font size that fits the label into the panel
    double rotationDeg = 0.0;               ///< rotation applied to Panel::outline (after y → −y)
  };
  std::vector<Placement> placements; ///< per panel
  struct Heading {
    int layer = 0;
    double y = 0.0; ///< baseline of the heading
  };
  std::vector<Heading> headings; ///< one per vertex layer, above its shelves
  double width = 0.0, height = 0.0, margin = 0.0, headingSize = 0.0;
};

/// Lays out the flattened panels (shelf packing: per layer, panels sorted by height, left to right,
/// a new shelf when the row is full).
PanelSheet layoutPanelSheet(const std::vector<Panel>& panels, const PanelSheetOptions& options = {});

/// "L0 F12": the label of a panel on the sheet (vertex layer, face).
std::string panelLabel(const Panel& panel);

} // namespace dupin
