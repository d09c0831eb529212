#include "viz/step_export.h"

#include "cas/frame_field.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "mesh/mesh_topology.h"

#include <APIHeaderSection_MakeHeader.hxx>
#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepBuilderAPI_MakeFace.hxx>
#include <BRepBuilderAPI_MakeSolid.hxx>
#include <BRepBuilderAPI_Sewing.hxx>
#include <BRepCheck_Analyzer.hxx>
#include <BRepLib.hxx>
#include <BRep_Builder.hxx>
#include <GC_MakeSegment.hxx>
#include <Geom2d_Line.hxx>
#include <Geom_BSplineCurve.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_Circle.hxx>
#include <Geom_TrimmedCurve.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Interface_Static.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_Printer.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <Standard_Failure.hxx>
#include <TColStd_Array1OfInteger.hxx>
#include <TColStd_Array1OfReal.hxx>
#include <TColStd_Array2OfReal.hxx>
#include <TColgp_Array1OfPnt.hxx>
#include <TColgp_Array2OfPnt.hxx>
#include <TCollection_HAsciiString.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Compound.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>
#include <TopoDS_Shell.hxx>
#include <TopoDS_Solid.hxx>
#include <TopoDS_Vertex.hxx>
#include <TopoDS_Wire.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <gp_Ax2.hxx>
#include <gp_Dir2d.hxx>
#include <gp_Pnt2d.hxx>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace dupin {

namespace {
/// Quadratic blossom of p0, p1, p2 at (a, b): the control points of the restriction to [a, b] are
/// blossom(a, a), blossom(a, b), blossom(b, b).
Eigen::Vector4d blossom(const Eigen::Vector4d& p0, const Eigen::Vector4d& p1, const Eigen::Vector4d& p2, double a,
                        double b) {
  return (1 - a) * (1 - b) * p0 + ((1 - a) * b + a * (1 - b)) * p1 + a * b * p2;
}

std::array<double, 3> bernstein2(double t) {
  return {(1 - t) * (1 - t), 2 * t * (1 - t), t * t};
}

gp_Pnt toPnt(const Eigen::Vector3d& p) {
  return gp_Pnt(p.x(), p.y(), p.z());
}
gp_Dir toDir(const Eigen::Vector3d& d) {
  return gp_Dir(d.x(), d.y(), d.z());
}
} // namespace

RationalBiquadratic RationalBiquadratic::fromCyclide(const CyclidePatch& patch) {
  RationalBiquadratic r;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d hp = patch.homogeneousPoint(i, j);
      r.h[i + 3 * j] << hp, patch.weight(i, j);
    }
  return r;
}

Eigen::Vector3d RationalBiquadratic::point(double u, double v) const {
  const auto bu = bernstein2(u), bv = bernstein2(v);
  Eigen::Vector4d s = Eigen::Vector4d::Zero();
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) s += bu[i] * bv[j] * h[i + 3 * j];
  return s.head<3>() / s[3];
}

RationalBiquadratic RationalBiquadratic::restricted(double u0, double u1, double v0, double v1) const {
  RationalBiquadratic mid, out;
  const double ua[3][2] = {{u0, u0}, {u0, u1}, {u1, u1}}, va[3][2] = {{v0, v0}, {v0, v1}, {v1, v1}};
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) mid.h[i + 3 * j] = blossom(h[3 * j], h[1 + 3 * j], h[2 + 3 * j], ua[i][0], ua[i][1]);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) out.h[i + 3 * j] = blossom(mid.h[i], mid.h[i + 3], mid.h[i + 6], va[j][0], va[j][1]);
  return out;
}

