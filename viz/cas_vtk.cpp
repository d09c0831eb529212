#include "viz/cas_vtk.h"

#include "cas/cas_quality.h"
#include "cas/mean_curvature.h"
#include "geometry/circular_arc.h"
#include "viz/vtk_util.h"

#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkHigherOrderQuadrilateral.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkUnstructuredGrid.h>
#include <vtkVersion.h>

namespace dupin {

namespace {
vtkSmartPointer<vtkDoubleArray> doubleArray(const char* name, int components) {
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName(name);
  a->SetNumberOfComponents(components);
  return a;
}
vtkSmartPointer<vtkIntArray> intArray(const char* name) {
  auto a = vtkSmartPointer<vtkIntArray>::New();
  a->SetName(name);
  return a;
}

/// Point data `mean_curvature` (NaN where undefined; mean_curvature.h).
vtkSmartPointer<vtkDoubleArray> meanCurvatureArray(const std::vector<double>& values) {
  auto a = doubleArray("mean_curvature", 1);
  for (double h : values) a->InsertNextValue(h);
  return a;
}

vtkSmartPointer<vtkUnstructuredGrid> patchGrid(const CyclidicCas& cas, const CasQuality& quality) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto weights = doubleArray("RationalWeights", 1);
  auto degrees = doubleArray("HigherOrderDegrees", 3);
  auto face = intArray("face");
  auto circ = doubleArray("circularity", 1);
  auto umbilic = intArray("umbilic");
  auto crossed = intArray("crossed"), folded = intArray("folded");
  auto jacobian = doubleArray("min_jacobian_ratio", 1), area = doubleArray("area", 1);
  auto distance = doubleArray("distance_ref", 1), deviation = doubleArray("normal_deviation_ref_deg", 1);
  const CircularityReport report = measureCircularity(cas.mesh);
  const int order[2] = {2, 2};
  grid->Allocate(static_cast<vtkIdType>(cas.patches.size()));
  for (size_t f = 0; f < cas.patches.size(); ++f) {
    const CyclidePatch& patch = cas.patches[f];
    vtkIdType ids[9];
    const vtkIdType base = points->GetNumberOfPoints();
    for (int k = 0; k < 9; ++k) {
      points->InsertNextPoint(0, 0, 0);
      weights->InsertNextValue(1.0);
    }
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) {
        const int local = vtkHigherOrderQuadrilateral::PointIndexFromIJK(i, j, order);
        const Eigen::Vector3d x = patch.controlPoint(i, j);
        points->SetPoint(base + local, x.x(), x.y(), x.z());
        weights->SetValue(base + local, patch.weight(i, j));
      }
    for (int k = 0; k < 9; ++k) ids[k] = base + k;
    grid->InsertNextCell(VTK_BEZIER_QUADRILATERAL, 9, ids);
    degrees->InsertNextTuple3(2, 2, 0);
    face->InsertNextValue(static_cast<int>(f));
    circ->InsertNextValue(report.diagonal > 0 ? report.perFace[f] / report.diagonal : 0.0);
    umbilic->InsertNextValue(patch.usedUmbilicFallback() ? 1 : 0);
    const PatchQuality& pq = quality.patches[f];
    crossed->InsertNextValue(pq.crossed ? 1 : 0);
    folded->InsertNextValue(pq.folded ? 1 : 0);
    jacobian->InsertNextValue(pq.minJacobianRatio);
    area->InsertNextValue(pq.area);
    distance->InsertNextValue(pq.maxDistance);
    deviation->InsertNextValue(pq.maxNormalDeviationDeg);
  }
  grid->SetPoints(points);
  grid->GetPointData()->SetRationalWeights(weights);
  grid->GetCellData()->SetHigherOrderDegrees(degrees);
  grid->GetCellData()->AddArray(face);
  grid->GetCellData()->AddArray(circ);
  grid->GetCellData()->AddArray(umbilic);
  for (vtkDataArray* a : {static_cast<vtkDataArray*>(crossed), static_cast<vtkDataArray*>(folded),
                          static_cast<vtkDataArray*>(jacobian), static_cast<vtkDataArray*>(area)})
    grid->GetCellData()->AddArray(a);
  if (quality.hasReference) {
    grid->GetCellData()->AddArray(distance);
    grid->GetCellData()->AddArray(deviation);
  }
  return grid;
}

