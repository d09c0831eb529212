#pragma once
/// Initial meshes of general CAS (paper §2.1, "Initialization"): a planar lattice with the wanted
/// angles between edges — quads with angle α, regular hexagons (120°), equilateral triangles
/// (60°) — laid over the conformal parameter domain of Φ, clipped to its boundary (edges that
/// cross ∂Φ end at a new vertex on ∂Φ; consecutive such vertices of a face are joined along ∂Φ) and
/// carried to Φ by the parameterization.
#include "mesh/polygon_mesh.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace dupin {

class ReferenceSurface;

enum class CasType { Quad, Hex, Tri };

/// "quad", "hex", "tri".
const char* toString(CasType type);

/// The valence of a regular interior vertex: 4 (quad), 3 (hex), 6 (tri).
int regularValence(CasType type);

struct LatticeOptions {
  CasType type = CasType::Quad;
  double angleDeg = 90; ///< quad lattice: angle between the two edge families, in (0, 180)
  double size = 0;      ///< edge length in the parameter domain (≈ on Φ), or
  int count = 0;        ///< the approximate number of vertices wanted
  std::string validate() const;
};

/// The lattice on Φ.
struct LatticeMesh {
  PolygonMesh mesh;                ///< faces counter-clockwise like Φ's triangles
  std::vector<Eigen::Vector2d> uv; ///< parameter point of each vertex (empty for a user-supplied mesh)
  std::vector<char> onBoundary;    ///< vertex made by clipping, lies on ∂Φ
  std::vector<char> latticeVertex; ///< vertex of the planar lattice (all its edges are lattice edges)
  double size = 0;                 ///< edge length used
  int droppedFaces = 0;            ///< lattice faces crossing ∂Φ more than twice (concave boundary)
};

/// Lays the lattice over `triangles` (Φ, a disk) with parameterization `uv` (one point per
/// vertex, counter-clockwise triangles; e.g. conformalParameterization()). Throws InputError
/// naming `file` if the result is empty or not manifold, std::invalid_argument for bad options.
LatticeMesh latticeOnSurface(const PolygonMesh& triangles, const std::vector<Eigen::Vector2d>& uv,
                             const LatticeOptions& options, const std::string& file);

/// A user-supplied initial mesh (paper §2.1: "or from a user-supplied mesh, e.g. the dual of a
/// triangle mesh for a hex CAS"): any manifold polygon mesh near Φ, one piece. Its vertices move
/// to their closest points on Φ, its faces are oriented like Φ's triangles, and boundary vertices
/// within a quarter of the median edge of ∂Φ are put on ∂Φ (onBoundary); the others stay free. All
/// vertices count as lattice vertices, `uv` is empty: fitGeneralCas() then takes the angles from
/// the type (and from the mesh for quads with α ≠ 90°), and 360°/k at singular interior vertices of
/// valence k. Throws InputError naming `file` for an invalid mesh, one far from Φ (a vertex
/// farther than 5 % of Φ's diagonal: wrong units or the wrong surface), or one of another kind than
/// `type` (more than half of its interior vertices singular, or none inside).
LatticeMesh meshOnSurface(const PolygonMesh& mesh, CasType type, const ReferenceSurface& reference,
                          const std::string& file);

} // namespace dupin
