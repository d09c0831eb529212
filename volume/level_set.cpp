#include "volume/level_set.h"

#include "common/atomic_file.h"
#include "common/error.h"
#include "mesh/mesh_topology.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <sstream>
#include <vector>

namespace dupin {

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

void initializeOpenVdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

std::string formatNumber(double x) {
  std::ostringstream s;
  s.precision(3);
  s << x;
  return s.str();
}

double quadArea(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                const Eigen::Vector3d& d) {
  return 0.5 * (c - a).cross(d - b).norm();
}

/// Surface area (mesh units^2) of the boundaries of all grids (the shell and every layer), from the
/// corner quads of the faces: cheap, before anything is tessellated.
double estimateGridSurfaceArea(const VolumeStructure& vol) {
  const PolygonMesh& mesh = vol.base.mesh;
  const MeshTopology topo(mesh);
  const auto& p = vol.vertices;
  std::vector<double> horizontal(vol.numLayers + 1, 0.0), vertical(vol.numLayers, 0.0);
  for (int l = 0; l <= vol.numLayers; ++l)
    for (const auto& f : mesh.faces)
      horizontal[l] += quadArea(p[vol.vertexIndex(l, f[0])], p[vol.vertexIndex(l, f[1])], p[vol.vertexIndex(l, f[2])],
                                p[vol.vertexIndex(l, f[3])]);
  for (int e = 0; e < topo.numEdges(); ++e) {
    if (!topo.isBoundaryEdge(e)) continue;
    const int a = topo.origin(2 * e), b = topo.target(2 * e);
    for (int k = 0; k < vol.numLayers; ++k)
      vertical[k] += quadArea(p[vol.vertexIndex(k, a)], p[vol.vertexIndex(k, b)], p[vol.vertexIndex(k + 1, b)],
                              p[vol.vertexIndex(k + 1, a)]);
  }
  double total = horizontal[0] + horizontal[vol.numLayers]; // the shell
  for (int k = 0; k < vol.numLayers; ++k) total += vertical[k] + (horizontal[k] + horizontal[k + 1] + vertical[k]);
  return total;
}

/// OpenVDB stamps every file with a random UUID (io::Archive::writeHeader), so that two runs never
/// write the same bytes. Replaces that tag in the header of the file at `path` by one derived from
/// all other bytes (two 64-bit FNV-1a hashes in UUID form, version 8): the same grids give the same
/// file, different grids still get different tags (OpenVDB only compares tags, e.g. to tell files apart).
void replaceUniqueTagByContentHash(const std::string& path, const std::string& tag) {
  std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
  std::string head(64, '\0');
  file.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(file.gcount()));
  const size_t at = tag.size() == 36 ? head.find(tag) : std::string::npos;
  if (at == std::string::npos) return; // not the header layout of this OpenVDB: keep its tag
  file.clear();
  file.seekg(0);
  std::uint64_t h1 = 0xcbf29ce484222325ull, h2 = 0x84222325cbf29ce4ull;
  std::vector<char> buffer(1 << 20);
  for (size_t offset = 0; file.read(buffer.data(), static_cast<std::streamsize>(buffer.size())) || file.gcount() > 0;) {
    const size_t n = static_cast<size_t>(file.gcount());
    for (size_t i = 0; i < n; ++i, ++offset) {
      if (offset >= at && offset < at + tag.size()) continue;
      const auto byte = static_cast<unsigned char>(buffer[i]);
      h1 = (h1 ^ byte) * 0x100000001b3ull;
      h2 = (h2 ^ byte) * 0x100000001b3ull;
      h2 ^= h2 >> 29;
    }
  }
  char uuid[40];
  std::snprintf(uuid, sizeof uuid, "%08x-%04x-8%03x-%04x-%012llx", static_cast<unsigned>(h1 >> 32),
                static_cast<unsigned>((h1 >> 16) & 0xffff), static_cast<unsigned>(h1 & 0xfff),
                static_cast<unsigned>(0x8000 | ((h2 >> 48) & 0x3fff)),
                static_cast<unsigned long long>(h2 & 0xffffffffffffull));
  file.clear();
  file.seekp(static_cast<std::streamoff>(at));
  file.write(uuid, 36);
  if (!file) throw std::runtime_error("cannot rewrite the file tag");
}

