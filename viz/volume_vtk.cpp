#include "viz/volume_vtk.h"

#include "cas/frame_field.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "geometry/circle.h"
#include "mesh/mesh_topology.h"
#include "viz/vtk_util.h"

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCompositeDataSet.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLMultiBlockDataWriter.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <unordered_map>

namespace dupin {

namespace fs = std::filesystem;

namespace {
void requireCellsAndMetrics(const VolumeStructure& vol, const char* who) {
  if (vol.cells.empty()) throw std::invalid_argument(std::string(who) + ": the structure has no cells");
  if (vol.cellMetrics.size() != vol.cells.size())
    throw std::invalid_argument(std::string(who) + ": call computeVolumeMetrics() first");
}

vtkSmartPointer<vtkUnstructuredGrid> patchBlock(const VolumeStructure& vol, int k) {
  const std::vector<CyclidePatch> patches = layerPatches(vol, k);
  auto grid = bezierPatchGrid(patches);
  const int nf = vol.numBaseFaces();
  auto face = namedIntArray("face"), below = namedIntArray("cell_below"), umbilic = namedIntArray("umbilic");
  auto circ = namedDoubleArray("circularity");
  for (int f = 0; f < nf; ++f) {
    const auto& q = vol.base.mesh.faces[f];
    const auto& p = vol.vertices;
    const double r = concyclicityResidual(p[vol.vertexIndex(k, q[0])], p[vol.vertexIndex(k, q[1])],
                                          p[vol.vertexIndex(k, q[2])], p[vol.vertexIndex(k, q[3])]);
    face->InsertNextValue(f);
    below->InsertNextValue(k == 0 ? -1 : (k - 1) * nf + f);
    circ->InsertNextValue(vol.metrics.diagonal > 0 ? r / vol.metrics.diagonal : r);
    umbilic->InsertNextValue(patches[f].usedUmbilicFallback() ? 1 : 0);
  }
  grid->GetCellData()->AddArray(face);
  grid->GetCellData()->AddArray(below);
  grid->GetCellData()->AddArray(circ);
  grid->GetCellData()->AddArray(umbilic);
  return grid;
}

/// Arc pieces with per-arc cell data: `index` names the arc (edge or vertex), plus radius, and
/// optionally layer and chord ("thickness").
vtkSmartPointer<vtkUnstructuredGrid> arcBlock(const std::vector<CircularArc>& arcs, const char* indexName,
                                              int layer = -1) {
  std::vector<int> owner;
  auto grid = bezierArcGrid(arcs, &owner);
  auto index = namedIntArray(indexName), layerArray = namedIntArray("layer");
  auto radius = namedDoubleArray("radius"), chord = namedDoubleArray("thickness");
  for (int a : owner) {
    index->InsertNextValue(a);
    layerArray->InsertNextValue(layer);
    radius->InsertNextValue(arcs[a].isStraight() ? 0.0 : arcs[a].radius());
    chord->InsertNextValue(arcs[a].chordLength());
  }
  grid->GetCellData()->AddArray(index);
  grid->GetCellData()->AddArray(radius);
  if (layer >= 0) {
    grid->GetCellData()->AddArray(layerArray);
    grid->GetCellData()->AddArray(chord);
  }
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> nodeBlock(const VolumeStructure& vol, int k) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto e1 = namedDoubleArray("e1", 3), e2 = namedDoubleArray("e2", 3), n = namedDoubleArray("normal", 3);
  auto vertex = namedIntArray("vertex");
  for (int v = 0; v < vol.numBaseVertices(); ++v) {
    const int i = vol.vertexIndex(k, v);
    const vtkIdType id = points->InsertNextPoint(vol.vertices[i].data());
    grid->InsertNextCell(VTK_VERTEX, 1, &id);
    const Frame& f = vol.frames[i];
    e1->InsertNextTuple3(f(0, 0), f(1, 0), f(2, 0));
    e2->InsertNextTuple3(f(0, 1), f(1, 1), f(2, 1));
    n->InsertNextTuple3(f(0, 2), f(1, 2), f(2, 2));
    vertex->InsertNextValue(i);
  }
  grid->SetPoints(points);
  grid->GetPointData()->AddArray(vertex);
  grid->GetPointData()->AddArray(e1);
  grid->GetPointData()->AddArray(e2);
  grid->GetPointData()->AddArray(n);
  grid->GetPointData()->SetActiveVectors("normal");
  return grid;
}

/// Verticals of all cell layers in one grid (cell data vertex, layer, radius, thickness).
vtkSmartPointer<vtkUnstructuredGrid> verticalBlock(const VolumeStructure& vol) {
  std::vector<CircularArc> arcs;
  std::vector<int> layerOf;
  for (int k = 0; k < vol.numLayers; ++k)
    for (const CircularArc& a : verticalArcs(vol, k)) {
      arcs.push_back(a);
      layerOf.push_back(k);
    }
  std::vector<int> owner;
  auto grid = bezierArcGrid(arcs, &owner);
  auto vertex = namedIntArray("vertex"), layer = namedIntArray("layer");
  auto radius = namedDoubleArray("radius"), chord = namedDoubleArray("thickness");
  const int n = vol.numBaseVertices();
  for (int a : owner) {
    vertex->InsertNextValue(a % n);
    layer->InsertNextValue(layerOf[a] + 1); // 1 .. L, as everywhere users see a layer
    radius->InsertNextValue(arcs[a].isStraight() ? 0.0 : arcs[a].radius());
    chord->InsertNextValue(arcs[a].chordLength());
  }
  for (vtkAbstractArray* x : {static_cast<vtkAbstractArray*>(vertex), static_cast<vtkAbstractArray*>(layer),
                              static_cast<vtkAbstractArray*>(radius), static_cast<vtkAbstractArray*>(chord)})
    grid->GetCellData()->AddArray(x);
  return grid;
}

void setBlock(vtkMultiBlockDataSet* parent, unsigned index, vtkDataObject* child, const std::string& name) {
  parent->SetBlock(index, child);
  parent->GetMetaData(index)->Set(vtkCompositeDataSet::NAME(), name.c_str());
}

std::string errorText(const std::error_code& ec) {
  return ec ? ec.message() : std::string("unknown error");
}
} // namespace

std::vector<CyclidePatch> layerPatches(const VolumeStructure& vol, int layer) {
  if (layer < 0 || layer > vol.numLayers)
    throw std::out_of_range("layerPatches: no vertex layer " + std::to_string(layer));
  const int nf = vol.numBaseFaces();
  std::vector<CyclidePatch> out;
  out.reserve(nf);
  if (layer == 0 && static_cast<int>(vol.base.patches.size()) == nf) return vol.base.patches;
  if (static_cast<int>(vol.cells.size()) != vol.numLayers * nf)
    throw std::invalid_argument("layerPatches: the structure has no cells to take the faces from");
  for (int f = 0; f < nf; ++f)
    out.push_back(layer == 0 ? vol.cells[f].face(4) : vol.cells[(layer - 1) * nf + f].face(5));
  return out;
}

std::vector<CircularArc> layerArcs(const VolumeStructure& vol, int layer) {
  if (layer < 0 || layer > vol.numLayers)
    throw std::out_of_range("layerArcs: no vertex layer " + std::to_string(layer));
  const MeshTopology topo(vol.base.mesh);
  std::vector<CircularArc> out;
  out.reserve(topo.numEdges());
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e, label = vol.base.labels[h];
    const int a = vol.vertexIndex(layer, topo.origin(h)), b = vol.vertexIndex(layer, topo.target(h));
    out.emplace_back(vol.vertices[a], vol.vertices[b], labelSign(label) * vol.frames[a].col(labelAxis(label)));
  }
  return out;
}

