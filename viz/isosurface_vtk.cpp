#include "viz/isosurface_vtk.h"

#include "common/error.h"
#include "viz/vtk_util.h"

#include <vtkCellArray.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <cstdio>

namespace dupin {

void writeSurfaceVtp(const std::string& path, const PolygonMesh& mesh) {
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.vertices.size()));
  for (size_t i = 0; i < mesh.vertices.size(); ++i)
    points->SetPoint(static_cast<vtkIdType>(i), mesh.vertices[i].data());
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  std::vector<vtkIdType> ids;
  for (const auto& f : mesh.faces) {
    ids.assign(f.begin(), f.end());
    polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(polys);
  writeVtpAtomically(path, poly);
}

std::vector<std::string> writeIsosurfacesVtp(const std::string& folder, const LevelSetSummary& summary) {
  std::vector<std::string> files;
  for (const LevelSetIsosurface& s : summary.isosurfaces) {
    files.push_back(folder + "/isosurface_" + s.grid + ".vtp");
    writeSurfaceVtp(files.back(), s.mesh);
  }
  return files;
}

} // namespace dupin
