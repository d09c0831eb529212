#include "viz/render.h"

#include "common/atomic_file.h"
#include "common/error.h"
#include "geometry/circle.h"
#include "mesh/mesh_topology.h"
#include "mesh/polygon_mesh.h"
#include "viz/volume_vtk.h"
#include "viz/vtk_util.h"

#include <vtkActor.h>
#include <vtkAppendPolyData.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkColorTransferFunction.h>
#include <vtkCompositeDataIterator.h>
#include <vtkDataSetSurfaceFilter.h>
#include <vtkFloatArray.h>
#include <vtkLookupTable.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnstructuredGrid.h>
#include <vtkVariant.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLMultiBlockDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <X11/Xlib.h>

#if defined(__SANITIZE_ADDRESS__)
#include <dlfcn.h>
#include <link.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <stdexcept>

namespace dupin {

/// The drawn geometry: polygons with cell arrays, polylines, vertices (read from files), and the
/// exact patches and arcs of dupin's structures, which renderToPng tessellates to the pixel size;
/// plus the preferred view.
struct RenderScene::Data {
  std::string title;
  std::vector<std::string> notes;
  std::vector<std::string> metrics;
  std::string defaultMetric;
  vtkSmartPointer<vtkPolyData> surfaces, arcs, nodes; // each may be empty, never null
  std::vector<CyclidePatch> patches;                  // exact surfaces (drawn besides `surfaces`)
  vtkSmartPointer<vtkCellData> patchData;             // one tuple per patch; never null
  std::vector<CircularArc> exactArcs;                 // exact arcs (drawn besides `arcs`)
  bool showEdges = false;                             // outline the polygons of `surfaces` (meshes)
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double azimuthDeg = -60.0, elevationDeg = 28.0;
  double shortestArc = 0.0; // chord of the shortest drawn arc (0 = unknown)
};

namespace {
std::string sci(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2g", x);
  return buf;
}

vtkSmartPointer<vtkPolyData> emptyPolyData() {
  auto p = vtkSmartPointer<vtkPolyData>::New();
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  p->SetPoints(pts);
  return p;
}

/// Silences VTK's own messages (library code never prints) and records whether an error occurred.
class VtkErrorTrap {
public:
  VtkErrorTrap() : previous_(vtkObject::GetGlobalWarningDisplay()) {
    vtkObject::GlobalWarningDisplayOff();
    callback_ = vtkSmartPointer<vtkCallbackCommand>::New();
    callback_->SetClientData(this);
    callback_->SetCallback([](vtkObject*, unsigned long, void* self, void* data) {
      auto* trap = static_cast<VtkErrorTrap*>(self);
      trap->failed_ = true;
      if (data && trap->message_.empty()) trap->message_ = static_cast<const char*>(data);
    });
  }
  ~VtkErrorTrap() { vtkObject::SetGlobalWarningDisplay(previous_); }
  VtkErrorTrap(const VtkErrorTrap&) = delete;
  VtkErrorTrap& operator=(const VtkErrorTrap&) = delete;
  void watch(vtkObject* object) { object->AddObserver(vtkCommand::ErrorEvent, callback_); }
  bool failed() const { return failed_; }
  const std::string& message() const { return message_; }

private:
  int previous_;
  vtkSmartPointer<vtkCallbackCommand> callback_;
  bool failed_ = false;
  std::string message_;
};

/// The cells of `poly` of one kind (0 = vertices, 1 = lines, 2 = polygons) with their cell data.
/// vtkPolyData numbers its cells vertices first, then lines, polygons, strips.
vtkSmartPointer<vtkPolyData> polySubset(vtkPolyData* poly, int kind) {
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(poly->GetPoints());
  out->GetPointData()->ShallowCopy(poly->GetPointData());
  const vtkIdType nv = poly->GetNumberOfVerts(), nl = poly->GetNumberOfLines(), np = poly->GetNumberOfPolys();
  vtkIdType first = 0, count = nv;
  if (kind == 0) {
    out->SetVerts(poly->GetVerts());
  } else if (kind == 1) {
    out->SetLines(poly->GetLines());
    first = nv;
    count = nl;
  } else {
    out->SetPolys(poly->GetPolys());
    first = nv + nl;
    count = np;
  }
  vtkCellData* in = poly->GetCellData();
  vtkCellData* cd = out->GetCellData();
  cd->CopyAllocate(in, count);
  for (vtkIdType i = 0; i < count; ++i) cd->CopyData(in, first + i, i);
  return out;
}

/// Display geometry of a grid of (Bezier) cells: their surface, subdivided.
vtkSmartPointer<vtkPolyData> surfaceOf(vtkUnstructuredGrid* grid, int subdivisionLevel) {
  auto filter = vtkSmartPointer<vtkDataSetSurfaceFilter>::New();
  filter->SetInputData(grid);
  filter->SetNonlinearSubdivisionLevel(std::max(0, subdivisionLevel));
  filter->Update();
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->ShallowCopy(filter->GetOutput());
  return out;
}

vtkSmartPointer<vtkPolyData> pointCloud(const std::vector<Eigen::Vector3d>& points) {
  auto poly = emptyPolyData();
  auto verts = vtkSmartPointer<vtkCellArray>::New();
  for (const auto& p : points) {
    const vtkIdType id = poly->GetPoints()->InsertNextPoint(p.data());
    verts->InsertNextCell(1, &id);
  }
  poly->SetVerts(verts);
  return poly;
}

double shortestChord(const std::vector<CircularArc>& arcs) {
  double s = 0;
  for (const auto& a : arcs)
    if (a.chordLength() > 0 && (s == 0 || a.chordLength() < s)) s = a.chordLength();
  return s;
}

/// Most quads along a side of one tessellated patch, and pieces of one tessellated arc.
constexpr int kMaxPatchGrid = 32, kMaxArcPieces = 64;

/// The smallest n such that an n x n grid of quads stays within `tolerance` (mesh units) of the
/// exact patch: the deviation of the exact points at the quarter parameters from the bilinear
/// interpolation of the 3 x 3 grid at the half parameters is the chord error of n = 2, and chord
/// errors fall as 1/n^2.
int patchGridSize(const CyclidePatch& patch, double tolerance) {
  Eigen::Vector3d g[3][3];
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) g[i][j] = patch.point(0.5 * i, 0.5 * j);
  double error = 0.0;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) {
      if (i % 2 == 0 && j % 2 == 0) continue; // on the 3 x 3 grid (corners of the sub-quads)
      const double u = 0.25 * i, v = 0.25 * j;
      const int i0 = std::min(i / 2, 1), j0 = std::min(j / 2, 1);
      const double a = 2.0 * u - i0, b = 2.0 * v - j0;
      const Eigen::Vector3d bilinear = (1 - a) * (1 - b) * g[i0][j0] + a * (1 - b) * g[i0 + 1][j0] +
                                       (1 - a) * b * g[i0][j0 + 1] + a * b * g[i0 + 1][j0 + 1];
      error = std::max(error, (patch.point(u, v) - bilinear).norm());
    }
  if (!std::isfinite(error)) return kMaxPatchGrid;
  const double n = 2.0 * std::sqrt(error / tolerance);
  return n >= kMaxPatchGrid ? kMaxPatchGrid : std::max(1, static_cast<int>(std::ceil(n)));
}

