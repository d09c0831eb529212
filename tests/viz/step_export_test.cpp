// STEP export (viz/step_export.h) read back with OpenCASCADE's own STEP reader (XDE, with names):
// every surface against dupin's CyclidePatch evaluation, every solid's volume against a quadrature
// of the cell's Jacobian done here, every arc's radius against the closed form from its data; the
// positive-weight splitting against a direct Bernstein evaluation and on every bundled design.
#include "viz/step_export.h"

#include "common/error.h"
#include "mesh/circular_nets.h"
#include "mesh/mesh_topology.h"
#include "volume/design.h"

#include <BRepCheck_Analyzer.hxx>
#include <BRepGProp.hxx>
#include <BRep_Tool.hxx>
#include <GProp_GProps.hxx>
#include <Geom_BSplineSurface.hxx>
#include <Geom_Circle.hxx>
#include <Geom_Line.hxx>
#include <Geom_Surface.hxx>
#include <Geom_TrimmedCurve.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Interface_Static.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <TDF_ChildIterator.hxx>
#include <TDF_LabelSequence.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp.hxx>
#include <TopExp_Explorer.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Edge.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>
#include <TopoDS_Vertex.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <random>
#include <string>

#include <unistd.h>

using namespace dupin;
using Eigen::Vector3d;

namespace {
std::string tempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("dupin_step_" + std::to_string(getpid()) + "_" + name)).string();
}

/// A small 3D structure of generic cyclidic cells: a Möbius image of a dome, two constant layers.
VolumeStructure smallVolume() {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Dome;
  spec.m = 2;
  spec.n = 3;
  spec.inversion = SphereInversion{Vector3d(13.0, -21.0, 17.0), 25.0};
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), CasOptions{});
  return buildVolumeStructure(cas, constantOffsetLayers(cas, {0.3, 0.2}), true);
}

double diagonal(const std::vector<Vector3d>& pts) {
  Vector3d lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

/// Gauss-Legendre nodes and weights on [0, 1] (Newton on P_n), independent of dupin's tables.
void gaussLegendre(int n, std::vector<double>* x, std::vector<double>* w) {
  x->assign(n, 0.0);
  w->assign(n, 0.0);
  for (int i = 0; i < n; ++i) {
    double t = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 0.0;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1.0, p1 = t;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2 * k - 1) * t * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (t * p1 - p0) / (t * t - 1);
      const double dt = p1 / dp;
      t -= dt;
      if (std::abs(dt) < 1e-16) break;
    }
    (*x)[i] = 0.5 * (t + 1);
    (*w)[i] = 1.0 / ((1 - t * t) * dp * dp);
  }
}

/// Volume of a cell: Gauss-Legendre quadrature of det(f_u, f_v, f_s) with n^3 points.
double cellVolume(const CyclidicCell& cell, int n) {
  std::vector<double> x, w;
  gaussLegendre(n, &x, &w);
  double vol = 0.0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      for (int c = 0; c < n; ++c) {
        Vector3d p, fu, fv, fs;
        cell.evaluate(x[a], x[b], x[c], &p, &fu, &fv, &fs);
        vol += w[a] * w[b] * w[c] * fu.cross(fv).dot(fs);
      }
  return std::abs(vol);
}

/// The parts of a STEP file read by OpenCASCADE's XDE reader: part name -> shape, and the groups.
struct ReadBack {
  std::map<std::string, TopoDS_Shape> parts;
  std::map<std::string, std::vector<std::string>> groups; // assembly name -> component names
};

std::string nameOf(const TDF_Label& label) {
  Handle(TDataStd_Name) name;
  if (!label.FindAttribute(TDataStd_Name::GetID(), name)) return "";
  return TCollection_AsciiString(name->Get()).ToCString();
}