std::vector<PositivePiece> positiveWeightPieces(const RationalBiquadratic& patch, double minWeightRatio, int maxDepth) {
  std::vector<PositivePiece> out;
  std::function<void(double, double, double, double, int)> split = [&](double u0, double u1, double v0, double v1,
                                                                       int depth) {
    RationalBiquadratic piece = (u0 == 0 && u1 == 1 && v0 == 0 && v1 == 1) ? patch : patch.restricted(u0, u1, v0, v1);
    double maxAbs = 0.0;
    for (const auto& c : piece.h) maxAbs = std::max(maxAbs, std::abs(c[3]));
    // The sign of the piece: that of the larger |corner weight| (corners are points of the surface).
    const double corners[4] = {piece.h[0][3], piece.h[2][3], piece.h[6][3], piece.h[8][3]};
    const double big =
        *std::max_element(corners, corners + 4, [](double a, double b) { return std::abs(a) < std::abs(b); });
    const double sign = big < 0 ? -1.0 : 1.0;
    int badU = 0, badV = 0, bad = 0;
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        if (!(sign * piece.h[i + 3 * j][3] >= minWeightRatio * maxAbs) || !std::isfinite(piece.h[i + 3 * j][3])) {
          ++bad;
          badU += i == 1;
          badV += j == 1;
        }
    if (bad == 0) {
      if (sign < 0)
        for (auto& c : piece.h) c = -c;
      out.push_back({piece, u0, u1, v0, v1});
      return;
    }
    if (depth >= maxDepth || !(maxAbs > 0) || !std::isfinite(maxAbs))
      throw ComputationError("no positive-weight representation of a patch: its weights keep mixed signs after " +
                             std::to_string(maxDepth) +
                             " subdivisions (its denominator vanishes: a point at infinity near (u, v) = (" +
                             std::to_string(0.5 * (u0 + u1)) + ", " + std::to_string(0.5 * (v0 + v1)) + "))");
    // Halve where the offending weights are: a bad middle weight in u (i = 1) needs a split in u.
    const bool inU = badU > badV || (badU == badV && (u1 - u0) >= (v1 - v0));
    if (inU) {
      const double m = 0.5 * (u0 + u1);
      split(u0, m, v0, v1, depth + 1);
      split(m, u1, v0, v1, depth + 1);
    } else {
      const double m = 0.5 * (v0 + v1);
      split(u0, u1, v0, m, depth + 1);
      split(u0, u1, m, v1, depth + 1);
    }
  };
  split(0, 1, 0, 1, 0);
  return out;
}

namespace {
std::string layerName(int k) {
  return "layer " + std::to_string(k);
}

std::vector<CircularArc> horizontalArcs(const VolumeStructure& vol, const MeshTopology& topo, int layer) {
  std::vector<CircularArc> out;
  out.reserve(topo.numEdges());
  for (int e = 0; e < topo.numEdges(); ++e) {
    const int h = 2 * e, label = vol.base.labels[h];
    const int a = vol.vertexIndex(layer, topo.origin(h)), b = vol.vertexIndex(layer, topo.target(h));
    out.emplace_back(vol.vertices[a], vol.vertices[b], labelSign(label) * vol.frames[a].col(labelAxis(label)));
  }
  return out;
}

double diagonalOf(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0.0;
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}
} // namespace

StepModel stepModelFromCas(const CyclidicCas& cas, const StepContents& contents) {
  StepModel model;
  model.diagonal = diagonalOf(cas.mesh.vertices);
  if (contents.patches) {
    NamedGroup<NamedPatch> g{layerName(0) + " patches", {}};
    for (size_t f = 0; f < cas.patches.size(); ++f)
      g.items.push_back(
          {layerName(0) + " face " + std::to_string(f), RationalBiquadratic::fromCyclide(cas.patches[f])});
    model.patchGroups.push_back(std::move(g));
  }
  if (contents.arcs) {
    NamedGroup<NamedArc> g{layerName(0) + " arcs", {}};
    for (size_t e = 0; e < cas.edges.size(); ++e) {
      const CasEdge& edge = cas.edges[e];
      g.items.push_back({layerName(0) + " edge " + std::to_string(e),
                         CircularArc(cas.mesh.vertices[edge.v], cas.mesh.vertices[edge.w], edge.avw)});
    }
    model.arcGroups.push_back(std::move(g));
  }
  return model;
}

