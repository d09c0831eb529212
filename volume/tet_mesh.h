#pragma once
/// Quality tetrahedral meshes of a 3D cyclidic structure (OUTDIR/tets.vtu, written by the viz
/// module) through the TetGen library. The only translation unit that includes tetgen.h.
#include "common/log.h"
#include "volume/volume_structure.h"

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace dupin {

struct TetMeshOptions {
  /// TetGen switches (TetGen 1.5 manual, §4.2): p (required: mesh the piecewise linear complex),
  /// q<ratio>[/<angle>] quality, a<volume> or a (per-region volume bound), Y, T<tol>, S<n>, O<n>,
  /// M. "A" (region attributes), "z" (0-based) and "Q" (quiet) are always added; switches that
  /// print, refine an existing mesh, only detect intersections or drop output are refused.
  std::string switches = "pq1.414a";
  double maxVolume = 0.0; ///< largest tet volume, mesh units^3, as a per-cell region bound; 0 = none
  int subdivisions = 2;   ///< samples per arc of the cell faces (tessellateCellFaces), >= 1
};

/// Tetrahedra with positive orientation: det(b - a, c - a, d - a) > 0 (VTK_TETRA order).
struct TetMesh {
  std::vector<Eigen::Vector3d> vertices; ///< mesh units
  std::vector<std::array<int, 4>> tets;
  std::vector<int> tetLayer; ///< 0-based cell layer of the tet's cell (tets.vtu writes it + 1: layers 1 .. L)
  std::vector<int> tetCell;  ///< that cell (layer * F + face of the CAS)

  int numVertices() const { return static_cast<int>(vertices.size()); }
  int numTets() const { return static_cast<int>(tets.size()); }
};

/// Tetrahedralizes the shell: the input is the tessellation of every cell face (the shell's
/// boundary plus the internal layer interfaces and cell walls, tessellateCellFaces) with welded
/// points, so that every tet lies in one cell; each cell is a TetGen region seeded at its centre
/// point(0.5, 0.5, 0.5) with its index as attribute. The tessellation is checked for
/// self-intersections first (TetGen crashes on them).
/// Throws InputError for a structure without cells, bad options, or a self-intersecting
/// tessellation (e.g. a layer folding back through a focal point of the CAS; the message names the
/// cells); ComputationError if TetGen fails or leaves a cell without tets.
TetMesh tetrahedralizeShell(const VolumeStructure& volume, const TetMeshOptions& options, const LogFn& log = {});

/// Signed volume det(b - a, c - a, d - a) / 6 of tet t (mesh units^3).
double tetSignedVolume(const TetMesh& mesh, int t);
/// Sum of the signed tet volumes (mesh units^3).
double tetVolume(const TetMesh& mesh);
/// Number of tets with signed volume <= 0.
int invertedTets(const TetMesh& mesh);

} // namespace dupin
