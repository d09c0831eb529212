#pragma once
/// The developable strip model of a cyclidic CAS (paper §4, Figures 18 and 20, Proposition 8).
///
/// Along every edge of one family of flow lines the right circular cone (or cylinder, or plane)
/// tangent to the cyclide patches along that edge; consecutive cones of a flow line share the
/// ruling and the tangent plane at their common node (G1), so each flow line carries one smooth
/// developable strip. Within a face, the cones of its two opposite edges of the family meet in a
/// conic: the middle row of the patch's rational Bézier net (b_10, b_11, b_12 with their weights,
/// proof of Prop. 8); these conics are the seams between neighbouring strips. Every cone is
/// clipped to the part between its edge and the seams of its (one or two) faces, which is the
/// rational (1, 2) Bézier surface with the patch's edge row and middle row as control rows.
/// Definitions and file formats: docs/strips.md.
#include "cas/cyclidic_cas.h"
#include "common/log.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace dupin {

/// Which family of edges carries the strips. `U`: the edges parallel (across quads) to the first
/// edge of face 0 (faces[0][0] -> faces[0][1], the u direction of patch 0); `V`: the others.
enum class StripFamily { U, V };

/// "u" or "v"; and back (throws std::invalid_argument for anything else).
std::string toString(StripFamily family);
StripFamily stripFamilyFromString(const std::string& name);

enum class ConeType { Cone, Cylinder, Plane };
/// "cone", "cylinder", "plane".
std::string toString(ConeType type);

/// A right circular cone, a cylinder of revolution or a plane (the tangent developable along a
/// principal circle of a cyclide).
///  - Cone: `apex`, unit `axis` (pointing from the apex towards the edge's circle), `halfAngle`
///    (radians, in (0, π/2): angle between every ruling and the axis); also the edge's circle on it,
///    centre `point` (on the axis) and `radius`, by which the measures stay exact when the apex is
///    very far (a nearly cylindrical cone).
///  - Cylinder: unit `axis`, `point` on the axis (the edge circle's centre), `radius`.
///  - Plane: unit normal `axis` and a `point` of the plane.
struct TangentCone {
  ConeType type = ConeType::Plane;
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double halfAngle = 0.0, radius = 0.0;

  /// Unit surface normal at a point x of the surface (sign not defined; zero at the apex).
  Eigen::Vector3d normalAt(const Eigen::Vector3d& x) const;
  /// Distance of x from the surface (both nappes of a cone).
  double distance(const Eigen::Vector3d& x) const;
};

/// The tangent developable along the circular arc `arc` of a surface whose unit normal at the arc's
/// start is `normal` (the normals along a principal circle of a cyclide form a right circular cone
/// around the circle's axis, so one normal fixes it). Straight arcs give the plane through the line
/// normal to `normal`. Cylinder / plane when |n·axis| resp. |n·radial| is below `degenerate`.
TangentCone tangentConeAlongArc(const CircularArc& arc, const Eigen::Vector3d& normal, double degenerate = 1e-12);

/// A rational biquadratic Bézier patch with a name: homogeneous control points (W·X, W), index
/// i + 3j, i along the first parameter. The format CyclidePatch uses, without its construction;
/// weights may be negative or zero (then the control point is at infinity), as in CyclidePatch.
struct NamedBezierPatch {
  std::string name;
  std::array<Eigen::Vector4d, 9> homogeneous;
  /// Point at (u, v) in [0, 1]^2 (homogeneous evaluation, then division).
  Eigen::Vector3d point(double u, double v) const;
  /// Cartesian control point (infinite when the weight is 0) and weight.
  Eigen::Vector3d controlPoint(int i, int j) const {
    return homogeneous[i + 3 * j].head<3>() / homogeneous[i + 3 * j].w();
  }
  double weight(int i, int j) const { return homogeneous[i + 3 * j].w(); }
};

/// One edge of the family with its tangent cone, oriented along its flow line (from -> to).
struct StripEdge {
  int edge = -1;          ///< MeshTopology edge index
  int strip = -1;         ///< index into StripModel::strips
  int from = -1, to = -1; ///< vertices in flow direction
  int leftFace = -1;      ///< face left of from -> to (on the side of n × tangent), -1 on the boundary
  int rightFace = -1;     ///< face right of it, -1 on the boundary
  TangentCone cone;
  Eigen::Vector3d normal; ///< the frame normal at `from` the cone was built from
};

/// The part of one edge's cone inside one face: from the edge (v = 0) to the face's seam conic
/// (v = 1), u along the edge in flow direction. Degree (1, 2) elevated to (2, 2).
struct StripPiece {
  int stripEdge = -1; ///< index into StripModel::edges
  int face = -1;
  int side = +1; ///< +1: the face is left of the edge, -1: right
  NamedBezierPatch patch;
};