ReadBack readStep(const std::string& path) {
  Interface_Static::SetCVal("xstep.cascade.unit", "M");
  STEPCAFControl_Reader reader;
  reader.SetNameMode(true);
  EXPECT_EQ(reader.ReadFile(path.c_str()), IFSelect_RetDone);
  Handle(TDocStd_Document) doc;
  XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
  XCAFDoc_DocumentTool::SetLengthUnit(doc, 1.0); // metres, the file's unit: no scaling
  EXPECT_TRUE(reader.Transfer(doc));
  Handle(XCAFDoc_ShapeTool) tool = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  TDF_LabelSequence roots;
  tool->GetFreeShapes(roots);
  ReadBack out;
  for (int i = 1; i <= roots.Length(); ++i) {
    const TDF_Label group = roots.Value(i);
    TDF_LabelSequence comps;
    XCAFDoc_ShapeTool::GetComponents(group, comps);
    std::vector<std::string>& names = out.groups[nameOf(group)];
    for (int c = 1; c <= comps.Length(); ++c) {
      TDF_Label ref;
      XCAFDoc_ShapeTool::GetReferredShape(comps.Value(c), ref);
      const std::string name = nameOf(ref);
      names.push_back(name);
      EXPECT_EQ(out.parts.count(name), 0u) << "two parts named " << name;
      out.parts[name] = XCAFDoc_ShapeTool::GetShape(ref);
    }
  }
  XCAFApp_Application::GetApplication()->Close(doc);
  return out;
}

/// Largest |S(u, v) - patch(u, v)| over `n` random parameters of every face of `shape`, each face
/// sampled in its own parameter rectangle (the exporter keeps the patch's parameters). Also sums
/// the faces' parameter areas into *area.
double faceDeviation(const TopoDS_Shape& shape, const CyclidePatch& patch, int n, std::mt19937& rng, double* area) {
  double worst = 0.0;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
    Handle(Geom_Surface) s = BRep_Tool::Surface(TopoDS::Face(ex.Current()));
    Handle(Geom_BSplineSurface) b = Handle(Geom_BSplineSurface)::DownCast(s);
    EXPECT_FALSE(b.IsNull()) << "not a B-spline surface";
    if (b.IsNull()) return 1e300;
    EXPECT_EQ(b->UDegree(), 2);
    EXPECT_EQ(b->VDegree(), 2);
    EXPECT_EQ(b->NbUKnots(), 2);
    EXPECT_EQ(b->NbVKnots(), 2);
    for (int i = 1; i <= 3; ++i)
      for (int j = 1; j <= 3; ++j) EXPECT_GT(b->Weight(i, j), 0.0);
    double u0, u1, v0, v1;
    b->Bounds(u0, u1, v0, v1);
    *area += (u1 - u0) * (v1 - v0);
    for (int k = 0; k < n; ++k) {
      const double u = u0 + (u1 - u0) * unit(rng), v = v0 + (v1 - v0) * unit(rng);
      const gp_Pnt q = b->Value(u, v);
      worst = std::max(worst, (Vector3d(q.X(), q.Y(), q.Z()) - patch.point(u, v)).norm());
    }
  }
  return worst;
}

/// Radius of the arc from v with unit tangent t to w: |w - v| / (2 sin angle(t, w - v)).
double arcRadius(const Vector3d& v, const Vector3d& w, const Vector3d& t) {
  const Vector3d c = w - v;
  const double sinAlpha = t.normalized().cross(c.normalized()).norm();
  return c.norm() / (2 * sinAlpha);
}

/// Evaluates a rational biquadratic directly from its homogeneous control points.
Vector3d bernsteinPoint(const RationalBiquadratic& r, double u, double v) {
  const double bu[3] = {(1 - u) * (1 - u), 2 * u * (1 - u), u * u};
  const double bv[3] = {(1 - v) * (1 - v), 2 * v * (1 - v), v * v};
  Eigen::Vector4d s = Eigen::Vector4d::Zero();
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) s += bu[i] * bv[j] * r.h[i + 3 * j];
  return s.head<3>() / s[3];
}

/// Tensor product of a circular arc of 240° (weights 1, cos 120° = -0.5, 1) in u with a quarter
/// circle in v: a torus-like patch whose middle weights are negative.
RationalBiquadratic longArcPatch() {
  // u: unit circle arc from angle -120° to 120°, control points P0, P1 (tangent intersection), P2.
  const double a = 2 * M_PI / 3;
  const Vector3d p0(std::cos(-a), std::sin(-a), 0), p2(std::cos(a), std::sin(a), 0);
  const Vector3d p1 = Vector3d(1.0 / std::cos(a), 0, 0); // tangent lines meet at 1 / cos(120°) = -2
  const double wu[3] = {1, std::cos(a), 1};
  const double wv[3] = {1, std::cos(M_PI / 4), 1};
  const Vector3d pu[3] = {p0, p1, p2};
  // v: the u-arc scaled about the z axis by radius R + r cos(phi), lifted by r sin(phi): a torus.
  const double R = 3.0, r = 1.0;
  const Vector3d qv[3] = {Vector3d(R + r, 0, 0), Vector3d(R + r, 0, r), Vector3d(R, 0, r)}; // (radius, -, height)
  RationalBiquadratic out;
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) {
      // A rational tensor product of a circle in the xy plane (radius qv.x) and height qv.z.
      const Vector3d x(pu[i].x() * qv[j].x(), pu[i].y() * qv[j].x(), qv[j].z());
      const double w = wu[i] * wv[j];
      out.h[i + 3 * j] << w * x, w;
    }
  return out;
}
} // namespace

