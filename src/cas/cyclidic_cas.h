#pragma once
/// Cyclidic circular arc structures: a circular quad mesh plus propagated frames, its arcs and
/// its exact Dupin-cyclide patches (paper §4, Prop. 7).
#include "cas/circularity.h"
#include "cas/frame_field.h"
#include "cas/reference_frames.h"
#include "common/log.h"
#include "geometry/cyclide_patch.h"
#include "mesh/mesh_topology.h"
#include "mesh/polygon_mesh.h"

#include <string>
#include <vector>

namespace dupin {

/// One arc of the structure: from vertex v to vertex w with unit end tangents a_vw (at v, along the
/// arc) and a_wv (at w, pointing back along the arc), as in the paper's Figure 4.
struct CasEdge {
  int v = -1, w = -1;
  Eigen::Vector3d avw, awv;
};

/// The measures of the paper's Figure 23 that apply to a cyclidic CAS, plus exactness checks.
/// Lengths are relative to the bounding-box diagonal (objects "scaled to size 1"), angles in degrees.
struct CasMetrics {
  int numVertices = 0, numEdges = 0, numFaces = 0;
  int numSingularVertices = 0;
  int numUmbilicPatches = 0;   ///< faces on a sphere or plane (orthogonality fallback used)
  int numLongArcs = 0;         ///< arcs of 180° or more (legal only as degenerate cases)
  double diagonal = 0.0;       ///< bounding-box diagonal, mesh units
  double maxCircularity = 0.0; ///< relative
  int worstCircularFace = -1;
  double sPl = 0.0;   ///< max |90° - angle(a_vw, n_v)|, degrees
  double sCons = 0.0; ///< max |rho_vw(a_vw) - a_wv|
  double sSymm = 0.0; ///< max |rho_vw(n_v) - n_w|
  double sAng = 0.0;  ///< max |<a_uv, a_uw> - cos 90°| over consecutive edges at a vertex
  double holonomyFace = 0.0, holonomyCycle = 0.0, holonomySingular = 0.0;
  int labelSeamEdges = 0;
  double maxNormalDeviationDeg = 0.0; ///< propagated normals vs. the mesh's vertex normals
  double meanNormalDeviationDeg = 0.0;
  double maxPatchPurity = 0.0; ///< max relative real part of the QB patches (exactness check)
  /// Max |cos| between f_u and f_v on a 5 x 5 grid of every patch: a principal patch is orthogonal
  /// (the purity above cannot see a wrong weight scale on an umbilic face).
  double maxPatchOrthogonalityError = 0.0;
  int numUmbilicRootsNotFound = 0; ///< umbilic patches whose scale condition had no sign change
  /// Torn edges: the patches on either side of an edge must start along the edge's stored arc
  /// (a_vw at v, a_wv at w). Per edge the largest |unit side tangent of an adjacent patch − stored
  /// tangent| over its ends and faces; an edge above kTornEdgeTolerance is torn (its two patches
  /// meet in different curves). Around an interior vertex of valence 3 or 5, or along a loop with
  /// non-trivial holonomy, a cyclidic CAS cannot avoid them (issue 13). Zero without patches.
  double maxPatchSideMismatch = 0.0;
  int numTornEdges = 0;
  int worstTornEdge = -1;
  std::vector<int> tornEdges; ///< all of them, ascending
};

/// Side-tangent mismatch above which an edge counts as torn (exact constructions reach ~1e-13).
constexpr double kTornEdgeTolerance = 1e-7;

/// A cyclidic CAS.
struct CyclidicCas {
  PolygonMesh mesh;
  std::vector<Frame> frames;         ///< per vertex (e1, e2, n)
  std::vector<std::int8_t> labels;   ///< per halfedge of MeshTopology(mesh): which frame axis is a_vw
  std::vector<CasEdge> edges;        ///< per edge of MeshTopology(mesh)
  std::vector<CyclidePatch> patches; ///< per face; corner (0,0) at faces[f][0], (1,0) at faces[f][1]
  HolonomyReport holonomy;
  CasMetrics metrics;
};

/// How the 3 free parameters of the CAS (the start frame of each connected component) are chosen.
enum class StartFrameChoice {
  FlowCircles, ///< bestStartFrames(): arcs continue the net's flow lines as circles (Möbius invariant)
  MeshNormals, ///< meshNormalStartFrames(): Euclidean fit to vertex normals and chords (the old choice)
};

struct CasOptions {
  /// Largest accepted face circularity, relative to the bounding-box diagonal.
  double tolerance = 1e-9;
  /// Build the cyclide patches (the expensive part on huge meshes).
  bool buildPatches = true;
  /// Accept torn edges (CasMetrics::tornEdges) instead of refusing the structure: they are then
  /// listed in the result (cas.json "torn_edges"), and the patches on either side of them do not
  /// share their side curve. The caller then decides (refuseTornEdges, describeTornEdges).
  bool allowTornEdges = false;
  /// The start frames without a reference surface, and the initial guess with one.
  StartFrameChoice startFrames = StartFrameChoice::FlowCircles;
  /// If given (not owned; must outlive the call), the start frames are then chosen for closeness
  /// to it: referenceStartFrames(), starting from `startFrames`.
  const ReferenceSurface* reference = nullptr;
};

/// Builds the cyclidic CAS interpolating a circular quad mesh: validates the mesh (quads,
/// manifold, no NaN or zero-length edges; faces are reoriented consistently if needed), measures
/// circularity and refuses a face above `options.tolerance` (InputError naming `file`, the face and
/// its residual), chooses the start frames (options.startFrames, then options.reference),
/// propagates, checks holonomy, and builds one exact patch per face. Refuses torn edges (ComputationError naming the
/// worst edges, the singular vertices and the option that accepts them) unless `options.allowTornEdges`.
CyclidicCas buildCyclidicCas(const PolygonMesh& mesh, const CasOptions& options, const std::string& file = "",
                             const LogFn& log = {});

/// The same structure built from given vertices, frames and halfedge labels (e.g. read from a file
/// or offset), without re-choosing the frames: edges, patches, holonomy and metrics are recomputed.
/// The mesh must be consistently oriented, manifold quads.
CyclidicCas casFromFrames(const PolygonMesh& mesh, const std::vector<Frame>& frames,
                          const std::vector<std::int8_t>& labels, bool buildPatches = true);

/// The offset at constant distance d along the propagated normals: vertices v + d n_v with the same
/// frames (again a circular mesh and a cyclidic CAS; GEOMETRY.md).
CyclidicCas offsetCas(const CyclidicCas& cas, double distance);

/// Recomputes the metrics of a structure from its mesh, frames, edges and patches.
CasMetrics computeCasMetrics(const CyclidicCas& cas, const MeshTopology& topo);

/// One line on the torn edges of a structure (CasMetrics::tornEdges) and their causes (singular
/// vertices, non-circular faces, a ring's holonomy, patches along the other arc); empty if none.
std::string describeTornEdges(const CyclidicCas& cas);

/// Throws ComputationError (naming `file`, the worst edges, the causes, what to change and
/// --allow-torn-edges) if the structure has torn edges.
void refuseTornEdges(const CyclidicCas& cas, const std::string& file);

/// Per edge (MeshTopology numbering): the largest |unit side tangent − stored arc tangent| of the
/// patches on either side, at both ends (0 on a consistent structure; CasMetrics::tornEdges).
/// Requires the patches.
std::vector<double> patchSideMismatch(const CyclidicCas& cas, const MeshTopology& topo);

/// The patch of face f built from the frame at its first vertex (face-local labels).
CyclidePatch buildFacePatch(const PolygonMesh& mesh, const MeshTopology& topo, const std::vector<Frame>& frames,
                            const std::vector<std::int8_t>& labels, int f);

} // namespace dupin