/// The seam in face `face`: the conic where the cones of its two family edges meet.
struct StripSeam {
  int face = -1;
  std::array<int, 2> stripEdges{{-1, -1}};    ///< the two StripModel::edges bounding the face
  std::array<Eigen::Vector4d, 3> homogeneous; ///< rational quadratic Bézier (W·X, W)
  Eigen::Vector3d planePoint = Eigen::Vector3d::Zero(), planeNormal = Eigen::Vector3d::UnitZ();
  /// Plane frame (x, y axes) and the implicit conic a x² + b xy + c y² + d x + e y + f = 0 in it
  /// (unit coefficient vector), fitted to the samples.
  Eigen::Vector3d xAxis = Eigen::Vector3d::UnitX(), yAxis = Eigen::Vector3d::UnitY();
  std::array<double, 6> coefficients{};
  std::string type;                                ///< "ellipse", "parabola", "hyperbola" or "line"
  std::vector<Eigen::Vector3d> samples;            ///< at parameters k / N, k = 0..N, first stripEdges[0]'s node
  double planeResidual = 0.0, conicResidual = 0.0; ///< relative to the diagonal
  Eigen::Vector3d point(double t) const;
};

/// One developable strip: the cones along one flow line of the family.
struct Strip {
  std::vector<int> edges;    ///< StripModel::edges in flow order
  std::vector<int> vertices; ///< nodes in flow order (edges.size() + 1, or edges.size() if closed)
  bool closed = false;
};

/// A strip developed (unrolled) isometrically into the plane, cut at its first ruling if closed.
struct StripDevelopment {
  /// Per edge: the flow-line arc in the plane (start, end, centre, radius; straight if radius 0).
  struct Arc {
    Eigen::Vector2d start, end, centre;
    double radius = 0.0, sweep = 0.0; ///< sweep: signed angle from start to end around the centre
    double length3d = 0.0;
  };
  std::vector<Arc> arcs;
  /// Per node (as Strip::vertices, plus the closing node again if closed): the node and the ends
  /// of its ruling on the left and right seam (NaN where the strip has no face on that side or the
  /// end is at infinity).
  struct Ruling {
    Eigen::Vector2d node, left, right;
    double leftLength3d = 0.0, rightLength3d = 0.0;
  };
  std::vector<Ruling> rulings;
  /// Per edge and side (0 left, 1 right): the developed seam samples in flow direction (empty if no
  /// face), and the 3D length of the seam.
  std::vector<std::array<std::vector<Eigen::Vector2d>, 2>> seams;
  std::vector<std::array<double, 2>> seamLength3d;
  double maxLengthError = 0.0; ///< relative, over arcs, rulings and seams
};

/// What the construction measured (relative to the bounding-box diagonal where lengths).
struct StripMetrics {
  int numCones = 0, numCylinders = 0, numPlanes = 0;
  double maxTangencyError = 0.0; ///< sin of the angle between patch and cone normals along edges
  int worstTangencyEdge = -1;    ///< StripModel::edges index
  double maxConeResidual = 0.0;  ///< piece samples' distance from their cone / diagonal
  int worstConeResidualEdge = -1;
  double maxG1Error = 0.0;      ///< sin of the angle between consecutive cones' normals on the node's ruling
  int worstG1Edge = -1;         ///< the second edge of the worst pair
  double maxSeamResidual = 0.0; ///< plane and conic fit of the seams / diagonal
  int worstSeamFace = -1;
  double maxLengthError = 0.0; ///< relative, of the developments
  int worstLengthStrip = -1;
};

struct StripModel {
  StripFamily family = StripFamily::U;
  double diagonal = 0.0;
  std::vector<Strip> strips;
  std::vector<StripEdge> edges;
  std::vector<StripPiece> pieces;
  std::vector<StripSeam> seams;
  std::vector<StripDevelopment> developments; ///< per strip
  StripMetrics metrics;
};

struct StripOptions {
  StripFamily family = StripFamily::U;
  int samples = 16;      ///< samples per edge for the tangency and cone measures
  int seamSamples = 128; ///< samples per seam (a multiple of 4: the length estimates extrapolate)
};

/// Builds the strip model of a cyclidic CAS (with patches). Throws InputError naming `file` if the
/// mesh's edges do not split into two families (odd-valence singular vertices: an edge would be of
/// both families), or ComputationError if a seam passes through infinity (a transversal arc of
/// 180° or more). Measures everything in StripMetrics; does not refuse on the measures.
StripModel buildStripModel(const CyclidicCas& cas, const StripOptions& options = {}, const std::string& file = "",
                           const LogFn& log = {});

/// The tolerances the measures are held to (all relative, see StripMetrics).
struct StripTolerances {
  double tangency = 1e-9, g1 = 1e-9, seam = 1e-9, length = 1e-9;
};

/// Throws ComputationError naming `file`, the worst strip / edge / face of the first measure above
/// its tolerance and the CLI flag that relaxes it (--max-tangency-error, --max-g1-error,
/// --max-seam-residual, --max-length-error).
void refuseBadStrips(const StripModel& model, const StripTolerances& tolerances, const std::string& file);

/// The strip model's clipped cones as named rational biquadratic Bézier patches, one per piece, in
/// StripModel::pieces order, named "strip<S>_edge<E>_face<F>" (S strip, E mesh edge, F face). u runs
/// along the edge in flow direction, v from the edge (v = 0, on the CAS) to the seam conic (v = 1).
/// Weights can be zero or negative, as in CyclidePatch (a consumer needing positive weights must
/// convert). For CAD export (STEP) and the strips.vtu writer.
std::vector<NamedBezierPatch> stripPatches(const StripModel& model);

} // namespace dupin
