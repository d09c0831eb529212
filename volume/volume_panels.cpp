#include "volume/volume_panels.h"

#include "mesh/mesh_topology.h"

namespace dupin {

std::vector<Panel> volumePanels(const VolumeStructure& volume, const PanelOptions& options) {
  const CyclidicCas& base = volume.base;
  const int nf = base.mesh.numFaces();
  const double diagonal = boundingBoxDiagonal(volume.vertices);
  const bool withCells = static_cast<int>(volume.cells.size()) == volume.numLayers * nf;
  const MeshTopology topo(base.mesh);
  std::vector<Panel> panels;
  panels.reserve(static_cast<size_t>(volume.numLayers + 1) * nf);
  for (int k = 0; k <= volume.numLayers; ++k) {
    // The layer as a CAS of its own (same faces and labels, the layer's vertices and frames), for
    // patches when there are no cells.
    PolygonMesh layerMesh;
    std::vector<Frame> layerFrames;
    if (k > 0 && !withCells) {
      layerMesh.faces = base.mesh.faces;
      for (int v = 0; v < base.mesh.numVertices(); ++v) {
        layerMesh.vertices.push_back(volume.vertices[volume.vertexIndex(k, v)]);
        layerFrames.push_back(volume.frames[volume.vertexIndex(k, v)]);
      }
    }
    for (int f = 0; f < nf; ++f) {
      const std::vector<int>& face = base.mesh.faces[f];
      std::array<Eigen::Vector3d, 4> corners;
      Eigen::Vector3d up = Eigen::Vector3d::Zero();
      std::array<int, 4> ids{};
      for (int i = 0; i < 4; ++i) {
        ids[i] = volume.vertexIndex(k, face[i]);
        corners[i] = volume.vertices[ids[i]];
        up += volume.frames[ids[i]].col(2);
      }
      Panel panel = makePanel(corners, up, diagonal);
      panel.layer = k;
      panel.face = f;
      panel.vertexIds = ids;
      if (k == 0) {
        // The CAS patches; a structure read from volume.json has none (its cells are what it keeps).
        if (static_cast<int>(base.patches.size()) == nf)
          measurePanelGap(panel, base.patches[f], options);
        else
          measurePanelGap(panel, buildFacePatch(base.mesh, topo, base.frames, base.labels, f), options);
      } else if (withCells) {
        measurePanelGap(panel, volume.cells[static_cast<size_t>(k - 1) * nf + f].face(5), options);
      } else {
        measurePanelGap(panel, buildFacePatch(layerMesh, topo, layerFrames, base.labels, f), options);
      }
      panels.push_back(std::move(panel));
    }
  }
  return panels;
}

} // namespace dupin