std::vector<CircularArc> verticalArcs(const VolumeStructure& vol, int layer) {
  if (layer < 0 || layer >= vol.numLayers)
    throw std::out_of_range("verticalArcs: no cell layer " + std::to_string(layer));
  std::vector<CircularArc> out;
  out.reserve(vol.numBaseVertices());
  for (int v = 0; v < vol.numBaseVertices(); ++v) {
    const int a = vol.vertexIndex(layer, v), b = vol.vertexIndex(layer + 1, v);
    out.emplace_back(vol.vertices[a], vol.vertices[b], vol.frames[a].col(2));
  }
  return out;
}

std::string writeCellsVtu(const std::string& path, const VolumeStructure& vol) {
  requireCellsAndMetrics(vol, "writeCellsVtu");
  std::vector<const CyclidicCell*> cells;
  std::vector<int> parent;
  for (size_t c = 0; c < vol.cells.size(); ++c) {
    cells.push_back(&vol.cells[c]);
    parent.push_back(static_cast<int>(c));
  }
  auto grid = bezierHexGrid(cells);
  addVolumeCellData(grid, vol, parent);
  writeVtuAtomically(path, grid);
  return path;
}

namespace {
/// The entity a sample (i, j, l) of a cell's (k + 1)^3 grid lies on, in a numbering shared by all
/// cells: a structure vertex, a horizontal arc (CAS edge at a vertex layer), a vertical arc (CAS
/// vertex over a cell layer), a side face (CAS edge over a cell layer), a horizontal face (CAS face
/// at a vertex layer) or the cell's interior, with the sample's indices along the entity in an
/// orientation that does not depend on the cell (edges run from origin(2e) to target(2e)).
struct SampleKey {
  std::array<std::int64_t, 5> k{};
  bool operator==(const SampleKey& o) const { return k == o.k; }
};
struct SampleKeyHash {
  size_t operator()(const SampleKey& s) const {
    std::uint64_t h = 1469598103934665603ull;
    for (const std::int64_t x : s.k) h = (h ^ static_cast<std::uint64_t>(x)) * 1099511628211ull;
    return static_cast<size_t>(h);
  }
};
} // namespace

