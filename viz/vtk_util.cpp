#include "viz/vtk_util.h"

#include "common/atomic_file.h"
#include "common/error.h"
#include "volume/volume_structure.h"

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkHigherOrderHexahedron.h>
#include <vtkHigherOrderQuadrilateral.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <cmath>
#include <cstdio>

namespace dupin {

namespace {
/// Binary appended XML (zlib) under a temporary name, then renamed into place.
template <class Writer>
void writeXmlAtomically(const std::string& path, vtkDataObject* data) {
  const std::string tmp = temporaryPathFor(path);
  auto writer = vtkSmartPointer<Writer>::New();
  writer->SetFileName(tmp.c_str());
  writer->SetInputData(data);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1) {
    std::remove(tmp.c_str());
    throw OutputError(path, "VTK could not write the file");
  }
  commitTemporary(tmp, path);
}
} // namespace

void writeVtuAtomically(const std::string& path, vtkUnstructuredGrid* grid) {
  writeXmlAtomically<vtkXMLUnstructuredGridWriter>(path, grid);
}

void writeVtpAtomically(const std::string& path, vtkPolyData* poly) {
  writeXmlAtomically<vtkXMLPolyDataWriter>(path, poly);
}

vtkSmartPointer<vtkDoubleArray> namedDoubleArray(const char* name, int components) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  return a;
}

vtkSmartPointer<vtkIntArray> namedIntArray(const char* name) {
  auto a = vtkSmartPointer<vtkIntArray>::New();
  a->SetName(name);
  return a;
}

namespace {
// The rational Bezier grid shared by patches and cells: `count` cells of `n` points each;
// `fill(c, place)` calls place(vtkIndex, point, weight) for every control point of cell c.
template <class Fill>
vtkSmartPointer<vtkUnstructuredGrid> rationalGrid(size_t count, int n, int cellType, const int degrees[3],
                                                  const char* what, const Fill& fill) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble(); // float32 would round control points to ~1e-7
  points->SetNumberOfPoints(static_cast<vtkIdType>(count) * n);
  auto weights = namedDoubleArray("RationalWeights");
  weights->SetNumberOfTuples(static_cast<vtkIdType>(count) * n);
  auto degreeArray = namedDoubleArray("HigherOrderDegrees", 3);
  grid->Allocate(static_cast<vtkIdType>(count));
  std::vector<vtkIdType> ids(n);
  for (size_t c = 0; c < count; ++c) {
    const vtkIdType base = static_cast<vtkIdType>(c) * n;
    fill(c, [&](int local, const Eigen::Vector3d& x, double w) {
      if (!x.allFinite() || !std::isfinite(w))
        throw ComputationError(std::string(what) + " " + std::to_string(c) +
                               ": a control point is at infinity (weight 0), which VTK's Bezier cells cannot store");
      points->SetPoint(base + local, x.data());
      weights->SetValue(base + local, w);
    });
    for (int k = 0; k < n; ++k) ids[k] = base + k;
    grid->InsertNextCell(cellType, n, ids.data());
    degreeArray->InsertNextTuple3(degrees[0], degrees[1], degrees[2]);
  }
  grid->SetPoints(points);
  // Merely adding arrays with these names is ignored by VTK: they must be set as the attributes.
  grid->GetPointData()->SetRationalWeights(weights);
  grid->GetCellData()->SetHigherOrderDegrees(degreeArray);
  return grid;
}
} // namespace

vtkSmartPointer<vtkUnstructuredGrid> bezierPatchGrid(const std::vector<CyclidePatch>& patches) {
  const int degrees[3] = {2, 2, 0};
  return rationalGrid(patches.size(), 9, VTK_BEZIER_QUADRILATERAL, degrees, "patch", [&](size_t c, const auto& place) {
    const int order[2] = {2, 2};
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        place(vtkHigherOrderQuadrilateral::PointIndexFromIJK(i, j, order), patches[c].controlPoint(i, j),
              patches[c].weight(i, j));
  });
}

vtkSmartPointer<vtkUnstructuredGrid> bezierHexGrid(const std::vector<const CyclidicCell*>& cells) {
  const int degrees[3] = {2, 2, 2};
  return rationalGrid(cells.size(), 27, VTK_BEZIER_HEXAHEDRON, degrees, "cell", [&](size_t c, const auto& place) {
    const int order[3] = {2, 2, 2};
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i)
          place(static_cast<int>(vtkHigherOrderHexahedron::PointIndexFromIJK(i, j, k, order)),
                cells[c]->controlPoint(i, j, k), cells[c]->weight(i, j, k));
  });
}

vtkSmartPointer<vtkUnstructuredGrid> bezierArcGrid(const std::vector<CircularArc>& arcs, std::vector<int>* owner) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto weights = namedDoubleArray("RationalWeights");
  auto degrees = namedDoubleArray("HigherOrderDegrees", 3);
  if (owner) owner->clear();
  for (size_t a = 0; a < arcs.size(); ++a)
    for (const RationalQuadratic& q : arcs[a].toRationalBezier()) {
      // VTK's degree-2 curve order is [P0, P2, P1].
      const vtkIdType ids[3] = {points->InsertNextPoint(q.p0.data()), points->InsertNextPoint(q.p2.data()),
                                points->InsertNextPoint(q.p1.data())};
      weights->InsertNextValue(1.0);
      weights->InsertNextValue(1.0);
      weights->InsertNextValue(q.w1);
      grid->InsertNextCell(VTK_BEZIER_CURVE, 3, ids);
      degrees->InsertNextTuple3(2, 0, 0);
      if (owner) owner->push_back(static_cast<int>(a));
    }
  grid->SetPoints(points);
  grid->GetPointData()->SetRationalWeights(weights);
  grid->GetCellData()->SetHigherOrderDegrees(degrees);
  return grid;
}

void addVolumeCellData(vtkUnstructuredGrid* grid, const VolumeStructure& vol, const std::vector<int>& parent) {
  auto layer = namedIntArray("layer"), face = namedIntArray("face"), umbilic = namedIntArray("umbilic");
  auto volume = namedDoubleArray("volume"), orth = namedDoubleArray("orthogonality_error");
  auto circ = namedDoubleArray("circularity_error"), thick = namedDoubleArray("thickness");
  auto iso = namedDoubleArray("iso_curve_circularity");
  const int nf = vol.numBaseFaces();
  for (int c : parent) {
    const CellMetrics& m = vol.cellMetrics[c];
    layer->InsertNextValue(c / nf + 1); // layers are numbered 1 .. L for users (layer 1 on the CAS)
    face->InsertNextValue(c % nf);
    umbilic->InsertNextValue(vol.cells[c].usedUmbilicFallback() ? 1 : 0);
    volume->InsertNextValue(m.volume);
    orth->InsertNextValue(m.orthogonalityError);
    circ->InsertNextValue(m.circularity);
    thick->InsertNextValue(m.thickness);
    iso->InsertNextValue(m.isoCurveCircularity);
  }
  for (vtkAbstractArray* a : {static_cast<vtkAbstractArray*>(layer), static_cast<vtkAbstractArray*>(face),
                              static_cast<vtkAbstractArray*>(volume), static_cast<vtkAbstractArray*>(orth),
                              static_cast<vtkAbstractArray*>(circ), static_cast<vtkAbstractArray*>(thick),
                              static_cast<vtkAbstractArray*>(iso), static_cast<vtkAbstractArray*>(umbilic)})
    grid->GetCellData()->AddArray(a);
  grid->GetCellData()->SetActiveScalars("layer");
}

} // namespace dupin