StepModel stepModelFromVolume(const VolumeStructure& vol, const StepContents& contents) {
  const int nf = vol.numBaseFaces();
  if (vol.cells.size() != static_cast<size_t>(vol.numLayers) * nf)
    throw InputError("", "the 3D structure has no cells to export");
  StepModel model;
  model.diagonal = diagonalOf(vol.vertices);
  if (contents.patches)
    for (int k = 0; k <= vol.numLayers; ++k) {
      NamedGroup<NamedPatch> g{layerName(k) + " patches", {}};
      for (int f = 0; f < nf; ++f) {
        const CyclidePatch p = k == 0 ? vol.cells[f].face(4) : vol.cells[(k - 1) * nf + f].face(5);
        g.items.push_back({layerName(k) + " face " + std::to_string(f), RationalBiquadratic::fromCyclide(p)});
      }
      model.patchGroups.push_back(std::move(g));
    }
  if (contents.cells)
    for (int k = 0; k < vol.numLayers; ++k) {
      NamedGroup<NamedCell> g{layerName(k + 1) + " cells", {}};
      for (int f = 0; f < nf; ++f) {
        const CyclidicCell& cell = vol.cells[k * nf + f];
        NamedCell c;
        c.name = layerName(k + 1) + " cell " + std::to_string(f);
        for (int s = 0; s < 6; ++s) c.faces[s] = RationalBiquadratic::fromCyclide(cell.face(s));
        g.items.push_back(std::move(c));
      }
      model.cellGroups.push_back(std::move(g));
    }
  if (contents.arcs) {
    const MeshTopology topo(vol.base.mesh);
    for (int k = 0; k <= vol.numLayers; ++k) {
      NamedGroup<NamedArc> g{layerName(k) + " arcs", {}};
      const std::vector<CircularArc> arcs = horizontalArcs(vol, topo, k);
      for (size_t e = 0; e < arcs.size(); ++e)
        g.items.push_back({layerName(k) + " edge " + std::to_string(e), arcs[e]});
      model.arcGroups.push_back(std::move(g));
    }
    for (int k = 0; k < vol.numLayers; ++k) {
      NamedGroup<NamedArc> g{layerName(k + 1) + " vertical arcs", {}};
      for (int v = 0; v < vol.numBaseVertices(); ++v) {
        const int a = vol.vertexIndex(k, v), b = vol.vertexIndex(k + 1, v);
        g.items.push_back({layerName(k + 1) + " vertex " + std::to_string(v),
                           CircularArc(vol.vertices[a], vol.vertices[b], vol.frames[a].col(2))});
      }
      model.arcGroups.push_back(std::move(g));
    }
  }
  return model;
}

namespace {
/// OpenCASCADE's messages to the dupin logger (debug level) instead of stdout.
class LogPrinter : public Message_Printer {
public:
  explicit LogPrinter(LogFn log) : log_(std::move(log)) {}

protected:
  void send(const TCollection_AsciiString& text, const Message_Gravity gravity) const override {
    logMessage(log_, LogLevel::Debug, // transfer statistics and notes, whatever their gravity
               std::string("OpenCASCADE: ") + text.ToCString());
  }

private:
  LogFn log_;
};

/// Installs a LogPrinter as the only printer of OpenCASCADE's default messenger while alive.
class ScopedMessenger {
public:
  explicit ScopedMessenger(const LogFn& log) : messenger_(Message::DefaultMessenger()) {
    saved_ = messenger_->Printers();
    messenger_->RemovePrinters(STANDARD_TYPE(Message_Printer));
    messenger_->ChangePrinters().Clear();
    messenger_->AddPrinter(new LogPrinter(log));
  }
  ~ScopedMessenger() {
    messenger_->ChangePrinters().Clear();
    for (Message_SequenceOfPrinters::Iterator it(saved_); it.More(); it.Next()) messenger_->AddPrinter(it.Value());
  }
  ScopedMessenger(const ScopedMessenger&) = delete;
  ScopedMessenger& operator=(const ScopedMessenger&) = delete;

private:
  Handle(Message_Messenger) messenger_;
  Message_SequenceOfPrinters saved_;
};

/// Degree 2 x 2 B-spline with one span and positive weights over knots [u0, u1] x [v0, v1]: the
/// parameters of a piece are those of the whole patch.
Handle(Geom_BSplineSurface) bsplineOf(const PositivePiece& piece) {
  const RationalBiquadratic& p = piece.patch;
  TColgp_Array2OfPnt poles(1, 3, 1, 3);
  TColStd_Array2OfReal weights(1, 3, 1, 3);
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector4d& c = p.h[i + 3 * j];
      poles(i + 1, j + 1) = toPnt(c.head<3>() / c[3]);
      weights(i + 1, j + 1) = c[3];
    }
  TColStd_Array1OfReal uKnots(1, 2), vKnots(1, 2);
  uKnots(1) = piece.u0;
  uKnots(2) = piece.u1;
  vKnots(1) = piece.v0;
  vKnots(2) = piece.v1;
  TColStd_Array1OfInteger mults(1, 2);
  mults(1) = 3;
  mults(2) = 3;
  return new Geom_BSplineSurface(poles, weights, uKnots, vKnots, mults, mults, 2, 2);
}