/// The patches as quads (each patch its own grid of patchGridSize(tolerance)) with the exact unit
/// normals as point normals, and the cell array `metric` of `patchData` (one tuple per patch)
/// copied to every quad of the patch; no array if `metric` is empty or not there.
vtkSmartPointer<vtkPolyData> tessellatePatches(const std::vector<CyclidePatch>& patches, vtkCellData* patchData,
                                               const std::string& metric, double tolerance) {
  std::vector<int> sizes(patches.size());
  vtkIdType numPoints = 0, numQuads = 0;
  for (size_t p = 0; p < patches.size(); ++p) {
    sizes[p] = patchGridSize(patches[p], tolerance);
    numPoints += static_cast<vtkIdType>(sizes[p] + 1) * (sizes[p] + 1);
    numQuads += static_cast<vtkIdType>(sizes[p]) * sizes[p];
  }
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(numPoints);
  auto normals = vtkSmartPointer<vtkFloatArray>::New();
  normals->SetName("Normals");
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(numPoints);
  auto quads = vtkSmartPointer<vtkCellArray>::New();
  quads->AllocateExact(numQuads, 4 * numQuads);
  vtkDataArray* source = metric.empty() ? nullptr : patchData->GetArray(metric.c_str());
  vtkSmartPointer<vtkDataArray> values;
  if (source) {
    values.TakeReference(source->NewInstance());
    values->SetName(source->GetName());
    values->SetNumberOfComponents(source->GetNumberOfComponents());
    values->SetNumberOfTuples(numQuads);
  }
  vtkIdType point = 0, quad = 0;
  for (size_t p = 0; p < patches.size(); ++p) {
    const int n = sizes[p];
    const vtkIdType first = point;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i, ++point) {
        Eigen::Vector3d x, fu, fv;
        patches[p].evaluate(double(i) / n, double(j) / n, &x, &fu, &fv);
        Eigen::Vector3d normal = fu.cross(fv);
        const double length = normal.norm();
        normal = length > 0 && std::isfinite(length) ? Eigen::Vector3d(normal / length) : Eigen::Vector3d::UnitZ();
        points->SetPoint(point, x.data());
        normals->SetTuple3(point, normal.x(), normal.y(), normal.z());
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i, ++quad) {
        const vtkIdType c = first + j * (n + 1) + i;
        const vtkIdType ids[4] = {c, c + 1, c + n + 2, c + n + 1};
        quads->InsertNextCell(4, ids);
        if (values) values->SetTuple(quad, static_cast<vtkIdType>(p), source);
      }
  }
  auto poly = vtkSmartPointer<vtkPolyData>::New();
  poly->SetPoints(points);
  poly->SetPolys(quads);
  poly->GetPointData()->SetNormals(normals);
  if (values) poly->GetCellData()->AddArray(values);
  return poly;
}

/// The arcs as polylines whose chords stay within `tolerance` (mesh units) of the circles.
vtkSmartPointer<vtkPolyData> arcPolylines(const std::vector<CircularArc>& arcs, double tolerance) {
  auto poly = emptyPolyData();
  auto lines = vtkSmartPointer<vtkCellArray>::New();
  std::vector<vtkIdType> ids;
  for (const CircularArc& arc : arcs) {
    int pieces = 1;
    if (!arc.isStraight()) {
      // a chord over the angle phi deviates from its circle by r (1 - cos(phi / 2))
      const double r = arc.radius(), c = 1.0 - std::min(tolerance / r, 1.0);
      const double phi = 2.0 * std::acos(c);
      pieces = phi > 0 ? static_cast<int>(std::ceil(arc.sweepAngle() / phi)) : kMaxArcPieces;
      pieces = std::clamp(pieces, 1, kMaxArcPieces);
    }
    ids.clear();
    for (int i = 0; i <= pieces; ++i) {
      const Eigen::Vector3d x = arc.pointAt(double(i) / pieces);
      ids.push_back(poly->GetPoints()->InsertNextPoint(x.data()));
    }
    lines->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
  }
  poly->SetLines(lines);
  return poly;
}