/// Every arc as VTK_BEZIER_CURVE cells with cell data `edge` and `radius`, and `turning_deg`,
/// `long_arc` if `turning` (per arc) is given.
vtkSmartPointer<vtkUnstructuredGrid> arcGridOf(const std::vector<CircularArc>& arcs,
                                               const std::vector<double>* turning = nullptr) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto weights = doubleArray("RationalWeights", 1);
  auto degrees = doubleArray("HigherOrderDegrees", 3);
  auto edge = intArray("edge");
  auto radius = doubleArray("radius", 1);
  auto turn = doubleArray("turning_deg", 1);
  auto longArc = intArray("long_arc");
  for (size_t e = 0; e < arcs.size(); ++e) {
    const CircularArc& arc = arcs[e];
    for (const RationalQuadratic& q : arc.toRationalBezier()) {
      // VTK's degree-2 curve order is [P0, P2, P1].
      const vtkIdType a = points->InsertNextPoint(q.p0.data());
      const vtkIdType b = points->InsertNextPoint(q.p2.data());
      const vtkIdType c = points->InsertNextPoint(q.p1.data());
      weights->InsertNextValue(1.0);
      weights->InsertNextValue(1.0);
      weights->InsertNextValue(q.w1);
      const vtkIdType ids[3] = {a, b, c};
      grid->InsertNextCell(VTK_BEZIER_CURVE, 3, ids);
      degrees->InsertNextTuple3(2, 0, 0);
      edge->InsertNextValue(static_cast<int>(e));
      radius->InsertNextValue(arc.isStraight() ? 0.0 : arc.radius());
      if (turning) {
        turn->InsertNextValue((*turning)[e]);
        longArc->InsertNextValue((*turning)[e] >= 90.0 ? 1 : 0);
      }
    }
  }
  grid->SetPoints(points);
  grid->GetPointData()->SetRationalWeights(weights);
  grid->GetCellData()->SetHigherOrderDegrees(degrees);
  grid->GetCellData()->AddArray(edge);
  grid->GetCellData()->AddArray(radius);
  if (turning) {
    grid->GetCellData()->AddArray(turn);
    grid->GetCellData()->AddArray(longArc);
  }
  return grid;
}

vtkSmartPointer<vtkUnstructuredGrid> arcGrid(const CyclidicCas& cas, const CasQuality& quality) {
  std::vector<CircularArc> arcs;
  arcs.reserve(cas.edges.size());
  for (const CasEdge& ed : cas.edges) arcs.emplace_back(cas.mesh.vertices[ed.v], cas.mesh.vertices[ed.w], ed.avw);
  return arcGridOf(arcs, &quality.turningDeg);
}