struct FaceStats {
  int faces = 0, split = 0, negated = 0;
  double minRatio = 1.0;
};

/// Counts the pieces of a patch into the statistics.
void countPieces(const RationalBiquadratic& patch, const std::vector<PositivePiece>& pieces, FaceStats* stats) {
  if (pieces.size() > 1) ++stats->split;
  if (pieces.size() == 1 && pieces[0].patch.h[0][3] * patch.h[0][3] < 0) ++stats->negated;
  for (const PositivePiece& piece : pieces) {
    double lo = piece.patch.h[0][3], hi = lo;
    for (const auto& c : piece.patch.h) {
      lo = std::min(lo, c[3]);
      hi = std::max(hi, c[3]);
    }
    stats->minRatio = std::min(stats->minRatio, lo / hi);
    ++stats->faces;
  }
}

/// One face per positive-weight piece.
std::vector<TopoDS_Face> facesOf(const std::vector<PositivePiece>& pieces, double tolerance) {
  std::vector<TopoDS_Face> out;
  for (const PositivePiece& piece : pieces) {
    BRepBuilderAPI_MakeFace make(bsplineOf(piece), tolerance);
    if (!make.IsDone()) throw ComputationError("OpenCASCADE could not make a face of a patch");
    out.push_back(make.Face());
  }
  return out;
}

/// The faces of one patch (several when it had to be split for positive weights).
std::vector<TopoDS_Face> facesOf(const RationalBiquadratic& patch, double tolerance, FaceStats* stats) {
  const std::vector<PositivePiece> pieces = positiveWeightPieces(patch);
  countPieces(patch, pieces, stats);
  return facesOf(pieces, tolerance);
}

TopoDS_Edge edgeOf(const CircularArc& arc) {
  if (arc.isStraight(1e-12)) {
    Handle(Geom_TrimmedCurve) seg = GC_MakeSegment(toPnt(arc.start()), toPnt(arc.end())).Value();
    return BRepBuilderAPI_MakeEdge(seg).Edge();
  }
  const Eigen::Vector3d c = arc.centre();
  const Eigen::Vector3d x = (arc.start() - c).normalized();
  const Eigen::Vector3d n = x.cross(arc.startTangent()).normalized(); // n x x = the start tangent
  Handle(Geom_Circle) circle = new Geom_Circle(gp_Ax2(toPnt(c), toDir(n), toDir(x)), arc.radius());
  Handle(Geom_TrimmedCurve) trimmed = new Geom_TrimmedCurve(circle, 0.0, arc.sweepAngle());
  return BRepBuilderAPI_MakeEdge(trimmed).Edge();
}

