#pragma once
/// Mean curvature of a circular arc structure at its nodes, from the normal curvatures of the arcs
/// that meet there (paper §2.3: Lemma 2, Lemma 3 for hexagonal CAS, Definition 4 for right-angled
/// quadrilateral CAS).
///
/// Normal curvature of an arc at a node v with unit normal n_v: the curvature vector of the arc's
/// circle at v projected on n_v, κ_n = κ cos∠(principal normal of the circle, n_v)
/// (CircularArc::signedCurvature). When the arc's tangent at v is perpendicular to n_v this is the
/// paper's Lemma 3, κ_n(vw) = 2⟨(w − v)/‖w − v‖², n_v⟩ (the third coordinate of the image of w
/// under the inversion about v, doubled).
///
/// The arcs at a node are grouped into *families*: arcs whose tangents at the node are parallel or
/// opposite (one flow line through the node, or both halves of it). The mean curvature is the mean
/// over the families of the family's average normal curvature (Definition 4). By Lemma 2 this is
/// the surface's mean curvature (κ1 + κ2)/2 when the k families are regularly arranged — their
/// tangent lines 180°/k apart, k ≥ 2: two families at right angles (quad CAS, also at boundary
/// nodes of valence 3 and corners of valence 2), or three at 60° (hex CAS with arcs at 120°,
/// triangular CAS). At other nodes (a boundary node of a hex CAS with two arcs, a quad CAS with
/// another angle than 90°, a node with one arc) the arcs do not determine the mean curvature:
/// the value there is NaN (null in cas.json).
///
/// Sign convention: κ_n > 0 when the arc bends toward n_v, so H n_v is the mean curvature vector
/// (it points to the concave side). On a sphere of radius R whose normals point outward (dupin's
/// orientation for `dupin generate sphere`) every node has H = −1/R; with normals toward the centre
/// H = +1/R. Units: 1 / (mesh units).
#include "cas/cyclidic_cas.h"
#include "cas/general_cas.h"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <vector>

namespace dupin {

struct MeanCurvatureOptions {
  /// Largest deviation, in degrees, of the angles between the families' tangent lines from the
  /// regular 180°/k for the node's mean curvature to count as defined (a right-angled cyclidic CAS
  /// is exact; a converged general CAS is within its s_ang goal, about 0.01°).
  double regularityToleranceDeg = 1.0;
  /// Tangents within this angle (degrees) of each other or of each other's opposite belong to one
  /// family (on a right-angled CAS opposite tangents are exactly opposite; a larger value would
  /// merge distinct directions, e.g. at the clipped boundary of a hex CAS).
  double familyToleranceDeg = 1.0;
};

/// One arc at a node: its unit tangent there (pointing along the arc) and its normal curvature.
struct ArcAtNode {
  Eigen::Vector3d tangent;
  double normalCurvature = 0.0;
};

/// The mean curvature at one node with unit normal `normal` from the arcs meeting there (see the
/// file comment): mean over families of their average normal curvature, NaN if the families are
/// not regularly arranged (or there are fewer than two).
double nodeMeanCurvature(const std::vector<ArcAtNode>& arcs, const Eigen::Vector3d& normal,
                         const MeanCurvatureOptions& options = {});

/// Per vertex of a cyclidic CAS: Definition 4 with the frame normals n (the third frame axis) and
/// the arcs of CyclidicCas::edges (a_vw at v, a_wv at w). NaN where undefined.
std::vector<double> meanCurvature(const CyclidicCas& cas, const MeanCurvatureOptions& options = {});

/// Per vertex of a general CAS (dupin fit): Lemma 3 for hex CAS, Definition 4 for quad CAS, the
/// same rule for triangular ones, with GeneralCas::normals. NaN where undefined.
std::vector<double> meanCurvature(const GeneralCas& cas, const MeanCurvatureOptions& options = {});

/// Min, max and mean of the defined (finite) values, and how many are undefined.
struct MeanCurvatureSummary {
  int defined = 0, undefined = 0;
  double min = 0.0, max = 0.0, mean = 0.0;
};
MeanCurvatureSummary summarizeMeanCurvature(const std::vector<double>& values);

/// The cas.json array "mean_curvature": one number per vertex, null where undefined.
nlohmann::json meanCurvatureToJson(const std::vector<double>& values);

} // namespace dupin
