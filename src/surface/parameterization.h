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

} // namespace dupin