/// Degree 2 B-spline curve with one span over [0, 1] from three homogeneous control points.
Handle(Geom_BSplineCurve) bsplineCurveOf(const Eigen::Vector4d& a, const Eigen::Vector4d& b, const Eigen::Vector4d& c) {
  TColgp_Array1OfPnt poles(1, 3);
  TColStd_Array1OfReal weights(1, 3);
  const Eigen::Vector4d* h[3] = {&a, &b, &c};
  for (int i = 0; i < 3; ++i) {
    poles(i + 1) = toPnt(h[i]->head<3>() / (*h[i])[3]);
    weights(i + 1) = (*h[i])[3];
  }
  TColStd_Array1OfReal knots(1, 2);
  knots(1) = 0.0;
  knots(2) = 1.0;
  TColStd_Array1OfInteger mults(1, 2);
  mults(1) = 3;
  mults(2) = 3;
  return new Geom_BSplineCurve(poles, weights, knots, mults, 2);
}

/// The closed solid of a cell built with shared topology (no sewing): 8 vertices, 12 edges with
/// their exact rational quadratic curves and the parameter lines of the faces as pcurves, 6 faces.
/// Face f fixes cell coordinate r = f / 2 at f % 2; its parameters (p, q) are the other two cell
/// coordinates in order (CyclidicCell::face). Returns false (nothing built) when a face needs to be
/// split for positive weights; the caller then sews.
bool solidWithSharedEdges(const NamedCell& cell, const std::array<std::vector<PositivePiece>, 6>& pieces, double tol,
                          TopoDS_Solid* out) {
  for (const auto& p : pieces)
    if (p.size() != 1) return false;
  BRep_Builder b;
  std::array<TopoDS_Vertex, 8> vertices;
  std::array<bool, 8> haveVertex{};
  std::array<TopoDS_Edge, 12> edges;
  std::array<bool, 12> haveEdge{};
  // Cell vertex of coordinates x[0..2] in {0, 1}; edge along `axis` through the other two coordinates.
  auto vertexIndex = [](const int x[3]) { return x[0] + 2 * x[1] + 4 * x[2]; };
  auto edgeIndex = [](int axis, const int x[3]) {
    const int o1 = axis == 0 ? 1 : 0, o2 = axis == 2 ? 1 : 2;
    return 4 * axis + x[o1] + 2 * x[o2];
  };
  TopoDS_Shell shell;
  b.MakeShell(shell);
  // Faces whose natural normal (S_p x S_q) points to the same side for a cell with det(f_u, f_v, f_s) > 0:
  // outward for faces 1, 2, 5, inward for 0, 3, 4 (the sign of the permutation (p, q, r) times the side).
  const bool outward[6] = {false, true, true, false, false, true};
  for (int f = 0; f < 6; ++f) {
    const RationalBiquadratic& patch = pieces[f][0].patch;
    const int r = f / 2, rv = f % 2;
    const int p = r == 0 ? 1 : 0, q = r == 2 ? 1 : 2;
    TopoDS_Face face;
    b.MakeFace(face, bsplineOf(pieces[f][0]), tol);
    TopoDS_Wire wire;
    b.MakeWire(wire);
    // Boundary in counter-clockwise order of (p, q): q = 0 forward, p = 1 forward, q = 1 and p = 0 reversed.
    struct Side {
      int alongP, c;
      bool forward;
    } sides[4] = {{1, 0, true}, {0, 1, true}, {1, 1, false}, {0, 0, false}};
    for (const Side& side : sides) {
      const int axis = side.alongP ? p : q;
      int x0[3], x1[3];
      x0[r] = x1[r] = rv;
      if (side.alongP) {
        x0[q] = x1[q] = side.c;
        x0[p] = 0;
        x1[p] = 1;
      } else {
        x0[p] = x1[p] = side.c;
        x0[q] = 0;
        x1[q] = 1;
      }
      const int e = edgeIndex(axis, x0);
      if (!haveEdge[e]) {
        const int v0 = vertexIndex(x0), v1 = vertexIndex(x1);
        const Eigen::Vector4d *h0, *h1, *h2;
        if (side.alongP) {
          const int j = 2 * side.c;
          h0 = &patch.h[3 * j];
          h1 = &patch.h[1 + 3 * j];
          h2 = &patch.h[2 + 3 * j];
        } else {
          const int i = 2 * side.c;
          h0 = &patch.h[i];
          h1 = &patch.h[i + 3];
          h2 = &patch.h[i + 6];
        }
        for (const auto& [v, h] : {std::pair<int, const Eigen::Vector4d*>{v0, h0}, {v1, h2}})
          if (!haveVertex[v]) {
            b.MakeVertex(vertices[v], toPnt(h->head<3>() / (*h)[3]), tol);
            haveVertex[v] = true;
          }
        b.MakeEdge(edges[e], bsplineCurveOf(*h0, *h1, *h2), tol);
        b.Add(edges[e], vertices[v0].Oriented(TopAbs_FORWARD));
        b.Add(edges[e], vertices[v1].Oriented(TopAbs_REVERSED));
        haveEdge[e] = true;
      }
      Handle(Geom2d_Line) line = side.alongP ? new Geom2d_Line(gp_Pnt2d(0.0, side.c), gp_Dir2d(1.0, 0.0))
                                             : new Geom2d_Line(gp_Pnt2d(side.c, 0.0), gp_Dir2d(0.0, 1.0));
      b.UpdateEdge(edges[e], line, face, tol);
      b.Add(wire, edges[e].Oriented(side.forward ? TopAbs_FORWARD : TopAbs_REVERSED));
    }
    wire.Closed(true);
    b.Add(face, wire);
    b.Add(shell, outward[f] ? face : TopoDS::Face(face.Reversed()));
  }
  for (TopoDS_Edge& e : edges) {
    b.Range(e, 0.0, 1.0);
    b.SameRange(e, true);
    b.SameParameter(e, true);
  }
  shell.Closed(true);
  TopoDS_Solid solid;
  // Orientation from the sign of det(f_u, f_v, f_s), estimated by the differences of opposite face
  // centres (cheaper than BRepLib::OrientClosedSolid's point classification; the tests measure
  // the solids' volumes, which are negative for an inward-oriented solid).
  const Eigen::Vector3d du = cell.faces[1].point(0.5, 0.5) - cell.faces[0].point(0.5, 0.5);
  const Eigen::Vector3d dv = cell.faces[3].point(0.5, 0.5) - cell.faces[2].point(0.5, 0.5);
  const Eigen::Vector3d ds = cell.faces[5].point(0.5, 0.5) - cell.faces[4].point(0.5, 0.5);
  const double jacobianSign = du.cross(dv).dot(ds);
  if (!(std::abs(jacobianSign) > 1e-12 * du.norm() * dv.norm() * ds.norm())) {
    b.MakeSolid(solid);
    b.Add(solid, shell);
    BRepLib::OrientClosedSolid(solid); // degenerate estimate: let OpenCASCADE classify
  } else {
    b.MakeSolid(solid);
    b.Add(solid, jacobianSign > 0 ? shell : TopoDS::Shell(shell.Reversed()));
  }
  *out = solid;
  return true;
}

