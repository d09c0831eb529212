// Panels of a 3D cyclidic structure (volume/volume_panels.h): every vertex layer's faces, checked
// against the structure's own vertices and against closed forms on a sphere net whose layers are
// concentric spheres (constant-distance offsets).
#include "volume/volume_panels.h"

#include "mesh/circular_nets.h"
#include "volume/volume_json.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include <unistd.h>

using namespace dupin;
using Eigen::Vector3d;

namespace {
VolumeStructure sphereVolume(bool buildCells) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Sphere;
  spec.m = 3;
  spec.n = 4;
  spec.sphere.radius = 10.0;
  spec.azimuth = ParameterRange::degrees(0, 90);
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
  return buildVolumeStructure(cas, constantOffsetLayers(cas, {0.5, 0.8}), buildCells);
}
} // namespace

TEST(VolumePanels, EveryVertexLayerIsPlanarAndItsCapsAreConcentric) {
  const VolumeStructure vol = sphereVolume(true);
  const int nf = vol.numBaseFaces();
  const std::vector<Panel> panels = volumePanels(vol);
  ASSERT_EQ(static_cast<int>(panels.size()), 3 * nf);
  for (const Panel& p : panels) {
    SCOPED_TRACE(panelLabel(p));
    const int k = static_cast<int>(&p - panels.data()) / nf;
    EXPECT_EQ(p.layer, k);
    EXPECT_EQ(p.face, static_cast<int>(&p - panels.data()) % nf);
    const auto& face = vol.base.mesh.faces[p.face];
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(p.vertexIds[i], k * vol.numBaseVertices() + face[i]);
      EXPECT_EQ(p.vertices[i], vol.vertices[p.vertexIds[i]]);
    }
    EXPECT_LE(p.planarity, 1e-12);
    // Layer k lies on the sphere of radius |vertex| about the origin (the offsets of a sphere net),
    // and its cell faces on that sphere too: the sag is the height of the cap over the plane.
    const double radius = p.vertices[0].norm();
    for (const auto& x : p.vertices) EXPECT_NEAR(x.norm(), radius, 1e-12 * radius);
    Vector3d n = Vector3d::Zero();
    for (int i = 0; i < 4; ++i) n += p.vertices[i].cross(p.vertices[(i + 1) % 4]);
    n.normalize();
    EXPECT_NEAR(p.sag, radius - std::abs(p.vertices[0].dot(n)), 1e-9 * radius);
    EXPECT_GE(p.gap, p.sag * (1 - 1e-12));
  }
  // Radii of the layers: the CAS sphere and the offsets 0.5 and 1.3 away from it.
  const double r0 = panels[0].vertices[0].norm();
  EXPECT_NEAR(std::abs(panels[nf].vertices[0].norm() - r0), 0.5, 1e-12);
  EXPECT_NEAR(std::abs(panels[2 * nf].vertices[0].norm() - r0), 1.3, 1e-12);
}

TEST(VolumePanels, CellTopFacesAndLayerPatchesGiveTheSameGap) {
  // With cells the upper layers are measured against the cells' top faces, without them against
  // the cyclide patches of the layers' own frames: the same surfaces.
  const std::vector<Panel> withCells = volumePanels(sphereVolume(true));
  const std::vector<Panel> withoutCells = volumePanels(sphereVolume(false));
  ASSERT_EQ(withCells.size(), withoutCells.size());
  for (size_t i = 0; i < withCells.size(); ++i) {
    EXPECT_NEAR(withCells[i].gap, withoutCells[i].gap, 1e-9 * withCells[i].gap);
    EXPECT_NEAR(withCells[i].sag, withoutCells[i].sag, 1e-9 * withCells[i].sag);
  }
}

TEST(VolumePanels, AStructureReadFromVolumeJsonGivesTheSamePanels) {
  // volume.json keeps the cells, not the CAS patches: layer 0 must still be measured against the
  // CAS's cyclide patches (a missing patch once gave gap 0 there).
  const VolumeStructure vol = sphereVolume(true);
  const std::string path =
      (std::filesystem::temp_directory_path() / ("dupin_volume_panels_" + std::to_string(::getpid()) + ".json"))
          .string();
  writeVolumeJson(path, vol);
  const VolumeStructure read = readVolumeJson(path);
  std::filesystem::remove(path);
  const std::vector<Panel> a = volumePanels(vol), b = volumePanels(read);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE(panelLabel(a[i]));
    EXPECT_GT(b[i].gap, 0.0);
    EXPECT_NEAR(b[i].gap, a[i].gap, 1e-9 * a[i].gap);
    EXPECT_NEAR(b[i].sag, a[i].sag, 1e-9 * a[i].sag);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(b[i].vertices[c], a[i].vertices[c]);
  }
}
