#pragma once
/// Radius-repetitive quad CAS (paper §3, Definition 6, Figures 13–14): sets E_1 … E_k of arcs that
/// share one radius r_i, with the inverse radii as extra unknowns and the paper's term
///   f_rad = Σ_i Σ_{uv ∈ E_i} (1/r_i − 2 |a_uv × (u − v)| / (|a_uv| |u − v|²))²,
/// and the initialization from level sets of a function on the reference surface (docs/radius-repetition.md).
///
/// Families: the edges of a lattice quad CAS run along the lattice's first direction e1 (family 0,
/// the "flow lines") or its second direction e2 (family 1, the "transverse" edges joining
/// neighbouring flow lines).
///   Along:  the edges of each family-0 flow line share one radius (Figure 14).
///   Across: the family-1 edges joining each pair of neighbouring family-0 flow lines (a strip of
///           quads) share one radius (Figure 13, "transversely radius-repetitive").
/// With `groups` = K > 0 those lines (strips) are clustered by their initial mean curvature into K
/// sets, each with one radius: K bending dies.
#include "mesh/polygon_mesh.h"

#include <Eigen/Core>

#include <nlohmann/json_fwd.hpp>

#include <string>
#include <vector>

namespace ceres {
class Problem;
} // namespace ceres

namespace dupin {

class MeshTopology;
struct LatticeMesh;
struct GeneralCas;

enum class RadiusRepetitionMode { None, Along, Across };

/// "none", "along", "across".
const char* toString(RadiusRepetitionMode mode);

struct RadiusRepetitionOptions {
  RadiusRepetitionMode mode = RadiusRepetitionMode::None;
  /// 0: one radius per flow line (along) or strip (across); K > 0: the lines (strips) clustered
  /// into K radii by their initial mean inverse radius (1D k-means).
  int groups = 0;
  /// Weight of f_rad relative to the constraint weight of the round (it grows ×10 per round with
  /// f_pl, f_cons, f_ang). The bracket is multiplied by the mean edge length (normalized units) so
  /// that it is an angle like the other constraint residuals.
  double weight = 1;
  /// Factor on the weight of the angle terms f_ang that involve a transverse (family-1) edge: the
  /// paper relaxes them for Figure 13 ("a low weight for all angle terms involving the transverse
  /// edges"). In a quad CAS every angle term involves one edge of each family, so < 1 relaxes all
  /// of f_ang; set the s_ang goal to match (--goal-ang).
  double transverseAngleWeight = 1;
  /// The optimization goal and the gate of `dupin fit`: the largest relative radius spread of a
  /// group (RadiusGroups::spread).
  double maxSpread = 1e-6;
  /// f_rad makes the problem stiffer (long flow lines must become curves of constant curvature on
  /// Φ): each round runs this many times GeneralCasOptions::iterationsPerRound Levenberg–Marquardt
  /// iterations at most (a round still ends as soon as all goals hold). More helps large meshes
  /// (docs/radius-repetition.md, "Measured"), costs time on small ones.
  int iterationFactor = 1;
  bool enabled() const { return mode != RadiusRepetitionMode::None; }
  /// Empty if usable, else the reason.
  std::string validate() const;
};

/// The groups of a CAS and how well they hold, measured on the final arcs.
struct RadiusGroups {
  RadiusRepetitionMode mode = RadiusRepetitionMode::None;
  std::vector<int> family;      ///< per edge: 0 (along e1), 1 (along e2), −1 (neither: edges along ∂Φ)
  std::vector<int> groupOfEdge; ///< per edge (GeneralCas::edges order): its group, or −1
  struct Group {
    std::vector<int> edges;
    double radius = 0;        ///< mean radius of the arcs (mesh units; inf when the mean curvature is 0)
    double inverseRadius = 0; ///< mean of the arcs' 1/r (1 / mesh units)
    /// (max 1/r − min 1/r) / max(mean 1/r, 1/diagonal): the relative radius spread, relative to
    /// the radius for radii below the bounding-box diagonal and to the diagonal above it.
    double spread = 0;
  };
  std::vector<Group> groups;
  double maxSpread = 0;
  int worstGroup = -1;
  /// Groups whose radii differ by more than `tolerance` relative (sorted radii; a run within the
  /// tolerance of its first member counts once).
  int distinctRadii(double tolerance) const;
  bool empty() const { return groups.empty(); }
};

/// Families and groups of the edges of a lattice quad CAS (edge e = halfedges 2e, 2e + 1 of
/// `topo`). `inverseRadius` holds each edge's initial 1/r (for the K clustering). Throws
/// InputError ("<arguments>") when the mesh has no lattice parameter points (a user-supplied
/// --init mesh) or no edge of the family, std::invalid_argument for bad options.
RadiusGroups radiusGroups(const MeshTopology& topo, const LatticeMesh& lattice, double angleDeg,
                          const std::vector<double>& inverseRadius, const RadiusRepetitionOptions& options);

/// The inverse radius 2 |a × (v − u)| / (|a| |v − u|²) of the arc from u with start tangent a,
/// regularized by 1e-24 under the root so that its derivative exists for straight arcs. Templated
/// for Ceres' automatic differentiation.
template <typename T>
T arcInverseRadius(const T* u, const T* v, const T* a);

/// The f_rad part of fitGeneralCas(): one inverse radius per group as an unknown (normalized
/// units: 1/r times the diagonal), one residual block per edge of a group.
class RadiusRepetitionTerms {
public:
  /// `x` (3 per vertex) and `a` (3 per halfedge) are the optimization's normalized variables
  /// (they must stay where they are); the groups come from radiusGroups() on their current values.
  RadiusRepetitionTerms(const MeshTopology& topo, const LatticeMesh& lattice, double angleDeg,
                        const RadiusRepetitionOptions& options, const double* x, const double* a);
  bool enabled() const { return options_.enabled(); }
  /// Levenberg–Marquardt iterations per round for `perRound` without f_rad.
  int iterations(int perRound) const { return enabled() ? perRound * options_.iterationFactor : perRound; }
  /// Adds the unknowns and the f_rad blocks; `constraintWeight` is read at every evaluation.
  void addTo(ceres::Problem& problem, const double* constraintWeight, double* x, double* a);
  /// The factor of the angle term between halfedges h1 and h2 (transverseAngleWeight or 1).
  double angleFactor(int h1, int h2) const;
  /// The largest relative spread (RadiusGroups::spread) of the current variables, 0 when disabled.
  double spread(const double* x, const double* a) const;
  const RadiusGroups& groups() const { return groups_; }

private:
  const MeshTopology* topo_;
  RadiusRepetitionOptions options_;
  RadiusGroups groups_;
  std::vector<double> inverseRadius_; ///< per group, normalized
  double scale_ = 1;                  ///< mean edge length (normalized)
  double weight_ = 1;
};

/// The groups with their radii and spreads measured on the arcs of `cas` (mesh units).
RadiusGroups measureRadiusGroups(const GeneralCas& cas, RadiusGroups groups, double diagonal);

/// cas.json's "radius_groups" section (docs/cas-json.md).
nlohmann::json radiusGroupsToJson(const RadiusGroups& groups);

/// The CNC/concrete schedule radii.csv: a header, then one row per arc, "group,radius,edge,v,w",
/// grouped by group. Written atomically; throws OutputError.
void writeRadiusSchedule(const std::string& path, const RadiusGroups& groups, const GeneralCas& cas);

/// What the initialization found (alignRadiusLevelSets()).
struct RadiusLevelSets {
  double angleDeg = 0;  ///< rotation of the parameter plane: e1 now follows the level sets
  double objective = 0; ///< the variation of the curvature quantity along the level sets, best angle
  double objectiveAt0 = 0;
  double meanValue = 0; ///< mean of the quantity (1 / mesh units): κ (along) or κ_n across
};

/// Initialization (paper §3, "Computational issues: Initialization"): the function φ = ⟨uv, n_θ⟩
/// on the reference triangle mesh (n_θ the unit normal of direction θ in the parameter plane) whose
/// level sets vary least in the curvature quantity of the mode — along: the curvature
/// κ = √(κ_n² + κ_g²) of the level sets, κ_n = II(J∇φ)/|∇φ|², κ_g = div(∇φ/|∇φ|); across: the
/// normal curvature across them, II(∇φ)/|∇φ|² — measured as ∫ (∂Q/∂T)² dA, T the unit tangent of the
/// level sets. II from the CGAL jet curvatures of the mesh. θ: a scan of 180 angles, refined by
/// golden-section search. Returns uv rotated by −θ (so the lattice's e1 runs along the level sets).
std::vector<Eigen::Vector2d> alignRadiusLevelSets(const PolygonMesh& triangles, const std::vector<Eigen::Vector2d>& uv,
                                                  RadiusRepetitionMode mode, RadiusLevelSets* info = nullptr);

} // namespace dupin