/// The closed solid of a cell, oriented outward: built with shared edges, or (when a face is split
/// into positive-weight pieces) its faces sewn into a shell.
TopoDS_Solid solidOf(const NamedCell& cell, double sewTolerance, bool check, FaceStats* stats) {
  std::array<std::vector<PositivePiece>, 6> pieces;
  for (int f = 0; f < 6; ++f) {
    pieces[f] = positiveWeightPieces(cell.faces[f]);
    countPieces(cell.faces[f], pieces[f], stats);
  }
  TopoDS_Solid shared;
  if (solidWithSharedEdges(cell, pieces, 0.1 * sewTolerance, &shared)) {
    if (check && !BRepCheck_Analyzer(shared).IsValid())
      throw ComputationError("cell " + cell.name + ": the solid is not valid (BRepCheck_Analyzer)");
    return shared;
  }
  BRepBuilderAPI_Sewing sewing(sewTolerance);
  for (const auto& p : pieces)
    for (const TopoDS_Face& f : facesOf(p, 0.1 * sewTolerance)) sewing.Add(f);
  sewing.Perform();
  const TopoDS_Shape sewed = sewing.SewedShape();
  TopoDS_Shell shell;
  int numShells = 0;
  for (TopExp_Explorer ex(sewed, TopAbs_SHELL); ex.More(); ex.Next()) {
    shell = TopoDS::Shell(ex.Current());
    ++numShells;
  }
  if (numShells != 1 || sewing.NbFreeEdges() > 0)
    throw ComputationError("cell " + cell.name + ": its faces do not sew into one closed shell (" +
                           std::to_string(sewing.NbFreeEdges()) + " free edges)");
  BRepBuilderAPI_MakeSolid makeSolid(shell);
  if (!makeSolid.IsDone()) throw ComputationError("cell " + cell.name + ": OpenCASCADE could not make a solid");
  TopoDS_Solid solid = makeSolid.Solid();
  BRepLib::OrientClosedSolid(solid);
  if (check && !BRepCheck_Analyzer(solid).IsValid())
    throw ComputationError("cell " + cell.name + ": the solid is not valid (BRepCheck_Analyzer)");
  return solid;
}