TEST(StepExport, PositivePiecesOfMixedSignPatchesAreTheSameSurface) {
  const RationalBiquadratic patch = longArcPatch();
  ASSERT_LT(patch.weight(1, 0), 0.0);
  const std::vector<PositivePiece> pieces = positiveWeightPieces(patch);
  EXPECT_GT(pieces.size(), 1u);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double area = 0.0;
  for (const PositivePiece& piece : pieces) {
    for (const auto& c : piece.patch.h) EXPECT_GT(c[3], 0.0);
    area += (piece.u1 - piece.u0) * (piece.v1 - piece.v0);
    for (int k = 0; k < 50; ++k) {
      const double s = unit(rng), t = unit(rng);
      const double u = piece.u0 + s * (piece.u1 - piece.u0), v = piece.v0 + t * (piece.v1 - piece.v0);
      EXPECT_LT((bernsteinPoint(piece.patch, s, t) - bernsteinPoint(patch, u, v)).norm(), 1e-13);
      // And the point is on the torus of radii 3 and 1 (independent of any Bézier form).
      const Vector3d p = bernsteinPoint(piece.patch, s, t);
      const double rho = std::hypot(p.x(), p.y());
      EXPECT_NEAR(std::hypot(rho - 3.0, p.z()), 1.0, 1e-13);
    }
  }
  EXPECT_NEAR(area, 1.0, 1e-15);
  // All weights negative: negated, not split.
  RationalBiquadratic negative;
  for (int c = 0; c < 9; ++c) negative.h[c] = -pieces[0].patch.h[c];
  const std::vector<PositivePiece> one = positiveWeightPieces(negative);
  ASSERT_EQ(one.size(), 1u);
  for (int c = 0; c < 9; ++c) EXPECT_GT(one[0].patch.h[c][3], 0.0);
  // A denominator that vanishes inside (corner weights of both signs) is refused.
  RationalBiquadratic pole = patch;
  for (int c : {2, 5, 8}) pole.h[c] = -pole.h[c];
  EXPECT_THROW(positiveWeightPieces(pole, 1e-3, 8), ComputationError);
}

TEST(StepExport, EveryPatchOfTheBundledGeneratedDesignHasAPositiveRepresentation) {
  // data/designs/default.json (the demo); hypar.json and sheet.json have mesh bases and are
  // checked through dupin shell + dupin export in tests/cli/test_step.py.
  const Design design = readDesign(std::string(DUPIN_DATA_DIR) + "/designs/default.json");
  ASSERT_TRUE(design.generate.has_value());
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(*design.generate), CasOptions{});
  const VolumeStructure vol = buildVolumeStructure(cas, constantOffsetLayers(cas, {0.3, 0.2, 0.08}), true);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double diag = diagonal(vol.vertices);
  int checked = 0;
  for (const CyclidicCell& cell : vol.cells)
    for (int f = 0; f < 6; ++f) {
      const CyclidePatch patch = cell.face(f);
      const RationalBiquadratic r = RationalBiquadratic::fromCyclide(patch);
      for (const PositivePiece& piece : positiveWeightPieces(r)) {
        for (const auto& c : piece.patch.h) ASSERT_GT(c[3], 0.0);
        const double s = unit(rng), t = unit(rng);
        const double u = piece.u0 + s * (piece.u1 - piece.u0), v = piece.v0 + t * (piece.v1 - piece.v0);
        ASSERT_LT((bernsteinPoint(piece.patch, s, t) - patch.point(u, v)).norm(), 1e-12 * diag);
      }
      ++checked;
    }
  EXPECT_EQ(checked, 6 * 3 * 24 * 36);
}