std::string writeLinearCellsVtu(const std::string& path, const VolumeStructure& vol, int k) {
  requireCellsAndMetrics(vol, "writeLinearCellsVtu");
  if (k < 1) throw std::invalid_argument("writeLinearCellsVtu: subdivisions must be >= 1");
  const MeshTopology topo(vol.base.mesh);
  const int nf = vol.numBaseFaces(), m = k + 1;
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  std::vector<int> parent;
  auto cellIndex = namedIntArray("cell");
  grid->Allocate(static_cast<vtkIdType>(vol.cells.size()) * k * k * k);
  std::unordered_map<SampleKey, vtkIdType, SampleKeyHash> shared;
  enum : std::int64_t { kCorner, kHorizontalArc, kVerticalArc, kSideFace, kHorizontalFace };
  // Index t along the side from corner a to corner b of the face, in the edge's own direction.
  auto alongEdge = [&](int a, int b, int t, int* edge) {
    const int h = topo.findHalfedge(a, b);
    *edge = topo.edge(h);
    return topo.origin(2 * *edge) == a ? t : k - t;
  };
  std::vector<vtkIdType> ids(static_cast<size_t>(m) * m * m);
  for (size_t c = 0; c < vol.cells.size(); ++c) {
    const int layer = static_cast<int>(c) / nf, f = static_cast<int>(c) % nf;
    const auto& face = vol.base.mesh.faces[f];
    // The corner vertex at (ci, cj) in {0, 1}^2 (u along face[0] -> face[1], v along face[0] -> face[3]).
    auto cornerVertex = [&](int ci, int cj) { return face[cj == 0 ? (ci == 0 ? 0 : 1) : (ci == 0 ? 3 : 2)]; };
    for (int l = 0; l < m; ++l)
      for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) {
          const bool bi = i == 0 || i == k, bj = j == 0 || j == k, bl = l == 0 || l == k;
          const int vlayer = layer + (l == k ? 1 : 0);
          SampleKey key;
          bool isShared = true;
          int e = -1;
          if (bi && bj) {
            const int v = cornerVertex(i == k, j == k);
            key.k = bl ? std::array<std::int64_t, 5>{kCorner, v, vlayer, 0, 0}
                       : std::array<std::int64_t, 5>{kVerticalArc, v, layer, l, 0};
          } else if (bi || bj) {
            // On a side face u = 0 / u = 1 (parameter j) or v = 0 / v = 1 (parameter i).
            const int a = bi ? cornerVertex(i == k, 0) : cornerVertex(0, j == k);
            const int b = bi ? cornerVertex(i == k, 1) : cornerVertex(1, j == k);
            const int t = alongEdge(a, b, bi ? j : i, &e);
            key.k = bl ? std::array<std::int64_t, 5>{kHorizontalArc, e, vlayer, t, 0}
                       : std::array<std::int64_t, 5>{kSideFace, e, layer, t, l};
          } else if (bl) {
            key.k = {kHorizontalFace, f, vlayer, i, j};
          } else {
            isShared = false;
          }
          vtkIdType id = -1;
          if (isShared) {
            const auto it = shared.find(key);
            if (it != shared.end()) id = it->second;
          }
          if (id < 0) {
            const Eigen::Vector3d x = vol.cells[c].point(double(i) / k, double(j) / k, double(l) / k);
            id = points->InsertNextPoint(x.data());
            if (isShared) shared.emplace(key, id);
          }
          ids[i + m * (j + m * l)] = id;
        }
    auto id = [&](int i, int j, int l) { return ids[i + m * (j + m * l)]; };
    for (int l = 0; l < k; ++l)
      for (int j = 0; j < k; ++j)
        for (int i = 0; i < k; ++i) {
          const vtkIdType hex[8] = {id(i, j, l),     id(i + 1, j, l),     id(i + 1, j + 1, l),     id(i, j + 1, l),
                                    id(i, j, l + 1), id(i + 1, j, l + 1), id(i + 1, j + 1, l + 1), id(i, j + 1, l + 1)};
          grid->InsertNextCell(VTK_HEXAHEDRON, 8, hex);
          parent.push_back(static_cast<int>(c));
          cellIndex->InsertNextValue(static_cast<int>(c));
        }
  }
  grid->SetPoints(points);
  addVolumeCellData(grid, vol, parent);
  grid->GetCellData()->AddArray(cellIndex);
  writeVtuAtomically(path, grid);
  return path;
}

