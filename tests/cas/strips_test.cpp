// The developable strip model (cas/strips.h) measured with this file's own geometry: cone normals
// from apex / axis / half-angle (or cylinder / plane data) against CyclidePatch::normal along the
// edges, the clipped pieces evaluated from their control points by this file's own Bernstein sums,
// G1 of consecutive cones along the node rulings, seams fitted by this file's own plane and conic
// (least squares through SVD), and the developments' lengths against 3D lengths computed here.
#include "cas/strips.h"
#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "support/nets.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include <cmath>

using namespace dupin;
using Eigen::Vector3d;

namespace {

/// Unit normal of the surface described by `cone` at x, from its defining data only.
Vector3d coneNormal(const TangentCone& c, const Vector3d& x) {
  if (c.type == ConeType::Plane) return c.axis.normalized();
  if (c.type == ConeType::Cylinder) {
    const Vector3d d = x - c.point;
    return (d - d.dot(c.axis) * c.axis).normalized();
  }
  // Rotate the ruling direction by 90° towards the outside in the plane of axis and ruling.
  const Vector3d ruling = (x - c.apex).normalized();
  const Vector3d side = c.axis.cross(ruling).normalized(); // tangent of the parallel circle
  return ruling.cross(side).normalized();
}

/// Distance of x from the surface (for a cone: from the nappe the axis points into).
double offSurface(const TangentCone& c, const Vector3d& x) {
  if (c.type == ConeType::Plane) return std::abs((x - c.point).dot(c.axis));
  if (c.type == ConeType::Cylinder) {
    const Vector3d d = x - c.point;
    return std::abs((d - d.dot(c.axis) * c.axis).norm() - c.radius);
  }
  // Axial and radial coordinates from the apex; the ruling is radial = axial · tan(halfAngle).
  const Vector3d w = x - c.apex;
  const double h = w.dot(c.axis), r = (w - h * c.axis).norm();
  return std::abs(r * std::cos(c.halfAngle) - h * std::sin(c.halfAngle));
}

/// Point of a rational biquadratic patch from its homogeneous control points.
Vector3d bezier(const NamedBezierPatch& p, double u, double v) {
  auto b = [](int i, double t) { return i == 0 ? (1 - t) * (1 - t) : i == 1 ? 2 * t * (1 - t) : t * t; };
  Eigen::Vector4d h = Eigen::Vector4d::Zero();
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) h += b(i, u) * b(j, v) * p.homogeneous[i + 3 * j];
  return h.head<3>() / h.w();
}

double diagonalOf(const PolygonMesh& mesh) {
  Vector3d lo = mesh.vertices[0], hi = lo;
  for (const auto& p : mesh.vertices) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return (hi - lo).norm();
}

/// Largest distance of the points from their least-squares plane, and of their plane coordinates
/// from the least-squares conic (first-order geometric distance |Q| / |grad Q|).
std::pair<double, double> planeAndConicResidual(const std::vector<Vector3d>& pts) {
  Vector3d c = Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= double(pts.size());
  Eigen::MatrixXd a(pts.size(), 3);
  for (size_t k = 0; k < pts.size(); ++k) a.row(k) = (pts[k] - c).transpose();
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinV);
  const Vector3d n = svd.matrixV().col(2), x = svd.matrixV().col(0), y = svd.matrixV().col(1);
  double plane = 0.0, scale = 0.0;
  for (const auto& p : pts) plane = std::max(plane, std::abs((p - c).dot(n))), scale = std::max(scale, (p - c).norm());
  Eigen::MatrixXd q(pts.size(), 6);
  for (size_t k = 0; k < pts.size(); ++k) {
    const double u = (pts[k] - c).dot(x) / scale, v = (pts[k] - c).dot(y) / scale;
    q.row(k) << u * u, u * v, v * v, u, v, 1;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> csvd(q, Eigen::ComputeFullV);
  const Eigen::VectorXd k = csvd.matrixV().col(5);
  double conic = 0.0;
  for (size_t i = 0; i < pts.size(); ++i) {
    const double u = q(i, 3), v = q(i, 4);
    const double val = k(0) * u * u + k(1) * u * v + k(2) * v * v + k(3) * u + k(4) * v + k(5);
    const double g = std::hypot(2 * k(0) * u + k(1) * v + k(3), k(1) * u + 2 * k(2) * v + k(4));
    conic = std::max(conic, std::abs(val) / g * scale);
  }
  return {plane, conic};
}

std::vector<CyclidicCas> structures() {
  std::vector<CyclidicCas> out;
  for (const CircularNetSpec& spec : test::oracleSpecs())
    out.push_back(buildCyclidicCas(generateCircularNet(spec), {}));
  // A parallel just above the equator of a sphere: a tangent cone of half-angle 1e-7 rad whose apex
  // lies 1e7 radii away (the measures and the development must not lose digits to it).
  CircularNetSpec nearCylinder;
  nearCylinder.kind = CircularNetKind::Sphere;
  nearCylinder.m = 3;
  nearCylinder.n = 4;
  nearCylinder.sphere.polar = {0.5, M_PI / 2 - 1e-7};
  out.push_back(buildCyclidicCas(generateCircularNet(nearCylinder), {}));
  return out;
}
} // namespace