/// Level set of a closed triangle mesh. The points go to index space in double precision
/// (relative to the transform's origin, so that far-away coordinates keep float precision).
openvdb::FloatGrid::Ptr levelSetOfMesh(const TriangleMesh& mesh, const Eigen::Vector3d& origin, double voxel,
                                       float halfWidth, const openvdb::math::Transform::Ptr& transform) {
  std::vector<openvdb::Vec3s> points;
  points.reserve(mesh.vertices.size());
  for (const auto& v : mesh.vertices) {
    const Eigen::Vector3d q = (v - origin) / voxel;
    points.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
  }
  std::vector<openvdb::Vec3I> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  // meshToLevelSet() with its default flags, minus its world-to-index conversion in float
  const openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec3I> adapter(points, triangles);
  openvdb::FloatGrid::Ptr grid =
      openvdb::tools::meshToVolume<openvdb::FloatGrid>(adapter, *transform, halfWidth, halfWidth, 0);
  grid->setTransform(transform); // share one transform object
  return grid;
}

/// The zero isosurface of a level set, vertices in world coordinates computed in double precision
/// from index space (volumeToMesh on a copy of the grid with the identity transform).
PolygonMesh isosurfaceOf(const openvdb::FloatGrid::Ptr& grid, const Eigen::Vector3d& origin, double voxel) {
  openvdb::FloatGrid::Ptr indexGrid = grid->copy(); // shares the tree
  indexGrid->setTransform(openvdb::math::Transform::createLinearTransform(1.0));
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*indexGrid, points, triangles, quads, 0.0, 0.0);
  PolygonMesh mesh;
  mesh.vertices.reserve(points.size());
  for (const auto& q : points) mesh.vertices.push_back(origin + voxel * Eigen::Vector3d(q.x(), q.y(), q.z()));
  mesh.faces.reserve(quads.size() + triangles.size());
  for (const auto& q : quads)
    mesh.faces.push_back(
        {static_cast<int>(q[0]), static_cast<int>(q[1]), static_cast<int>(q[2]), static_cast<int>(q[3])});
  for (const auto& t : triangles)
    mesh.faces.push_back({static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])});
  return mesh;
}

} // namespace