/// Grows the bounds b (xmin, xmax, ...) by x.
void grow(double b[6], const Eigen::Vector3d& x) {
  for (int i = 0; i < 3; ++i) {
    b[2 * i] = std::min(b[2 * i], x[i]);
    b[2 * i + 1] = std::max(b[2 * i + 1], x[i]);
  }
}

/// 4-point Gauss-Legendre area of a patch (mesh units^2).
double patchArea(const CyclidePatch& patch) {
  static const double x[4] = {0.0694318442029737, 0.3300094782075719, 0.6699905217924281, 0.9305681557970263};
  static const double w[4] = {0.1739274225687269, 0.3260725774312731, 0.3260725774312731, 0.1739274225687269};
  double area = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      Eigen::Vector3d p, fu, fv;
      patch.evaluate(x[i], x[j], &p, &fu, &fv);
      area += w[i] * w[j] * fu.cross(fv).norm();
    }
  return area;
}

/// One-component cell arrays of the surfaces (the colourable metrics), skipping VTK's own.
std::vector<std::string> colourableArrays(vtkCellData* cd) {
  std::vector<std::string> names;
  for (int i = 0; i < cd->GetNumberOfArrays(); ++i) {
    vtkDataArray* a = cd->GetArray(i);
    if (!a || !a->GetName() || a->GetNumberOfComponents() != 1) continue;
    const std::string name = a->GetName();
    if (name == "HigherOrderDegrees" || name.rfind("vtk", 0) == 0) continue;
    names.push_back(name);
  }
  return names;
}

Eigen::Vector3d meanNormal(const std::vector<Frame>& frames) {
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (const Frame& f : frames) up += f.col(2);
  // A closed or twisted surface has no mean normal: look from above the z axis then.
  if (frames.empty() || up.norm() < 0.2 * static_cast<double>(frames.size())) return Eigen::Vector3d::UnitZ();
  return up.normalized();
}

/// Unit vectors a, b completing `up` to a right-handed basis; a is as close to +x as possible.
void horizontalBasis(const Eigen::Vector3d& up, Eigen::Vector3d* a, Eigen::Vector3d* b) {
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - up.x() * up;
  if (x.norm() < 1e-3) x = Eigen::Vector3d::UnitY() - up.y() * up;
  *a = x.normalized();
  *b = up.cross(*a);
}

std::shared_ptr<RenderScene::Data> newData() {
  auto d = std::make_shared<RenderScene::Data>();
  d->surfaces = emptyPolyData();
  d->arcs = emptyPolyData();
  d->nodes = emptyPolyData();
  d->patchData = vtkSmartPointer<vtkCellData>::New();
  return d;
}

void sceneBounds(const RenderScene::Data& d, double b[6]) {
  b[0] = b[2] = b[4] = INFINITY;
  b[1] = b[3] = b[5] = -INFINITY;
  for (vtkPolyData* p : {d.surfaces.Get(), d.arcs.Get(), d.nodes.Get()}) {
    if (!p || p->GetNumberOfPoints() == 0 || p->GetNumberOfCells() == 0) continue;
    double q[6];
    p->GetBounds(q);
    for (int i = 0; i < 3; ++i) {
      b[2 * i] = std::min(b[2 * i], q[2 * i]);
      b[2 * i + 1] = std::max(b[2 * i + 1], q[2 * i + 1]);
    }
  }
  // The exact geometry at a few parameters (enough to place the camera).
  for (const CyclidePatch& patch : d.patches)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) grow(b, patch.point(0.5 * i, 0.5 * j));
  for (const CircularArc& arc : d.exactArcs)
    for (int i = 0; i < 5; ++i) grow(b, arc.pointAt(0.25 * i));
  if (!(b[0] <= b[1]))
    for (int i = 0; i < 6; ++i) b[i] = 0.0;
}

/// A connection to the X server named by DISPLAY (null if unset or unreachable), closed on destruction.
struct XConnection {
  Display* display = nullptr;
  XConnection() {
    const char* name = std::getenv("DISPLAY");
    if (name && *name) display = XOpenDisplay(nullptr);
  }
  ~XConnection() {
    if (display) XCloseDisplay(display);
  }
  XConnection(const XConnection&) = delete;
  XConnection& operator=(const XConnection&) = delete;
};

/// Colours for integer labels (layers): a qualitative palette (Tableau 10).
constexpr double kPalette[10][3] = {
    {0.306, 0.475, 0.655}, {0.949, 0.557, 0.169}, {0.349, 0.631, 0.310}, {0.882, 0.341, 0.349}, {0.463, 0.718, 0.698},
    {0.929, 0.788, 0.282}, {0.690, 0.478, 0.631}, {1.000, 0.616, 0.655}, {0.612, 0.459, 0.373}, {0.729, 0.690, 0.675}};

vtkSmartPointer<vtkScalarsToColors> colourMap(vtkDataArray* array, double range[2]) {
  array->GetRange(range);
  const bool integer = array->GetDataType() == VTK_INT || array->GetDataType() == VTK_ID_TYPE ||
                       array->GetDataType() == VTK_LONG || array->GetDataType() == VTK_CHAR;
  if (integer && range[1] - range[0] < 10) {
    // Few labels (layers, flags): one colour and one annotated swatch each.
    const int lo = static_cast<int>(range[0]), n = static_cast<int>(range[1] - range[0]) + 1;
    auto lut = vtkSmartPointer<vtkLookupTable>::New();
    lut->IndexedLookupOn();
    lut->SetNumberOfTableValues(n);
    for (int i = 0; i < n; ++i) {
      lut->SetTableValue(i, kPalette[i][0], kPalette[i][1], kPalette[i][2], 1.0);
      lut->SetAnnotation(vtkVariant(lo + i), std::to_string(lo + i));
    }
    return lut;
  }
  if (!(range[1] > range[0])) { // a constant field still gets a readable bar
    const double pad = std::max(std::abs(range[0]) * 1e-3, 1e-300);
    range[0] -= pad;
    range[1] += pad;
  }
  // Diverging cool-to-warm (Moreland), as ParaView's default.
  auto ctf = vtkSmartPointer<vtkColorTransferFunction>::New();
  ctf->SetColorSpaceToDiverging();
  ctf->AddRGBPoint(range[0], 0.230, 0.299, 0.754);
  ctf->AddRGBPoint(range[1], 0.706, 0.016, 0.150);
  return ctf;
}
} // namespace

