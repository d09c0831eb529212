#pragma once
/// Conformal parameterization of a disk-like triangle mesh (paper §2.1, "Initialization": a planar
/// lattice with the wanted angles is carried to Φ by a conformal map). CGAL's least squares
/// conformal maps (LSCM, Lévy et al. 2002) inside parameterization.cpp only.
#include "mesh/polygon_mesh.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace dupin {

/// (u, v) per vertex of `triangles` (a connected, manifold, consistently oriented triangle mesh
/// with exactly one boundary loop), from LSCM with two pinned boundary vertices, then scaled so
/// that the parameter domain has the surface's area (lengths in (u, v) ≈ lengths on Φ), centred on
/// the origin and oriented like the faces (counter-clockwise triangles stay counter-clockwise).
/// Throws InputError naming `file` if the mesh is not such a disk, or the map folds (a triangle
/// with a negative image: LSCM is not guaranteed one-to-one) in more than `maxFoldedFraction` of
/// the triangles.
std::vector<Eigen::Vector2d> conformalParameterization(const PolygonMesh& triangles, const std::string& file,
                                                       double maxFoldedFraction = 0.01);

/// How a disk is flattened: LSCM (conformal: angles kept, lengths scaled by a varying factor) or
/// CGAL's as-rigid-as-possible local/global method (Liu et al. 2008; λ = 1000, started from
/// LSCM): nearly isometric where Φ is nearly developable, so lattice edges keep their length.
enum class ParameterizationMethod { Lscm, Arap };

/// "lscm", "arap".
const char* toString(ParameterizationMethod method);

/// Whether a parameterization is an embedding.
struct ParameterizationQuality {
  int flippedTriangles = 0; ///< triangles whose image turns clockwise or is degenerate
  /// CGAL's own check of the result (is_one_to_one_mapping: no flipped triangle and no two
  /// triangle images overlapping).
  bool oneToOne = true;
};

/// conformalParameterization() with a choice of method (same normalization and checks);
/// `quality` (optional) receives the fold count and CGAL's one-to-one check.
std::vector<Eigen::Vector2d> parameterizeDisk(const PolygonMesh& triangles, const std::string& file,
                                              ParameterizationMethod method, double maxFoldedFraction = 0.01,
                                              ParameterizationQuality* quality = nullptr);

/// ∫|K| dA of a triangle mesh: the sum of |angle defect| over interior vertices (radians). Small
/// values (≲ 0.1) mean a nearly developable surface.
double totalAbsoluteCurvature(const PolygonMesh& triangles);

} // namespace dupin
