#include "viz/tets_vtk.h"

#include "viz/vtk_util.h"

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkIntArray.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>

namespace dupin {

void writeTetsVtu(const std::string& path, const TetMesh& mesh) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(mesh.numVertices());
  for (int v = 0; v < mesh.numVertices(); ++v) points->SetPoint(v, mesh.vertices[v].data());
  grid->SetPoints(points);
  grid->Allocate(mesh.numTets());
  auto layer = namedIntArray("layer");
  auto cell = namedIntArray("cell");
  for (int t = 0; t < mesh.numTets(); ++t) {
    const vtkIdType ids[4] = {mesh.tets[t][0], mesh.tets[t][1], mesh.tets[t][2], mesh.tets[t][3]};
    grid->InsertNextCell(VTK_TETRA, 4, ids);
    layer->InsertNextValue(mesh.tetLayer[t] + 1); // 1 .. L, as everywhere users see a layer
    cell->InsertNextValue(mesh.tetCell[t]);
  }
  grid->GetCellData()->AddArray(layer);
  grid->GetCellData()->AddArray(cell);
  writeVtuAtomically(path, grid);
}

} // namespace dupin