TEST(StepExport, ReadBackByOpenCascadeMatchesPatchesCellsAndArcs) {
  const VolumeStructure vol = smallVolume();
  const double diag = diagonal(vol.vertices);
  const std::string path = tempPath("volume.step");
  StepModel model = stepModelFromVolume(vol, StepContents{});
  // One more group: the long-arc patch, which must be split.
  model.patchGroups.push_back({"extra", {{"long arc", longArcPatch()}}});
  const StepExportSummary summary = writeStep(path, model);
  EXPECT_GE(summary.numSplitPatches, 1);
  const ReadBack back = readStep(path);
  std::filesystem::remove(path);
  const int nf = vol.numBaseFaces(), nv = vol.numBaseVertices();
  std::mt19937 rng(3);

  // Patches of every vertex layer.
  for (int k = 0; k <= vol.numLayers; ++k) {
    const std::string group = "layer " + std::to_string(k) + " patches";
    ASSERT_EQ(back.groups.count(group), 1u) << group;
    EXPECT_EQ(static_cast<int>(back.groups.at(group).size()), nf);
    for (int f = 0; f < nf; ++f) {
      const std::string name = "layer " + std::to_string(k) + " face " + std::to_string(f);
      ASSERT_EQ(back.parts.count(name), 1u) << name;
      const CyclidePatch patch = k == 0 ? vol.cells[f].face(4) : vol.cells[(k - 1) * nf + f].face(5);
      double area = 0.0;
      EXPECT_LT(faceDeviation(back.parts.at(name), patch, 20, rng, &area), 1e-9 * diag) << name;
      EXPECT_NEAR(area, 1.0, 1e-14) << name;
    }
  }
  // The split long-arc patch is still the torus.
  {
    ASSERT_EQ(back.parts.count("long arc"), 1u);
    int faces = 0;
    for (TopExp_Explorer ex(back.parts.at("long arc"), TopAbs_FACE); ex.More(); ex.Next(), ++faces) {
      Handle(Geom_Surface) s = BRep_Tool::Surface(TopoDS::Face(ex.Current()));
      double u0, u1, v0, v1;
      s->Bounds(u0, u1, v0, v1);
      const gp_Pnt p = s->Value(0.5 * (u0 + u1), 0.3 * v0 + 0.7 * v1);
      EXPECT_NEAR(std::hypot(std::hypot(p.X(), p.Y()) - 3.0, p.Z()), 1.0, 1e-12);
      const gp_Pnt q = s->Value(0.5 * (u0 + u1), 0.3 * v0 + 0.7 * v1);
      const Vector3d want = bernsteinPoint(longArcPatch(), 0.5 * (u0 + u1), 0.3 * v0 + 0.7 * v1);
      EXPECT_LT((Vector3d(q.X(), q.Y(), q.Z()) - want).norm(), 1e-12);
    }
    EXPECT_GT(faces, 1);
  }

  // Cells: closed valid solids with the cells' faces and volumes.
  for (int l = 0; l < vol.numLayers; ++l) {
    const std::string group = "layer " + std::to_string(l + 1) + " cells";
    ASSERT_EQ(back.groups.count(group), 1u) << group;
    for (int f = 0; f < nf; ++f) {
      const std::string name = "layer " + std::to_string(l + 1) + " cell " + std::to_string(f);
      const CyclidicCell& cell = vol.cells[l * nf + f];
      const TopoDS_Shape& shape = back.parts.at(name);
      int solids = 0;
      for (TopExp_Explorer ex(shape, TopAbs_SOLID); ex.More(); ex.Next()) ++solids;
      ASSERT_EQ(solids, 1) << name;
      EXPECT_TRUE(BRepCheck_Analyzer(shape).IsValid()) << name;
      // Every face of the solid lies on one of the cell's six patches, at the same parameters.
      for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
        Handle(Geom_Surface) s = BRep_Tool::Surface(TopoDS::Face(ex.Current()));
        double best = 1e300;
        for (int side = 0; side < 6; ++side) {
          const CyclidePatch patch = cell.face(side);
          double dev = 0.0;
          for (double u : {0.2, 0.5, 0.9})
            for (double v : {0.1, 0.6}) {
              const gp_Pnt q = s->Value(u, v);
              dev = std::max(dev, (Vector3d(q.X(), q.Y(), q.Z()) - patch.point(u, v)).norm());
            }
          best = std::min(best, dev);
        }
        EXPECT_LT(best, 1e-9 * diag) << name;
      }
      GProp_GProps props;
      BRepGProp::VolumeProperties(shape, props, 1e-12, Standard_True);
      const double exact = cellVolume(cell, 24);
      EXPECT_NEAR(exact, cellVolume(cell, 32), 1e-13 * exact); // the reference has converged
      EXPECT_NEAR(props.Mass(), exact, 1e-8 * exact) << name;
    }
  }

  // Arcs: circles of the exact radius (lines when straight) between the right vertices.
  const MeshTopology topo(vol.base.mesh);
  for (int k = 0; k <= vol.numLayers; ++k)
    for (int e = 0; e < topo.numEdges(); ++e) {
      const std::string name = "layer " + std::to_string(k) + " edge " + std::to_string(e);
      ASSERT_EQ(back.parts.count(name), 1u) << name;
      TopExp_Explorer ex(back.parts.at(name), TopAbs_EDGE);
      ASSERT_TRUE(ex.More());
      const TopoDS_Edge edge = TopoDS::Edge(ex.Current());
      double t0, t1;
      Handle(Geom_Curve) c = BRep_Tool::Curve(edge, t0, t1);
      while (c->IsKind(STANDARD_TYPE(Geom_TrimmedCurve))) c = Handle(Geom_TrimmedCurve)::DownCast(c)->BasisCurve();
      Handle(Geom_Circle) circle = Handle(Geom_Circle)::DownCast(c);
      ASSERT_FALSE(circle.IsNull()) << name;
      const int h = 2 * e;
      const Vector3d a = vol.vertices[vol.vertexIndex(k, topo.origin(h))];
      const Vector3d b = vol.vertices[vol.vertexIndex(k, topo.target(h))];
      // The tangent at a: the CAS edge's stored tangent for layer 0; the arc's own end points for all.
      const gp_Pnt p0 = BRep_Tool::Pnt(TopExp::FirstVertex(edge, true));
      const gp_Pnt p1 = BRep_Tool::Pnt(TopExp::LastVertex(edge, true));
      EXPECT_LT((Vector3d(p0.X(), p0.Y(), p0.Z()) - a).norm(), 1e-12 * diag) << name;
      EXPECT_LT((Vector3d(p1.X(), p1.Y(), p1.Z()) - b).norm(), 1e-12 * diag) << name;
      if (k == 0) {
        const CasEdge& ce = vol.base.edges[e];
        const Vector3d t = ce.v == topo.origin(h) ? ce.avw : ce.awv;
        EXPECT_NEAR(circle->Radius(), arcRadius(a, b, t), 1e-12 * arcRadius(a, b, t)) << name;
      }
      // The circle passes through both ends and its centre is equidistant (radius exact).
      const gp_Pnt centre = circle->Location();
      const Vector3d cc(centre.X(), centre.Y(), centre.Z());
      EXPECT_NEAR((a - cc).norm(), circle->Radius(), 1e-12 * diag) << name;
      EXPECT_NEAR((b - cc).norm(), circle->Radius(), 1e-12 * diag) << name;
    }
  // Vertical arcs: one per base vertex and cell layer.
  for (int l = 0; l < vol.numLayers; ++l)
    for (int v = 0; v < nv; ++v) {
      const std::string name = "layer " + std::to_string(l + 1) + " vertex " + std::to_string(v);
      ASSERT_EQ(back.parts.count(name), 1u) << name;
      TopExp_Explorer ex(back.parts.at(name), TopAbs_EDGE);
      ASSERT_TRUE(ex.More());
      double t0, t1;
      Handle(Geom_Curve) c = BRep_Tool::Curve(TopoDS::Edge(ex.Current()), t0, t1);
      const gp_Pnt a = c->Value(t0), b = c->Value(t1);
      const Vector3d pa = vol.vertices[vol.vertexIndex(l, v)], pb = vol.vertices[vol.vertexIndex(l + 1, v)];
      EXPECT_LT((Vector3d(a.X(), a.Y(), a.Z()) - pa).norm(), 1e-12 * diag) << name;
      EXPECT_LT((Vector3d(b.X(), b.Y(), b.Z()) - pb).norm(), 1e-12 * diag) << name;
    }
}

TEST(StepExport, AnUnwritablePathIsAnOutputErrorAndLeavesNoFile) {
  const VolumeStructure vol = smallVolume();
  const std::string dir = tempPath("no_such_dir");
  EXPECT_THROW(writeStep(dir + "/x.step", stepModelFromVolume(vol, StepContents{})), OutputError);
  EXPECT_FALSE(std::filesystem::exists(dir));
}