class StripsOnNets : public ::testing::TestWithParam<StripFamily> {};

TEST_P(StripsOnNets, ConesTangentG1SeamsPlanarConicsDevelopmentsIsometric) {
  int cones = 0, cylinders = 0, planes = 0;
  for (const CyclidicCas& cas : structures()) {
    StripOptions options;
    options.family = GetParam();
    const StripModel model = buildStripModel(cas, options);
    const double diag = diagonalOf(cas.mesh);
    const MeshTopology topo(cas.mesh);
    // Every edge of one family in exactly one strip, every face one seam.
    std::vector<int> seen(topo.numEdges(), 0);
    for (const StripEdge& e : model.edges) ++seen[e.edge];
    int count = 0;
    for (int s : seen) {
      EXPECT_LE(s, 1);
      count += s;
    }
    EXPECT_GT(count, 0);
    EXPECT_EQ(model.seams.size(), cas.mesh.faces.size());
    for (const StripEdge& e : model.edges) {
      cones += e.cone.type == ConeType::Cone, cylinders += e.cone.type == ConeType::Cylinder;
      planes += e.cone.type == ConeType::Plane;
    }

    // Tangency: the patch normal along the edge (found by the edge's corners in the face) equals
    // the cone's; the piece lies on the cone.
    for (const StripPiece& piece : model.pieces) {
      const StripEdge& e = model.edges[piece.stripEdge];
      const auto& face = cas.mesh.faces[piece.face];
      const CyclidePatch& patch = cas.patches[piece.face];
      const Eigen::Vector2d corner[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
      int a = -1, b = -1;
      for (int k = 0; k < 4; ++k) {
        if (face[k] == e.from) a = k;
        if (face[k] == e.to) b = k;
      }
      ASSERT_GE(a, 0);
      ASSERT_GE(b, 0);
      for (int s = 0; s <= 20; ++s) {
        const double t = s / 20.0;
        const Eigen::Vector2d uv = (1 - t) * corner[a] + t * corner[b];
        const Vector3d p = patch.point(uv.x(), uv.y());
        EXPECT_LE(patch.normal(uv.x(), uv.y()).cross(coneNormal(e.cone, p)).norm(), 1e-9) << piece.patch.name;
        EXPECT_LE(offSurface(e.cone, p), 1e-9 * diag) << piece.patch.name;
        EXPECT_LE((bezier(piece.patch, t, 0.0) - p).norm(), 1e-9 * diag) << piece.patch.name;
        for (double v : {0.25, 0.5, 0.75, 1.0}) {
          const Vector3d q = bezier(piece.patch, t, v);
          EXPECT_LE(offSurface(e.cone, q), 1e-9 * diag) << piece.patch.name;
        }
      }
      if (e.cone.type == ConeType::Cone) {
        EXPECT_GT(e.cone.halfAngle, 0.0);
        EXPECT_LT(e.cone.halfAngle, M_PI / 2);
      }
    }

    // G1: consecutive cones have the same normal along the ruling at their node (node to seam ends).
    for (const Strip& strip : model.strips) {
      const size_t n = strip.edges.size();
      for (size_t i = 0; i + 1 < n + (strip.closed ? 1 : 0); ++i) {
        const StripEdge &a = model.edges[strip.edges[i]], &b = model.edges[strip.edges[(i + 1) % n]];
        ASSERT_EQ(a.to, b.from);
        std::vector<Vector3d> pts = {cas.mesh.vertices[a.to]};
        for (const StripPiece& piece : model.pieces)
          if (piece.stripEdge == strip.edges[i]) pts.push_back(bezier(piece.patch, 1.0, 1.0));
        for (const Vector3d& x : pts) {
          EXPECT_LE(coneNormal(a.cone, x).cross(coneNormal(b.cone, x)).norm(), 1e-9);
          EXPECT_LE(offSurface(b.cone, x), 1e-9 * diag);
        }
      }
    }

    // Seams: a planar conic, on both cones of the face's family edges, and the boundary of both pieces.
    for (const StripSeam& seam : model.seams) {
      std::vector<Vector3d> pts;
      for (int s = 0; s <= 40; ++s) {
        const double t = s / 40.0;
        const Eigen::Vector4d h = (1 - t) * (1 - t) * seam.homogeneous[0] + 2 * t * (1 - t) * seam.homogeneous[1] +
                                  t * t * seam.homogeneous[2];
        pts.push_back(h.head<3>() / h.w());
      }
      const auto [plane, conic] = planeAndConicResidual(pts);
      EXPECT_LE(plane, 1e-9 * diag) << "face " << seam.face;
      EXPECT_LE(conic, 1e-9 * diag) << "face " << seam.face;
      for (int k : seam.stripEdges)
        for (const Vector3d& x : pts) EXPECT_LE(offSurface(model.edges[k].cone, x), 1e-9 * diag);
    }

    // Developments: rulings keep their lengths, the flow line its arc length, seams theirs.
    ASSERT_EQ(model.developments.size(), model.strips.size());
    for (size_t s = 0; s < model.strips.size(); ++s) {
      const StripDevelopment& d = model.developments[s];
      for (size_t i = 0; i < d.arcs.size(); ++i) {
        const StripEdge& e = model.edges[model.strips[s].edges[i]];
        const CasEdge& ce = cas.edges[e.edge];
        // Arc length from the chord and the tangent angle (radius |c| / (2 sin α), sweep 2α).
        const Vector3d chord = cas.mesh.vertices[ce.w] - cas.mesh.vertices[ce.v];
        const double alpha = std::acos(std::clamp(ce.avw.normalized().dot(chord.normalized()), -1.0, 1.0));
        const double length = alpha < 1e-12 ? chord.norm() : chord.norm() / (2 * std::sin(alpha)) * 2 * alpha;
        const auto& arc = d.arcs[i];
        const double l2 = arc.radius > 0 ? arc.radius * std::abs(arc.sweep) : (arc.end - arc.start).norm();
        EXPECT_NEAR(l2, length, 1e-9 * length);
      }
    }
    EXPECT_LE(model.metrics.maxTangencyError, 1e-9);
    EXPECT_LE(model.metrics.maxG1Error, 1e-9);
    EXPECT_LE(model.metrics.maxSeamResidual, 1e-9);
    EXPECT_LE(model.metrics.maxLengthError, 1e-9);
    EXPECT_NO_THROW(refuseBadStrips(model, {}, "x"));
  }
  // The nets include tori with their crown (plane) and equators (cylinders).
  EXPECT_GT(cones, 0);
  EXPECT_GT(cylinders + planes, 0);
}

INSTANTIATE_TEST_SUITE_P(Families, StripsOnNets, ::testing::Values(StripFamily::U, StripFamily::V),
                         [](const ::testing::TestParamInfo<StripFamily>& info) { return toString(info.param); });

TEST(Strips, TangentConeOfAParallelOfASphere) {
  // The parallel at polar angle θ of the unit sphere: tangent cone with apex on the axis at
  // height 1 / cos θ and half-angle π/2 − θ (closed form).
  const double theta = 0.6;
  const Vector3d v(std::sin(theta), 0, std::cos(theta)), w(0, std::sin(theta), std::cos(theta));
  const CircularArc arc(v, w, Vector3d(0, 1, 0));
  const TangentCone c = tangentConeAlongArc(arc, v);
  ASSERT_EQ(c.type, ConeType::Cone);
  EXPECT_NEAR((c.apex - Vector3d(0, 0, 1 / std::cos(theta))).norm(), 0.0, 1e-14);
  EXPECT_NEAR(c.halfAngle, M_PI / 2 - theta, 1e-14);
  // The equator: cylinder of radius 1; a meridian of a torus tube through the crown would be a plane.
  const TangentCone eq =
      tangentConeAlongArc(CircularArc(Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(0, 1, 0)), Vector3d(1, 0, 0));
  EXPECT_EQ(eq.type, ConeType::Cylinder);
  EXPECT_NEAR(eq.radius, 1.0, 1e-15);
  const TangentCone top =
      tangentConeAlongArc(CircularArc(Vector3d(1, 0, 0), Vector3d(0, 1, 0), Vector3d(0, 1, 0)), Vector3d(0, 0, 1));
  EXPECT_EQ(top.type, ConeType::Plane);
}

TEST(Strips, OddValenceVertexHasNoTwoFamilies) {
  CasOptions options;
  options.allowTornEdges = true;
  const CyclidicCas cas = buildCyclidicCas(test::kiteFan(3), options);
  EXPECT_THROW(buildStripModel(cas, {}, "fan.json"), InputError);
}

TEST(Strips, PatchListNamesEveryPiece) {
  CircularNetSpec spec;
  spec.kind = CircularNetKind::Torus;
  spec.m = 4;
  spec.n = 5;
  const CyclidicCas cas = buildCyclidicCas(generateCircularNet(spec), {});
  const StripModel model = buildStripModel(cas);
  const std::vector<NamedBezierPatch> patches = stripPatches(model);
  ASSERT_EQ(patches.size(), model.pieces.size());
  // Interior edges have two pieces, boundary edges one.
  const MeshTopology topo(cas.mesh);
  size_t expected = 0;
  for (const StripEdge& e : model.edges) expected += topo.isBoundaryEdge(e.edge) ? 1 : 2;
  EXPECT_EQ(patches.size(), expected);
  for (size_t i = 0; i < patches.size(); ++i) {
    const StripPiece& p = model.pieces[i];
    EXPECT_EQ(patches[i].name, "strip" + std::to_string(model.edges[p.stripEdge].strip) + "_edge" +
                                   std::to_string(model.edges[p.stripEdge].edge) + "_face" + std::to_string(p.face));
  }
}