RenderScene::RenderScene() : data_(newData()) {}
RenderScene::RenderScene(std::shared_ptr<const Data> data) : data_(data ? std::move(data) : newData()) {}
RenderScene retitled(const RenderScene& scene, const std::string& title, const std::vector<std::string>& notes) {
  auto d = std::make_shared<RenderScene::Data>(scene.data());
  d->title = title;
  d->notes = notes;
  return RenderScene(d);
}

const std::string& RenderScene::title() const {
  return data_->title;
}
const std::vector<std::string>& RenderScene::notes() const {
  return data_->notes;
}
const std::vector<std::string>& RenderScene::metrics() const {
  return data_->metrics;
}
const std::string& RenderScene::defaultMetric() const {
  return data_->defaultMetric;
}
std::array<double, 6> RenderScene::bounds() const {
  std::array<double, 6> b{};
  sceneBounds(*data_, b.data());
  return b;
}
int RenderScene::numSurfaceCells() const {
  return static_cast<int>(data_->surfaces->GetNumberOfCells() + data_->patches.size());
}
int RenderScene::numArcs() const {
  return static_cast<int>(data_->arcs->GetNumberOfCells() + data_->exactArcs.size());
}
int RenderScene::numNodes() const {
  return static_cast<int>(data_->nodes->GetNumberOfCells());
}

RenderScene casScene(const CyclidicCas& cas, const std::string& name) {
  auto d = newData();
  if (!cas.patches.empty()) {
    auto face = namedIntArray("face"), umbilic = namedIntArray("umbilic");
    auto circ = namedDoubleArray("circularity"), area = namedDoubleArray("area");
    const double diag = cas.metrics.diagonal > 0 ? cas.metrics.diagonal : boundingBoxDiagonal(cas.mesh.vertices);
    for (size_t f = 0; f < cas.patches.size(); ++f) {
      const auto& q = cas.mesh.faces[f];
      const auto& p = cas.mesh.vertices;
      const double r = q.size() == 4 ? concyclicityResidual(p[q[0]], p[q[1]], p[q[2]], p[q[3]]) : 0.0;
      face->InsertNextValue(static_cast<int>(f));
      circ->InsertNextValue(diag > 0 ? r / diag : r);
      umbilic->InsertNextValue(cas.patches[f].usedUmbilicFallback() ? 1 : 0);
      area->InsertNextValue(patchArea(cas.patches[f]));
    }
    for (vtkDataArray* a : {static_cast<vtkDataArray*>(area), static_cast<vtkDataArray*>(circ),
                            static_cast<vtkDataArray*>(face), static_cast<vtkDataArray*>(umbilic)})
      d->patchData->AddArray(a);
    d->patches = cas.patches;
    d->metrics = colourableArrays(d->patchData);
    d->defaultMetric = "area";
  }
  std::vector<CircularArc> arcs;
  for (const CasEdge& e : cas.edges) arcs.emplace_back(cas.mesh.vertices[e.v], cas.mesh.vertices[e.w], e.avw);
  d->shortestArc = shortestChord(arcs);
  d->exactArcs = std::move(arcs);
  d->nodes = pointCloud(cas.mesh.vertices);
  d->up = meanNormal(cas.frames);
  d->title = name;
  d->notes.push_back("cyclidic CAS: " + std::to_string(cas.mesh.numVertices()) + " nodes, " +
                     std::to_string(cas.edges.size()) + " arcs, " + std::to_string(cas.mesh.numFaces()) + " patches");
  d->notes.push_back("max face circularity " + sci(cas.metrics.maxCircularity) + ", holonomy " +
                     sci(cas.holonomy.maxFace) + ", " + std::to_string(cas.metrics.numSingularVertices) +
                     " singular vertices");
  return RenderScene(d);
}

