#pragma once
/// Narrow-band signed-distance level sets of a 3D cyclidic structure in an OpenVDB file
/// (OUTDIR/shell.vdb): the whole solid shell and each layer's solid, from watertight
/// tessellations of the exact cell boundaries (volume/tessellation.h) by
/// openvdb::tools::meshToLevelSet. The only translation unit that includes OpenVDB.
#include "common/log.h"
#include "mesh/polygon_mesh.h"
#include "volume/tessellation.h"
#include "volume/volume_structure.h"

#include <cstdint>
#include <string>

namespace dupin {

struct LevelSetOptions {
  double voxelSize = 0.0;       ///< edge length of a voxel, mesh units; must be > 0
  double halfWidthVoxels = 3.0; ///< half width of the narrow band on each side of the surface, voxels
  /// Largest chord error of the tessellation (chordErrorBound), in voxels: the subdivisions are the
  /// smallest that meet it, at most maxSubdivisions.
  double maxChordErrorVoxels = 0.1;
  int maxSubdivisions = 32;
  /// Refuse voxel sizes whose estimated narrow-band voxel count over all grids (surface area /
  /// voxel^2 * 2 * halfWidthVoxels) exceeds this (about 4 bytes of memory each, more while meshing).
  double maxVoxels = 2e8;
  int threads = 0; ///< TBB worker threads (tessellation and meshToVolume); 0 = TBB's default (all cores)
  /// Also extract the zero isosurface of every grid (openvdb::tools::volumeToMesh, adaptivity 0) into
  /// LevelSetSummary::isosurfaces.
  bool isosurfaces = false;
};

/// The zero isosurface of one grid: quads and triangles as OpenVDB's volumeToMesh makes them
/// (vertices in mesh units, computed in double from index space; a closed surface for a closed
/// level set, within about a voxel of the exact boundary).
struct LevelSetIsosurface {
  std::string grid; ///< "shell", "layer_1", ...
  PolygonMesh mesh;
};

/// What writeShellLevelSets() did.
struct LevelSetSummary {
  Subdivisions subdivisions;
  bool subdivisionsCapped = false; ///< maxSubdivisions was hit: the chord error exceeds the goal
  double chordError = 0.0;         ///< chordErrorBound() of the tessellation, mesh units
  double estimatedVoxels = 0.0;    ///< the estimate checked against maxVoxels
  std::int64_t activeVoxels = 0;   ///< over all grids
  std::int64_t triangles = 0;      ///< over all tessellations
  int grids = 0;
  double tessellationSeconds = 0.0, meshToVolumeSeconds = 0.0, writeSeconds = 0.0; ///< wall time of each phase
  std::vector<LevelSetIsosurface> isosurfaces; ///< per grid, in file order, if options.isosurfaces
  double isosurfaceSeconds = 0.0;
};

/// Writes `path` (a .vdb file) with FloatGrid level sets (GRID_LEVEL_SET, negative inside, values
/// in mesh units, background = halfWidthVoxels * voxelSize) named "shell" (all layers) and
/// "layer_1" .. "layer_L" (layer k as users count layers, 1 .. L: the cells k - 1 of the 0-based
/// cell layers of VolumeStructure; layer_1 rests on the CAS), each from its own
/// watertight tessellation (tessellateBoundary, subdivisions from options.maxChordErrorVoxels),
/// converted by openvdb::tools::meshToVolume with meshToLevelSet's defaults; the points go to index
/// space in double precision, so far-away world coordinates keep float precision. Every grid has
/// the same linear transform: voxel size `options.voxelSize`, index (0, 0, 0) at a voxel-aligned
/// point at or below the structure's bounding box. Grid metadata "dupin_first_layer" and
/// "dupin_last_layer" name the layers in the grid, 1 .. L (shell: 1 and L; layer_k: k and k). With
/// options.isosurfaces, the zero isosurface of each grid is returned in the summary (the caller
/// writes it, e.g. viz/isosurface_vtk.h). BLOSC compression (ZIP if this OpenVDB has no BLOSC),
/// written atomically (temporary file, then rename). The grids are built concurrently (TBB). Throws
/// InputError for a structure without cells, a bad voxel size, or one so small that the grids would
/// exceed options.maxVoxels (the message names the smallest acceptable size); ComputationError if
/// OpenVDB fails (e.g. out of memory); OutputError if the file cannot be written.
LevelSetSummary writeShellLevelSets(const std::string& path, const VolumeStructure& volume,
                                    const LevelSetOptions& options, const LogFn& log = {});

} // namespace dupin