const char* stepUnit(const std::string& units) {
  if (units == "cm") return "CM";
  if (units == "mm") return "MM";
  if (units == "km") return "KM";
  if (units == "ft") return "FT";
  if (units == "in") return "INCH";
  return "M";
}
} // namespace

StepExportSummary writeStep(const std::string& path, const StepModel& model, const StepExportOptions& options,
                            const LogFn& log) {
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  static std::mutex occtMutex; // OpenCASCADE's messenger and Interface_Static are global
  std::lock_guard<std::mutex> lock(occtMutex);
  ScopedMessenger messenger(log);
  StepExportSummary summary;
  const double tol = std::max(model.diagonal, 1e-300) * options.sewingTolerance;
  FaceStats stats;

  Handle(TDocStd_Document) doc;
  XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
  // The application keeps the document (and its label tree holds handles in cycles) until it is
  // closed: close it on every way out, errors included, or its shapes leak.
  struct CloseDocument {
    Handle(TDocStd_Document) doc;
    ~CloseDocument() {
      try {
        XCAFApp_Application::GetApplication()->Close(doc);
      } catch (...) {
      }
    }
  } closeDocument{doc};
  Handle(XCAFDoc_ShapeTool) shapes = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  // One assembly per group; one named part per element.
  auto addGroup = [&](const std::string& name, const std::vector<std::pair<std::string, TopoDS_Shape>>& parts) {
    const TDF_Label group = shapes->NewShape();
    TDataStd_Name::Set(group, name.c_str());
    for (const auto& [partName, shape] : parts) {
      const TDF_Label part = shapes->AddShape(shape, false);
      TDataStd_Name::Set(part, partName.c_str());
      shapes->AddComponent(group, part, TopLoc_Location());
    }
  };
  try {
    for (const auto& g : model.patchGroups) {
      std::vector<std::pair<std::string, TopoDS_Shape>> parts;
      for (const NamedPatch& p : g.items) {
        const std::vector<TopoDS_Face> faces = facesOf(p.patch, 0.1 * tol, &stats);
        if (faces.size() == 1) {
          parts.emplace_back(p.name, faces[0]);
        } else { // the pieces of a split patch, sewn into one open shell
          BRepBuilderAPI_Sewing sewing(tol);
          for (const auto& f : faces) sewing.Add(f);
          sewing.Perform();
          parts.emplace_back(p.name, sewing.SewedShape());
        }
        ++summary.numPatches;
      }
      addGroup(g.name, parts);
      logMessage(log, LogLevel::Info,
                 "step: " + g.name + ": " + std::to_string(g.items.size()) + " patches (" +
                     std::to_string(static_cast<int>(elapsed() * 1000)) + " ms)");
    }
    summary.numPatchFaces = stats.faces;
    summary.numSplitPatches = stats.split;
    summary.numNegatedPatches = stats.negated;
    FaceStats cellStats;
    for (const auto& g : model.cellGroups) {
      // The solids are independent: built (and checked) by `threads` workers, cell c by worker
      // c % threads, each with its own statistics; the document is filled in order afterwards.
      const int n = static_cast<int>(g.items.size());
      const int threads = std::max(1, std::min(options.threads, n));
      std::vector<TopoDS_Shape> solids(n);
      std::vector<FaceStats> workerStats(threads);
      std::vector<std::exception_ptr> errors(threads);
      auto work = [&](int t) {
        try {
          for (int c = t; c < n; c += threads)
            solids[c] = solidOf(g.items[c], tol, options.checkSolids, &workerStats[t]);
        } catch (...) {
          errors[t] = std::current_exception();
        }
      };
      std::vector<std::thread> pool;
      for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
      work(0);
      for (auto& th : pool) th.join();
      for (const auto& e : errors)
        if (e) std::rethrow_exception(e);
      for (const FaceStats& w : workerStats) {
        cellStats.faces += w.faces;
        cellStats.split += w.split;
        cellStats.negated += w.negated;
        cellStats.minRatio = std::min(cellStats.minRatio, w.minRatio);
      }
      std::vector<std::pair<std::string, TopoDS_Shape>> parts;
      for (int c = 0; c < n; ++c) parts.emplace_back(g.items[c].name, solids[c]);
      summary.numCells += n;
      addGroup(g.name, parts);
      logMessage(log, LogLevel::Info,
                 "step: " + g.name + ": " + std::to_string(g.items.size()) + " solids (" +
                     std::to_string(static_cast<int>(elapsed() * 1000)) + " ms)");
    }
    summary.numCellFaces = cellStats.faces;
    summary.numSplitPatches += cellStats.split;
    summary.numNegatedPatches += cellStats.negated;
    summary.minWeightRatio = std::min(stats.minRatio, cellStats.minRatio);
    for (const auto& g : model.arcGroups) {
      std::vector<std::pair<std::string, TopoDS_Shape>> parts;
      for (const NamedArc& a : g.items) {
        parts.emplace_back(a.name, edgeOf(a.arc));
        ++summary.numArcs;
        summary.numStraightArcs += a.arc.isStraight(1e-12);
      }
      addGroup(g.name, parts);
    }
    shapes->UpdateAssemblies();
  } catch (const Standard_Failure& e) {
    throw ComputationError(std::string("OpenCASCADE failed building the STEP model: ") + e.GetMessageString());
  }

  STEPCAFControl_Writer writer; // initializes the STEP statics: set them after
  Interface_Static::SetCVal("write.step.unit", stepUnit(options.units));
  // Coordinates are written as they are, tagged with the model's unit. OpenCASCADE 7.6 does that
  // when the document has no length unit and the session unit is its default (mm); any other
  // combination scales the coordinates (checked: a document or session unit of m multiplies them by
  // 1000 in a file tagged m). The session unit is global: reset it here.
  Interface_Static::SetCVal("xstep.cascade.unit", "MM");
  Interface_Static::SetCVal("write.step.product.name", options.productName.c_str());
  writer.SetNameMode(true);
  writer.SetColorMode(false);
  writer.SetLayerMode(false);
  if (!writer.Transfer(doc, STEPControl_AsIs))
    throw ComputationError("OpenCASCADE could not transfer the model to STEP");
  logMessage(log, LogLevel::Info,
             "step: transferred (" + std::to_string(static_cast<int>(elapsed() * 1000)) + " ms), writing " + path);
  // A fixed header: the same model gives the same bytes (docs/determinism.md), not a time stamp.
  APIHeaderSection_MakeHeader header(writer.ChangeWriter().Model());
  header.SetName(new TCollection_HAsciiString(options.productName.c_str()));
  header.SetTimeStamp(new TCollection_HAsciiString("1970-01-01T00:00:00"));
  header.SetAuthorValue(1, new TCollection_HAsciiString(""));
  header.SetOrganizationValue(1, new TCollection_HAsciiString(""));
  header.SetOriginatingSystem(new TCollection_HAsciiString("dupin"));
  header.SetAuthorisation(new TCollection_HAsciiString(""));
  const std::string tmp = temporaryPathFor(path);
  if (writer.Write(tmp.c_str()) != IFSelect_RetDone) {
    std::remove(tmp.c_str());
    throw OutputError(path, "OpenCASCADE could not write the STEP file");
  }
  commitTemporary(tmp, path);
  return summary;
}

} // namespace dupin