RenderScene meshScene(const PolygonMesh& mesh, const std::string& name) {
  if (mesh.faces.empty()) throw InputError(name, "the mesh has no faces to draw");
  auto d = newData();
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(mesh.numVertices());
  for (int v = 0; v < mesh.numVertices(); ++v) {
    if (!mesh.vertices[v].allFinite())
      throw InputError(name, "vertex " + std::to_string(v) + " has a non-finite coordinate");
    points->SetPoint(v, mesh.vertices[v].data());
  }
  bool quads = true;
  auto polys = vtkSmartPointer<vtkCellArray>::New();
  auto face = namedIntArray("face"), sides = namedIntArray("sides");
  std::vector<vtkIdType> ids;
  for (int f = 0; f < mesh.numFaces(); ++f) {
    const auto& q = mesh.faces[f];
    if (q.size() < 3) throw InputError(name, "face " + std::to_string(f) + " has fewer than 3 vertices");
    ids.clear();
    for (int v : q) {
      if (v < 0 || v >= mesh.numVertices())
        throw InputError(name, "face " + std::to_string(f) + ": vertex index " + std::to_string(v) + " out of range");
      ids.push_back(v);
    }
    polys->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    face->InsertNextValue(f);
    sides->InsertNextValue(static_cast<int>(q.size()));
    quads = quads && q.size() == 4;
  }
  d->surfaces->SetPoints(points);
  d->surfaces->SetPolys(polys);
  d->surfaces->GetCellData()->AddArray(face);
  d->surfaces->GetCellData()->AddArray(sides);
  if (quads) {
    auto circ = namedDoubleArray("circularity");
    const double diag = boundingBoxDiagonal(mesh.vertices);
    const auto& p = mesh.vertices;
    for (const auto& q : mesh.faces) {
      const double r = concyclicityResidual(p[q[0]], p[q[1]], p[q[2]], p[q[3]]);
      circ->InsertNextValue(diag > 0 ? r / diag : r);
    }
    d->surfaces->GetCellData()->AddArray(circ);
  }
  d->metrics = colourableArrays(d->surfaces->GetCellData());
  d->showEdges = true;
  // Look from the side the faces face (their summed vector areas), as for a CAS's mean normal.
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (const auto& q : mesh.faces) {
    Eigen::Vector3d area = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < q.size(); ++i) area += mesh.vertices[q[i]].cross(mesh.vertices[q[(i + 1) % q.size()]]);
    up += 0.5 * area;
    total += 0.5 * area.norm();
  }
  if (total > 0 && up.norm() >= 0.2 * total) d->up = up.normalized();
  d->title = std::filesystem::path(name).filename().string();
  d->notes.push_back("mesh: " + std::to_string(mesh.numVertices()) + " vertices, " + std::to_string(mesh.numFaces()) +
                     (quads ? " quads" : " faces"));
  return RenderScene(d);
}

RenderScene volumeScene(const VolumeStructure& vol, const std::string& name, const CutAway& cut) {
  if (vol.cells.empty() || vol.cellMetrics.size() != vol.cells.size())
    throw std::invalid_argument("volumeScene: needs the cells and computeVolumeMetrics()");
  auto d = newData();
  const VtkErrorTrap quiet;
  d->up = meanNormal(vol.base.frames);
  d->azimuthDeg = cut.azimuthDeg;
  Eigen::Vector3d a, b;
  horizontalBasis(d->up, &a, &b);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : vol.vertices) centre += p / static_cast<double>(vol.vertices.size());
  const int nf = vol.numBaseFaces();
  // Keep the cells outside the wedge; the wedge widens with the layer so that each layer shows.
  std::vector<int> kept;
  for (size_t c = 0; c < vol.cells.size(); ++c) {
    const int layer = static_cast<int>(c) / nf;
    bool keep = true;
    if (cut.enabled) {
      const Eigen::Vector3d x = vol.cells[c].point(0.5, 0.5, 0.5) - centre;
      const double phi = std::atan2(x.dot(b), x.dot(a)) * 180.0 / M_PI;
      const double diff = std::remainder(phi - cut.azimuthDeg, 360.0);
      keep = std::abs(diff) > 0.5 * (cut.baseAngleDeg + cut.stepAngleDeg * layer);
    }
    if (keep) kept.push_back(static_cast<int>(c));
  }
  if (kept.empty()) // the wedge took everything (a tiny structure): show it whole
    for (size_t c = 0; c < vol.cells.size(); ++c) kept.push_back(static_cast<int>(c));

  // Only the faces that can be seen: a face of two kept cells lies inside the solid. Faces are
  // told apart by their corner vertices (volume.json order: VTK_HEXAHEDRON corners).
  static const int kFaceCorners[6][4] = {{0, 3, 4, 7}, {1, 2, 5, 6}, {0, 1, 4, 5},
                                         {2, 3, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}};
  auto faceKey = [&](int c, int i) {
    const std::array<int, 8> corners = vol.cellVertices(c / nf, c % nf);
    std::array<int, 4> key{};
    for (int m = 0; m < 4; ++m) key[m] = corners[kFaceCorners[i][m]];
    std::sort(key.begin(), key.end());
    return key;
  };
  std::map<std::array<int, 4>, int> uses;
  for (int c : kept)
    for (int i = 0; i < 6; ++i) ++uses[faceKey(c, i)];
  const MeshTopology topo(vol.base.mesh);
  std::map<std::pair<int, int>, int> edgeOf; // (smaller, larger base vertex) -> base edge
  for (int e = 0; e < topo.numEdges(); ++e) edgeOf[std::minmax(topo.origin(2 * e), topo.target(2 * e))] = e;
  std::vector<int> owner; // kept cell of each drawn face
  // The arcs bounding the drawn faces: (vertex layer, base edge) and (cell layer, base vertex).
  std::set<std::pair<int, int>> horizontal, vertical;
  for (int c : kept) {
    const int layer = c / nf, f = c % nf;
    const auto& q = vol.base.mesh.faces[f];
    for (int i = 0; i < 6; ++i) {
      if (uses[faceKey(c, i)] > 1) continue;
      d->patches.push_back(vol.cells[c].face(i));
      owner.push_back(c);
      if (i >= 4) { // bottom (s = 0) or top (s = 1): the face's four edges
        for (int m = 0; m < 4; ++m) horizontal.insert({layer + i - 4, edgeOf.at(std::minmax(q[m], q[(m + 1) % 4]))});
        continue;
      }
      const int a = q[kFaceCorners[i][0]], b = q[kFaceCorners[i][1]]; // the side's corners on the CAS face
      const int e = edgeOf.at(std::minmax(a, b));
      horizontal.insert({layer, e});
      horizontal.insert({layer + 1, e});
      vertical.insert({layer, a});
      vertical.insert({layer, b});
    }
  }
  auto cellData = vtkSmartPointer<vtkUnstructuredGrid>::New(); // only to carry the arrays
  addVolumeCellData(cellData, vol, owner);
  d->patchData->ShallowCopy(cellData->GetCellData());
  d->metrics = colourableArrays(d->patchData);
  d->defaultMetric = "layer";

  std::vector<std::vector<CircularArc>> byLayer(vol.numLayers + 1), verticalByLayer(vol.numLayers);
  std::vector<CircularArc> arcs;
  std::set<int> nodeIds;
  for (const auto& [layer, e] : horizontal) {
    if (byLayer[layer].empty()) byLayer[layer] = layerArcs(vol, layer);
    arcs.push_back(byLayer[layer][e]);
    nodeIds.insert(vol.vertexIndex(layer, topo.origin(2 * e)));
    nodeIds.insert(vol.vertexIndex(layer, topo.target(2 * e)));
  }
  for (const auto& [layer, v] : vertical) {
    if (verticalByLayer[layer].empty()) verticalByLayer[layer] = verticalArcs(vol, layer);
    arcs.push_back(verticalByLayer[layer][v]);
  }
  d->shortestArc = shortestChord(arcs);
  d->exactArcs = std::move(arcs);
  std::vector<Eigen::Vector3d> nodes;
  for (int i : nodeIds) nodes.push_back(vol.vertices[i]);
  d->nodes = pointCloud(nodes);

  const VolumeMetrics& m = vol.metrics;
  d->title = name;
  d->notes.push_back("3D cyclidic structure: " + std::to_string(vol.numLayers) + " layers, " +
                     std::to_string(vol.cells.size()) + " cells" +
                     (kept.size() < vol.cells.size()
                          ? " (" + std::to_string(vol.cells.size() - kept.size()) + " cut away)"
                          : std::string()));
  d->notes.push_back("max face circularity " + sci(m.maxFaceCircularity) + ", orthogonality error " +
                     sci(m.maxCellOrthogonalityError) + ", volume " + sci(m.totalVolume));
  return RenderScene(d);
}