LevelSetSummary writeShellLevelSets(const std::string& path, const VolumeStructure& vol, const LevelSetOptions& options,
                                    const LogFn& log) {
  const double voxel = options.voxelSize;
  if (!(voxel > 0.0) || !std::isfinite(voxel))
    throw InputError("", "level set voxel size must be a positive number (got " + formatNumber(voxel) + ")");
  if (!(options.halfWidthVoxels >= 1.0) || !std::isfinite(options.halfWidthVoxels))
    throw InputError("", "level set half width must be at least 1 voxel");
  if (!(options.maxChordErrorVoxels > 0.0)) throw InputError("", "level set chord error goal must be positive");
  if (vol.numLayers < 1 || vol.cells.size() != static_cast<size_t>(vol.numLayers) * vol.numBaseFaces())
    throw InputError("", "level sets need a structure with cells");

  LevelSetSummary summary;
  const double area = estimateGridSurfaceArea(vol);
  summary.estimatedVoxels = area / (voxel * voxel) * 2.0 * options.halfWidthVoxels;
  if (summary.estimatedVoxels > options.maxVoxels) {
    const double smallest = voxel * std::sqrt(summary.estimatedVoxels / options.maxVoxels);
    throw InputError("", "voxel size " + formatNumber(voxel) + " would need about " +
                             formatNumber(summary.estimatedVoxels) + " narrow-band voxels (limit " +
                             formatNumber(options.maxVoxels) + "); use a voxel size of at least " +
                             formatNumber(smallest * 1.001));
  }
  double thinnest = INFINITY;
  for (int k = 0; k < vol.numLayers; ++k)
    for (int v = 0; v < vol.numBaseVertices(); ++v)
      thinnest =
          std::min(thinnest, (vol.vertices[vol.vertexIndex(k + 1, v)] - vol.vertices[vol.vertexIndex(k, v)]).norm());
  // Two voxels across is the least a narrow-band level set resolves; a layer of exactly two voxels
  // (e.g. 0.08 at voxel 0.04) is fine, so rounding in the chord does not count.
  if (thinnest < 2.0 * voxel * (1.0 - 1e-9))
    logMessage(log, LogLevel::Warning,
               "level sets: the thinnest layer (" + formatNumber(thinnest) + ") is only " +
                   formatNumber(thinnest / voxel) + " voxels thick (voxel " + formatNumber(voxel) +
                   "); its level set will be coarse: a voxel of at most " + formatNumber(thinnest / 2) +
                   " resolves it with 2 voxels (--voxel)");

  auto t0 = Clock::now();
  summary.subdivisions = subdivisionsForChordError(vol, options.maxChordErrorVoxels * voxel, options.maxSubdivisions,
                                                   &summary.subdivisionsCapped);
  summary.chordError = chordErrorBound(vol, summary.subdivisions);
  if (summary.subdivisionsCapped)
    logMessage(log, LogLevel::Warning,
               "level sets: subdivisions capped at " + std::to_string(options.maxSubdivisions) + "; chord error " +
                   formatNumber(summary.chordError / voxel) + " voxels");
  logMessage(log, LogLevel::Info,
             "level sets: voxel " + formatNumber(voxel) + ", arcs subdivided " +
                 std::to_string(summary.subdivisions.horizontal) + " (horizontal) x " +
                 std::to_string(summary.subdivisions.vertical) +
                 " (vertical), chord error <= " + formatNumber(summary.chordError / voxel) + " voxels, about " +
                 formatNumber(summary.estimatedVoxels) + " voxels");
  summary.tessellationSeconds += since(t0);

  initializeOpenVdb();
  Eigen::Vector3d lo = vol.vertices[0];
  for (const auto& v : vol.vertices) lo = lo.cwiseMin(v);
  const Eigen::Vector3d origin = (lo / voxel).array().floor().matrix() * voxel;
  const auto transform = openvdb::math::Transform::createLinearTransform(voxel);
  transform->postTranslate(openvdb::Vec3d(origin.x(), origin.y(), origin.z()));
  const float halfWidth = static_cast<float>(options.halfWidthVoxels);

  // One grid per solid: g = 0 the shell, g = k layer k (cells of layer k - 1). The grids are
  // independent; building them concurrently keeps both cores busy through the sequential phases
  // of meshToVolume (merging the per-thread voxelizations, flood fills).
  const int numGrids = vol.numLayers + 1;
  auto layerRange = [&](int g) { return g == 0 ? std::make_pair(0, vol.numLayers) : std::make_pair(g - 1, g); };
  std::vector<TriangleMesh> meshes(numGrids);
  // Every TBB loop below, including those inside meshToVolume, runs in this arena.
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  t0 = Clock::now();
  arena.execute([&] {
    tbb::parallel_for(0, numGrids, [&](int g) {
      const auto [begin, end] = layerRange(g);
      meshes[g] = tessellateBoundary(vol, begin, end, summary.subdivisions);
    });
  });
  summary.tessellationSeconds += since(t0);
  for (const auto& m : meshes) summary.triangles += m.numTriangles();

  t0 = Clock::now();
  std::vector<openvdb::FloatGrid::Ptr> levelSets(numGrids);
  try {
    arena.execute([&] {
      tbb::parallel_for(0, numGrids, [&](int g) {
        levelSets[g] = levelSetOfMesh(meshes[g], origin, voxel, halfWidth, transform);
        meshes[g] = TriangleMesh{}; // release early
      });
    });
  } catch (const std::bad_alloc&) {
    throw ComputationError("level sets: out of memory at voxel " + formatNumber(voxel) + " (" +
                           std::to_string(summary.triangles) + " triangles)");
  } catch (const openvdb::Exception& e) {
    throw ComputationError(std::string("level sets: OpenVDB failed: ") + e.what());
  }
  summary.meshToVolumeSeconds = since(t0);

  openvdb::GridPtrVec grids;
  for (int g = 0; g < numGrids; ++g) {
    const auto [begin, end] = layerRange(g);
    openvdb::FloatGrid::Ptr grid = levelSets[g];
    grid->setName(g == 0 ? "shell" : "layer_" + std::to_string(g));
    grid->setGridClass(openvdb::GRID_LEVEL_SET);
    grid->setCreator("dupin");
    grid->insertMeta("dupin_first_layer", openvdb::Int32Metadata(begin + 1)); // layers 1 .. L
    grid->insertMeta("dupin_last_layer", openvdb::Int32Metadata(end));
    summary.activeVoxels += static_cast<std::int64_t>(grid->activeVoxelCount());
    logMessage(log, LogLevel::Debug,
               "level sets: grid " + grid->getName() + ": " + std::to_string(grid->activeVoxelCount()) +
                   " active voxels");
    grids.push_back(grid);
  }
  summary.grids = static_cast<int>(grids.size());
  if (options.isosurfaces) {
    t0 = Clock::now();
    summary.isosurfaces.resize(numGrids);
    try {
      arena.execute([&] {
        tbb::parallel_for(0, numGrids, [&](int g) {
          summary.isosurfaces[g] = {levelSets[g]->getName(), isosurfaceOf(levelSets[g], origin, voxel)};
        });
      });
    } catch (const std::bad_alloc&) {
      throw ComputationError("level sets: out of memory extracting the isosurfaces at voxel " + formatNumber(voxel));
    } catch (const openvdb::Exception& e) {
      throw ComputationError(std::string("level sets: OpenVDB failed extracting the isosurfaces: ") + e.what());
    }
    summary.isosurfaceSeconds = since(t0);
  }

  t0 = Clock::now();
  const std::string temporary = temporaryPathFor(path);
  try {
    openvdb::io::File file(temporary);
    const bool blosc = openvdb::io::Archive::hasBloscCompression();
    if (!blosc) logMessage(log, LogLevel::Warning, "level sets: this OpenVDB has no BLOSC; using ZIP compression");
    file.setCompression((blosc ? openvdb::io::COMPRESS_BLOSC : openvdb::io::COMPRESS_ZIP) |
                        openvdb::io::COMPRESS_ACTIVE_MASK);
    openvdb::MetaMap meta;
    meta.insertMeta("creator", openvdb::StringMetadata("dupin"));
    meta.insertMeta("voxel_size", openvdb::DoubleMetadata(voxel));
    file.write(grids, meta);
    const std::string tag = file.getUniqueTag();
    file.close();
    replaceUniqueTagByContentHash(temporary, tag);
  } catch (const openvdb::Exception& e) {
    std::remove(temporary.c_str());
    throw OutputError(path, std::string("cannot write the level sets: ") + e.what());
  } catch (const std::exception& e) {
    std::remove(temporary.c_str());
    throw OutputError(path, std::string("cannot write the level sets: ") + e.what());
  }
  commitTemporary(temporary, path);
  summary.writeSeconds = since(t0);
  logMessage(log, LogLevel::Info,
             "level sets: wrote " + std::to_string(summary.grids) + " grids, " + std::to_string(summary.activeVoxels) +
                 " active voxels, " + std::to_string(summary.triangles) + " triangles");
  return summary;
}

} // namespace dupin