vtkSmartPointer<vtkUnstructuredGrid> nodeGrid(const CyclidicCas& cas, const CasQuality& quality) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto e1 = doubleArray("e1", 3), e2 = doubleArray("e2", 3), n = doubleArray("normal", 3);
  for (size_t v = 0; v < cas.mesh.vertices.size(); ++v) {
    const vtkIdType id = points->InsertNextPoint(cas.mesh.vertices[v].data());
    grid->InsertNextCell(VTK_VERTEX, 1, &id);
    const Frame& f = cas.frames[v];
    e1->InsertNextTuple3(f(0, 0), f(1, 0), f(2, 0));
    e2->InsertNextTuple3(f(0, 1), f(1, 1), f(2, 1));
    n->InsertNextTuple3(f(0, 2), f(1, 2), f(2, 2));
  }
  grid->SetPoints(points);
  grid->GetPointData()->AddArray(e1);
  grid->GetPointData()->AddArray(e2);
  grid->GetPointData()->AddArray(n);
  grid->GetPointData()->AddArray(meanCurvatureArray(meanCurvature(cas)));
  grid->GetPointData()->SetActiveVectors("normal");
  if (quality.hasReference) {
    auto deviation = doubleArray("normal_deviation_ref_deg", 1), distance = doubleArray("distance_ref", 1);
    for (size_t v = 0; v < cas.mesh.vertices.size(); ++v) {
      deviation->InsertNextValue(quality.nodeNormalDeviationDeg[v]);
      distance->InsertNextValue(quality.nodeDistance[v]);
    }
    grid->GetPointData()->AddArray(deviation);
    grid->GetPointData()->AddArray(distance);
  }
  return grid;
}
} // namespace

std::vector<std::string> writeCasVtk(const std::string& prefix, const CyclidicCas& cas, const CasQuality* quality) {
  std::vector<std::string> written;
  CasQuality own;
  if (!quality) {
    if (cas.patches.size() == cas.mesh.faces.size()) {
      own = measureCasQuality(cas);
    } else { // no patches: the arcs' turning angles only
      for (const CasEdge& ed : cas.edges)
        own.turningDeg.push_back(CircularArc(cas.mesh.vertices[ed.v], cas.mesh.vertices[ed.w], ed.avw).chordAngle() *
                                 180.0 / M_PI);
    }
    quality = &own;
  }
  const std::string patches = prefix + "_patches.vtu", arcs = prefix + "_arcs.vtu", nodes = prefix + "_nodes.vtu";
  if (!cas.patches.empty()) {
    writeVtuAtomically(patches, patchGrid(cas, *quality));
    written.push_back(patches);
  }
  writeVtuAtomically(arcs, arcGrid(cas, *quality));
  written.push_back(arcs);
  writeVtuAtomically(nodes, nodeGrid(cas, *quality));
  written.push_back(nodes);
  return written;
}

std::vector<std::string> writeGeneralCasVtk(const std::string& prefix, const GeneralCas& cas) {
  const std::string arcs = prefix + "_arcs.vtu", nodes = prefix + "_nodes.vtu";
  auto arcGrid = arcGridOf(cas.arcs());
  if (!cas.radius.empty()) { // radius repetition: the group of each arc's edge, −1 for none
    auto group = intArray("radius_group");
    auto edge = arcGrid->GetCellData()->GetArray("edge");
    for (vtkIdType c = 0; c < arcGrid->GetNumberOfCells(); ++c)
      group->InsertNextValue(cas.radius.groupOfEdge[static_cast<size_t>(edge->GetTuple1(c))]);
    arcGrid->GetCellData()->AddArray(group);
  }
  writeVtuAtomically(arcs, arcGrid);
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  auto n = doubleArray("normal", 3);
  auto boundary = intArray("on_boundary");
  for (size_t v = 0; v < cas.mesh.vertices.size(); ++v) {
    const vtkIdType id = points->InsertNextPoint(cas.mesh.vertices[v].data());
    grid->InsertNextCell(VTK_VERTEX, 1, &id);
    n->InsertNextTuple3(cas.normals[v].x(), cas.normals[v].y(), cas.normals[v].z());
    boundary->InsertNextValue(v < cas.onBoundary.size() ? cas.onBoundary[v] : 0);
  }
  grid->SetPoints(points);
  grid->GetPointData()->AddArray(n);
  grid->GetPointData()->AddArray(boundary);
  grid->GetPointData()->AddArray(meanCurvatureArray(meanCurvature(cas)));
  grid->GetPointData()->SetActiveVectors("normal");
  writeVtuAtomically(nodes, grid);
  return {arcs, nodes};
}

std::string vtkVersionString() {
  return vtkVersion::GetVTKVersion();
}

} // namespace dupin