RenderScene fileScene(const std::string& path, int subdivisionLevel) {
  {
    std::ifstream probe(path);
    if (!probe) throw InputError(path, "cannot open file");
  }
  const std::string ext = std::filesystem::path(path).extension().string();
  VtkErrorTrap trap;
  std::vector<vtkSmartPointer<vtkUnstructuredGrid>> grids;
  if (ext == ".vtu") {
    auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    trap.watch(reader);
    if (!reader->CanReadFile(path.c_str())) throw InputError(path, "not a VTK XML unstructured grid file (.vtu)");
    reader->SetFileName(path.c_str());
    reader->Update();
    if (trap.failed() || reader->GetErrorCode() != 0 || !reader->GetOutput())
      throw InputError(path, "not a readable VTK unstructured grid (.vtu)" +
                                 (trap.message().empty() ? std::string() : ": " + trap.message()));
    grids.emplace_back(reader->GetOutput());
  } else if (ext == ".vtm") {
    auto reader = vtkSmartPointer<vtkXMLMultiBlockDataReader>::New();
    trap.watch(reader);
    if (!reader->CanReadFile(path.c_str())) throw InputError(path, "not a VTK XML multiblock file (.vtm)");
    reader->SetFileName(path.c_str());
    reader->Update();
    auto* mb = vtkMultiBlockDataSet::SafeDownCast(reader->GetOutputDataObject(0));
    if (trap.failed() || reader->GetErrorCode() != 0 || !mb)
      throw InputError(path, "not a readable VTK multiblock file (.vtm)");
    auto it = vtkSmartPointer<vtkCompositeDataIterator>::Take(mb->NewIterator());
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
      if (auto* g = vtkUnstructuredGrid::SafeDownCast(it->GetCurrentDataObject())) grids.emplace_back(g);
  } else {
    throw InputError(path, "cannot render '" + ext +
                               "' files (expected cas.json, volume.json, .vtu, .vtm, .obj, .off or .ply)");
  }
  auto d = newData();
  auto surfaces = vtkSmartPointer<vtkAppendPolyData>::New(), arcs = vtkSmartPointer<vtkAppendPolyData>::New(),
       nodes = vtkSmartPointer<vtkAppendPolyData>::New();
  vtkIdType numCells = 0;
  std::set<int> types;
  for (const auto& g : grids) {
    numCells += g->GetNumberOfCells();
    for (vtkIdType c = 0; c < g->GetNumberOfCells(); ++c) types.insert(g->GetCellType(c));
    const auto surface = surfaceOf(g, subdivisionLevel);
    if (surface->GetNumberOfPolys() > 0) surfaces->AddInputData(polySubset(surface, 2));
    if (surface->GetNumberOfLines() > 0) arcs->AddInputData(polySubset(surface, 1));
    if (surface->GetNumberOfVerts() > 0) nodes->AddInputData(polySubset(surface, 0));
  }
  if (numCells == 0) throw InputError(path, "the file holds no cells to draw");
  for (auto [append, target] : {std::make_pair(surfaces.Get(), &d->surfaces), std::make_pair(arcs.Get(), &d->arcs),
                                std::make_pair(nodes.Get(), &d->nodes)})
    if (append->GetNumberOfInputConnections(0) > 0) {
      append->Update();
      target->TakeReference(vtkPolyData::New());
      (*target)->ShallowCopy(append->GetOutput());
    }
  d->metrics = colourableArrays(d->surfaces->GetCellData());
  for (const char* preferred : {"layer", "area", "circularity", "circularity_error"})
    if (d->defaultMetric.empty() && std::count(d->metrics.begin(), d->metrics.end(), preferred))
      d->defaultMetric = preferred;
  if (d->defaultMetric.empty() && !d->metrics.empty()) d->defaultMetric = d->metrics.front();
  d->title = std::filesystem::path(path).filename().string();
  std::string kinds;
  for (int t : types) {
    const char* n = t == VTK_BEZIER_HEXAHEDRON      ? "Bezier hexahedra"
                    : t == VTK_BEZIER_QUADRILATERAL ? "Bezier quads"
                    : t == VTK_BEZIER_CURVE         ? "Bezier curves"
                    : t == VTK_HEXAHEDRON           ? "hexahedra"
                    : t == VTK_VERTEX               ? "vertices"
                                                    : nullptr;
    kinds += (kinds.empty() ? "" : ", ") + (n ? std::string(n) : "cell type " + std::to_string(t));
  }
  d->notes.push_back(std::to_string(numCells) + " cells (" + kinds + ")");
  return RenderScene(d);
}