std::vector<std::string> writeLayersVtm(const std::string& path, const VolumeStructure& vol) {
  const fs::path target(path);
  if (target.extension() != ".vtm") throw OutputError(path, "a multiblock file must end in .vtm");
  auto root = vtkSmartPointer<vtkMultiBlockDataSet>::New();
  for (int k = 0; k <= vol.numLayers; ++k) {
    auto layer = vtkSmartPointer<vtkMultiBlockDataSet>::New();
    unsigned child = 0;
    if (!vol.cells.empty() || (k == 0 && !vol.base.patches.empty()))
      setBlock(layer, child++, patchBlock(vol, k), "patches");
    setBlock(layer, child++, arcBlock(layerArcs(vol, k), "edge"), "arcs");
    setBlock(layer, child++, nodeBlock(vol, k), "nodes");
    setBlock(root, static_cast<unsigned>(k), layer, "layer_" + std::to_string(k));
  }
  setBlock(root, static_cast<unsigned>(vol.numLayers + 1), verticalBlock(vol), "vertical_arcs");

  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const fs::path stem = target.stem(); // the writer's piece folder is DIR/STEM
  const fs::path tmpDir = fs::path(temporaryPathFor(path));
  const fs::path folder = dir / stem, oldFolder = fs::path(temporaryPathFor((dir / stem).string() + ".old"));
  std::error_code ec;
  auto cleanUp = [&] {
    std::error_code ignored;
    fs::remove_all(tmpDir, ignored);
  };
  if (!fs::create_directory(tmpDir, ec)) throw OutputError(path, "cannot create temporary folder: " + errorText(ec));
  auto writer = vtkSmartPointer<vtkXMLMultiBlockDataWriter>::New();
  const std::string tmpFile = (tmpDir / target.filename()).string();
  writer->SetFileName(tmpFile.c_str());
  writer->SetInputData(root);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || !fs::is_regular_file(tmpFile) || !fs::is_directory(tmpDir / stem)) {
    cleanUp();
    throw OutputError(path, "VTK could not write the multiblock file");
  }
  // Put the new piece folder in place (moving an old one aside), then the .vtm.
  const bool hadOld = fs::exists(folder, ec);
  if (hadOld) {
    fs::rename(folder, oldFolder, ec);
    if (ec) {
      cleanUp();
      throw OutputError(folder.string(), "cannot move the old folder aside: " + errorText(ec));
    }
  }
  fs::rename(tmpDir / stem, folder, ec);
  if (!ec) fs::rename(tmpFile, target, ec);
  if (ec) {
    const std::string reason = errorText(ec);
    std::error_code ignored;
    fs::remove_all(folder, ignored); // the new folder, if it was renamed (the old one is aside)
    if (hadOld) fs::rename(oldFolder, folder, ignored);
    cleanUp();
    throw OutputError(path, "cannot rename the written files into place: " + reason);
  }
  std::error_code ignored;
  if (hadOld) fs::remove_all(oldFolder, ignored);
  cleanUp();
  return {target.string(), folder.string()};
}

} // namespace dupin
