#include "viz/strips_vtk.h"

#include "viz/vtk_util.h"

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkHigherOrderQuadrilateral.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>

namespace dupin {

void writeStripsVtk(const std::string& path, const StripModel& model) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto weights = namedDoubleArray("RationalWeights");
  auto degrees = namedDoubleArray("HigherOrderDegrees", 3);
  auto strip = namedIntArray("strip"), edge = namedIntArray("edge"), face = namedIntArray("face");
  auto side = namedIntArray("side"), type = namedIntArray("cone_type");
  const int order[2] = {2, 2};
  grid->Allocate(static_cast<vtkIdType>(model.pieces.size()));
  for (const StripPiece& piece : model.pieces) {
    const vtkIdType base = points->GetNumberOfPoints();
    for (int k = 0; k < 9; ++k) {
      points->InsertNextPoint(0, 0, 0);
      weights->InsertNextValue(1.0);
    }
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const int local = vtkHigherOrderQuadrilateral::PointIndexFromIJK(i, j, order);
        const Eigen::Vector3d x = piece.patch.controlPoint(i, j);
        points->SetPoint(base + local, x.x(), x.y(), x.z());
        weights->SetValue(base + local, piece.patch.weight(i, j));
      }
    vtkIdType ids[9];
    for (int k = 0; k < 9; ++k) ids[k] = base + k;
    grid->InsertNextCell(VTK_BEZIER_QUADRILATERAL, 9, ids);
    degrees->InsertNextTuple3(2, 2, 0);
    const StripEdge& e = model.edges[piece.stripEdge];
    strip->InsertNextValue(e.strip);
    edge->InsertNextValue(e.edge);
    face->InsertNextValue(piece.face);
    side->InsertNextValue(piece.side);
    type->InsertNextValue(static_cast<int>(e.cone.type));
  }
  grid->SetPoints(points);
  grid->GetPointData()->SetRationalWeights(weights);
  grid->GetCellData()->SetHigherOrderDegrees(degrees);
  for (vtkIntArray* a : {strip.Get(), edge.Get(), face.Get(), side.Get(), type.Get()}) grid->GetCellData()->AddArray(a);
  writeVtuAtomically(path, grid);
}

} // namespace dupin