namespace {
/// LeakSanitizer looks for leaks at exit, after the GL driver that the first render dlopen()ed
/// (Mesa: libGLX_mesa, swrast_dri, libLLVM) has been dlclose()d again. Memory the driver still
/// references from its own globals then reads as leaked from "<unknown module>", which no
/// suppression can name. Under AddressSanitizer the modules loaded by the render stay mapped
/// (RTLD_NODELETE), so LeakSanitizer sees those references; otherwise this does nothing.
class KeepRenderModulesMapped {
public:
#if defined(__SANITIZE_ADDRESS__)
  KeepRenderModulesMapped() : before_(loaded()) {}
  void pin() const {
    for (const std::string& name : loaded())
      if (!before_.count(name)) dlopen(name.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
  }

private:
  static std::set<std::string> loaded() {
    std::set<std::string> names;
    dl_iterate_phdr(
        [](dl_phdr_info* info, size_t, void* out) {
          if (info->dlpi_name && *info->dlpi_name) static_cast<std::set<std::string>*>(out)->insert(info->dlpi_name);
          return 0;
        },
        &names);
    return names;
  }
  std::set<std::string> before_;
#else
  void pin() const {}
#endif
};
} // namespace

bool displayAvailable() {
  return XConnection().display != nullptr;
}

void renderToPng(const std::string& pngPath, const RenderScene& scene, const RenderOptions& options) {
  if (options.width <= 0 || options.height <= 0 || options.width > 16384 || options.height > 16384)
    throw InputError("<arguments>", "image size must be between 1x1 and 16384x16384 pixels");
  const RenderScene::Data& d = scene.data();
  const std::string metric = options.metric.empty() ? d.defaultMetric : options.metric;
  if (!options.metric.empty() && !std::count(d.metrics.begin(), d.metrics.end(), metric)) {
    std::string known;
    for (const auto& m : d.metrics) known += (known.empty() ? "" : ", ") + m;
    throw InputError("<arguments>", "--metric " + metric +
                                        ": not in this scene (available: " + (known.empty() ? "none" : known) + ")");
  }
  // Debian's VTK renders through GLX only; without a display it aborts the process. The
  // connection opened for the check is handed to VTK and closed only after the window is gone:
  // closing the last client of an X server resets it, and VTK's own connection made during the
  // reset fails (VTK aborts then).
  const XConnection x;
  if (!x.display)
    throw ComputationError(
        std::string("rendering needs an X display, and ") +
        (std::getenv("DISPLAY") && *std::getenv("DISPLAY") ? "DISPLAY cannot be opened" : "DISPLAY is not set") +
        ": run under a virtual one, e.g. 'xvfb-run -a dupin render ...'");
  VtkErrorTrap trap;
  double b[6];
  sceneBounds(d, b);
  const Eigen::Vector3d lo(b[0], b[2], b[4]), hi(b[1], b[3], b[5]);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double diag = std::max((hi - lo).norm(), 1e-12);

  auto renderer = vtkSmartPointer<vtkRenderer>::New();
  renderer->SetBackground(options.background[0], options.background[1], options.background[2]);
  renderer->UseFXAAOn();

  // A 3/4 view: from the preferred azimuth around "up", some degrees above the horizon.
  Eigen::Vector3d a, bb;
  horizontalBasis(d.up, &a, &bb);
  const double az = d.azimuthDeg * M_PI / 180.0, el = d.elevationDeg * M_PI / 180.0;
  const Eigen::Vector3d dir = std::cos(el) * (std::cos(az) * a + std::sin(az) * bb) + std::sin(el) * d.up;
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(centre.data());
  const Eigen::Vector3d eye = centre + 2.0 * diag * dir;
  camera->SetPosition(eye.data());
  camera->SetViewUp(d.up.data());
  camera->SetViewAngle(30.0);
  renderer->ResetCamera(b);
  camera->Zoom(1.35);
  renderer->ResetCameraClippingRange(b);
  // Mesh units per pixel at the front of the bounding sphere (the finest the picture resolves):
  // the exact geometry is tessellated to half of it, glyphs are sized with it.
  const double nearest = std::max(camera->GetDistance() - 0.5 * diag, 1e-3 * camera->GetDistance());
  const double pixel = 2.0 * nearest * std::tan(0.5 * camera->GetViewAngle() * M_PI / 180.0) / options.height;
  const double focalPixel = pixel * camera->GetDistance() / nearest;

  // The surfaces: polygons read from files and the exact patches, tessellated to the pixel size.
  vtkSmartPointer<vtkPolyData> surfaces = d.surfaces;
  if (!d.patches.empty()) {
    auto tessellated = tessellatePatches(d.patches, d.patchData, metric, 0.5 * pixel);
    if (d.surfaces->GetNumberOfCells() == 0) {
      surfaces = tessellated;
    } else {
      auto append = vtkSmartPointer<vtkAppendPolyData>::New();
      append->AddInputData(d.surfaces);
      append->AddInputData(tessellated);
      append->Update();
      surfaces = append->GetOutput();
    }
  }
  if (surfaces->GetNumberOfCells() > 0) {
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputData(surfaces);
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetAmbient(0.15);
    actor->GetProperty()->SetDiffuse(0.8);
    actor->GetProperty()->SetSpecular(0.15);
    if (d.showEdges) {
      actor->GetProperty()->EdgeVisibilityOn();
      actor->GetProperty()->SetEdgeColor(0.16, 0.17, 0.22);
      actor->GetProperty()->SetLineWidth(1.0f);
    }
    vtkDataArray* array = metric.empty() ? nullptr : surfaces->GetCellData()->GetArray(metric.c_str());
    if (array) {
      double range[2];
      auto colours = colourMap(array, range);
      colours->SetRange(range); // as the mapper would set it while drawing: the legend is laid out first
      mapper->SetScalarModeToUseCellFieldData();
      mapper->SelectColorArray(metric.c_str());
      mapper->SetLookupTable(colours);
      mapper->SetScalarRange(range);
      mapper->ScalarVisibilityOn();
      if (options.showScalarBar) {
        auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
        bar->SetLookupTable(colours);
        bar->SetTitle(metric.c_str());
        bar->SetNumberOfLabels(5);
        bar->SetLabelFormat(range[1] - range[0] < 1e-3 || std::abs(range[1]) >= 1e4 ? "%.2e" : "%.3g");
        bar->SetPosition(0.89, 0.12);
        bar->SetWidth(0.09);
        bar->SetHeight(0.72);
        bar->UnconstrainedFontSizeOn();
        for (vtkTextProperty* t :
             {bar->GetTitleTextProperty(), bar->GetLabelTextProperty(), bar->GetAnnotationTextProperty()}) {
          t->SetColor(0.1, 0.1, 0.1);
          t->SetFontSize(std::max(10, options.height / 55));
          t->ShadowOff();
          t->ItalicOff();
        }
        renderer->AddActor2D(bar);
      }
    } else {
      mapper->ScalarVisibilityOff();
      actor->GetProperty()->SetColor(0.80, 0.78, 0.72);
    }
    renderer->AddActor(actor);
  }
  // Tubes and spheres sized from the diagonal, but thin enough for the shortest arc. They are
  // drawn as shaded lines and points of that width (VTK's tube and sphere impostors): one line
  // per arc and one point per node instead of a polygon mesh each.
  double tube = options.tubeRadius > 0 ? options.tubeRadius * diag : 0.0015 * diag;
  double sphere = options.nodeRadius > 0 ? options.nodeRadius * diag : 0.004 * diag;
  if (d.shortestArc > 0 && options.tubeRadius <= 0) tube = std::min(tube, d.shortestArc / 6);
  if (d.shortestArc > 0 && options.nodeRadius <= 0) sphere = std::min(sphere, d.shortestArc / 4);
  vtkSmartPointer<vtkPolyData> arcs = d.arcs;
  if (!d.exactArcs.empty()) {
    auto lines = arcPolylines(d.exactArcs, 0.5 * pixel);
    if (d.arcs->GetNumberOfCells() == 0) {
      arcs = lines;
    } else {
      auto append = vtkSmartPointer<vtkAppendPolyData>::New();
      append->AddInputData(d.arcs);
      append->AddInputData(lines);
      append->Update();
      arcs = append->GetOutput();
    }
  }
  if (arcs->GetNumberOfCells() > 0) {
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputData(arcs);
    mapper->ScalarVisibilityOff();
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(0.16, 0.17, 0.22);
    actor->GetProperty()->SetSpecular(0.3);
    actor->GetProperty()->SetLineWidth(static_cast<float>(std::max(1.0, 2.0 * tube / focalPixel)));
    actor->GetProperty()->RenderLinesAsTubesOn();
    renderer->AddActor(actor);
  }
  if (d.nodes->GetNumberOfCells() > 0) {
    auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
    mapper->SetInputData(d.nodes);
    mapper->ScalarVisibilityOff();
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    actor->GetProperty()->SetColor(0.72, 0.16, 0.12);
    actor->GetProperty()->SetPointSize(static_cast<float>(std::max(2.0, 2.0 * sphere / focalPixel)));
    actor->GetProperty()->RenderPointsAsSpheresOn();
    renderer->AddActor(actor);
  }
  if (options.showTitle) {
    std::string text = d.title;
    for (const auto& n : d.notes) text += "\n" + n;
    auto title = vtkSmartPointer<vtkTextActor>::New();
    title->SetInput(text.c_str());
    title->GetTextProperty()->SetColor(0.1, 0.1, 0.1);
    title->GetTextProperty()->SetFontSize(std::max(10, options.height / 48));
    title->GetTextProperty()->SetVerticalJustificationToTop();
    title->SetDisplayPosition(options.width / 60, options.height - options.height / 60);
    renderer->AddActor2D(title);
  }

  auto window = vtkSmartPointer<vtkRenderWindow>::New();
  trap.watch(window);
  window->SetDisplayId(x.display);
  window->SetOffScreenRendering(1);
  window->SetSize(options.width, options.height);
  window->SetMultiSamples(0);
  window->AddRenderer(renderer);
  const KeepRenderModulesMapped keep;
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New(); // renders the one frame
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  keep.pin();
  const std::string tmp = temporaryPathFor(pngPath);
  auto writer = vtkSmartPointer<vtkPNGWriter>::New();
  trap.watch(writer);
  writer->SetFileName(tmp.c_str());
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  if (trap.failed() || writer->GetErrorCode() != 0) {
    std::remove(tmp.c_str());
    throw OutputError(pngPath, "could not render or write the picture" +
                                   (trap.message().empty() ? std::string() : ": " + trap.message()));
  }
  commitTemporary(tmp, pngPath);
}

} // namespace dupin
