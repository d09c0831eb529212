#include "cas/strips.h"

#include "common/error.h"
#include "common/format.h"
#include "mesh/mesh_topology.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace dupin {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Vector3d perpendicular(const Eigen::Vector3d& w, const Eigen::Vector3d& axis) {
  return w - w.dot(axis) * axis;
}

/// Edges split into two families by parity union-find over the quads (opposite sides equal,
/// neighbouring sides different). Returns per edge 0 (U) or 1 (V); throws if impossible.
std::vector<int> edgeFamilies(const MeshTopology& topo, const std::string& file) {
  const int ne = topo.numEdges();
  std::vector<int> parent(ne), parity(ne, 0);
  for (int e = 0; e < ne; ++e) parent[e] = e;
  // Iterative find with path compression; parity[x] is x's parity relative to parent[x].
  auto find = [&](int x) {
    int root = x, acc = 0;
    while (parent[root] != root) acc ^= parity[root], root = parent[root];
    while (parent[x] != root) {
      const int next = parent[x], p = parity[x];
      parent[x] = root;
      parity[x] = acc;
      acc ^= p;
      x = next;
    }
    return root;
  };
  auto unite = [&](int a, int b, int p) {
    const int ra = find(a), rb = find(b);
    if (ra == rb) return (parity[a] ^ parity[b]) == p;
    parent[ra] = rb;
    parity[ra] = parity[a] ^ parity[b] ^ p;
    return true;
  };
  for (int f = 0; f < topo.numFaces(); ++f) {
    std::array<int, 4> e{};
    int h = topo.faceHalfedge(f);
    for (int k = 0; k < 4; ++k, h = topo.next(h)) e[k] = topo.edge(h);
    if (!unite(e[0], e[2], 0) || !unite(e[1], e[3], 0) || !unite(e[0], e[1], 1))
      throw InputError(file, "the edges do not split into two families of flow lines (face " + std::to_string(f) +
                                 " closes a loop of quads through an odd-valence vertex); strips need a net whose "
                                 "edges have a consistent u and v direction");
  }
  std::vector<int> reference(ne, -1);
  for (int f = 0; f < topo.numFaces(); ++f) {
    const int e0 = topo.edge(topo.faceHalfedge(f));
    const int root = find(e0);
    if (reference[root] < 0) reference[root] = parity[e0];
  }
  std::vector<int> family(ne, 0);
  for (int e = 0; e < ne; ++e) {
    const int root = find(e);
    family[e] = reference[root] < 0 ? 0 : (parity[e] ^ reference[root]);
  }
  return family;
}

/// Control index (i, j) of the m-th point (m = 0..2) along side k of a patch from corner k to k+1,
/// `inward` rows inside (0 the side itself, 1 the middle row).
std::pair<int, int> sideIndex(int k, int m, int inward) {
  switch (k) {
  case 0:
    return {m, inward};
  case 1:
    return {2 - inward, m};
  case 2:
    return {2 - m, 2 - inward};
  default:
    return {inward, 2 - m};
  }
}
/// Patch parameter of the point at t along side k (corner k -> k+1).
Eigen::Vector2d sideParameter(int k, double t) {
  switch (k) {
  case 0:
    return {t, 0.0};
  case 1:
    return {1.0, t};
  case 2:
    return {1.0 - t, 1.0};
  default:
    return {0.0, 1.0 - t};
  }
}

Eigen::Vector4d homogeneousOf(const CyclidePatch& patch, int i, int j) {
  Eigen::Vector4d h;
  h.head<3>() = patch.homogeneousPoint(i, j);
  h.w() = patch.weight(i, j);
  return h;
}

Eigen::Vector4d quadraticHomogeneous(const std::array<Eigen::Vector4d, 3>& c, double t) {
  const double s = 1.0 - t;
  return s * s * c[0] + 2.0 * s * t * c[1] + t * t * c[2];
}

/// The side of face f that is edge e, and whether it runs from `from` (corner k -> k+1).
int faceSide(const PolygonMesh& mesh, int f, int from, int to, bool* forward) {
  const auto& face = mesh.faces[f];
  for (int k = 0; k < 4; ++k) {
    const int a = face[k], b = face[(k + 1) % 4];
    if (a == from && b == to) return *forward = true, k;
    if (a == to && b == from) return *forward = false, k;
  }
  return -1;
}

/// Length of the polyline through `p` (every `stride`-th point).
template <class V>
double polylineLength(const std::vector<V>& p, int stride) {
  double sum = 0.0;
  for (size_t k = stride; k < p.size(); k += stride) sum += (p[k] - p[k - stride]).norm();
  return sum;
}
/// The length of a smooth curve from uniform-parameter samples (p.size() − 1 divisible by 4):
/// Richardson extrapolation of the polylines of N, N/2 and N/4 segments (error O(h^6)).
template <class V>
double extrapolatedLength(const std::vector<V>& p) {
  const double l1 = polylineLength(p, 1), l2 = polylineLength(p, 2), l4 = polylineLength(p, 4);
  const double r1 = (4.0 * l1 - l2) / 3.0, r2 = (4.0 * l2 - l4) / 3.0;
  return (16.0 * r1 - r2) / 15.0;
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Isometric development of one cone (cylinder, plane) into the plane, before placement: the
/// ruling through `start` is at angle 0.
Eigen::Vector2d developLocal(const TangentCone& cone, const Eigen::Vector3d& start, const Eigen::Vector3d& startTangent,
                             const Eigen::Vector3d& x) {
  switch (cone.type) {
  case ConeType::Cone: {
    // Polar coordinates (ρ, θ sin ψ) around the developed apex, written relative to the start's
    // image (ρ0, 0) so that nothing cancels when the apex is far (a nearly cylindrical cone).
    const double psi = cone.halfAngle, r = cone.radius;
    const double apexDistance = r / std::tan(psi), rho0 = r / std::sin(psi);
    const Eigen::Vector3d q0 = perpendicular(start - cone.point, cone.axis).normalized();
    const Eigen::Vector3d y = x - cone.point, q = perpendicular(y, cone.axis);
    const double h = y.dot(cone.axis), rr = q.norm();
    const double theta = std::atan2(cone.axis.dot(q0.cross(q)), q0.dot(q));
    const double rho = std::hypot(apexDistance + h, rr);
    const double drho = (2.0 * apexDistance * h + h * h + (rr - r) * (rr + r)) / (rho + rho0);
    const double phi = theta * std::sin(psi), half = std::sin(0.5 * phi);
    return {drho * std::cos(phi) - 2.0 * rho0 * half * half, rho * std::sin(phi)};
  }
  case ConeType::Cylinder: {
    const Eigen::Vector3d q0 = perpendicular(start - cone.point, cone.axis).normalized();
    const Eigen::Vector3d q = perpendicular(x - cone.point, cone.axis);
    const double theta = std::atan2(cone.axis.dot(q0.cross(q)), q0.dot(q));
    return {cone.radius * theta, (x - cone.point).dot(cone.axis)};
  }
  default: {
    const Eigen::Vector3d e1 = perpendicular(startTangent, cone.axis).normalized();
    const Eigen::Vector3d e2 = cone.axis.cross(e1);
    return {(x - start).dot(e1), (x - start).dot(e2)};
  }
  }
}

/// Circle through three points of the plane (radius 0 if they are collinear to rounding).
void circleThrough(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   Eigen::Vector2d* centre, double* radius) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2.0 * cross2(ab, ac);
  const double scale = std::max(ab.squaredNorm(), ac.squaredNorm());
  if (std::abs(d) <= 1e-13 * scale) {
    *centre = 0.5 * (a + c);
    *radius = 0.0;
    return;
  }
  const Eigen::Vector2d o(ac.y() * ab.squaredNorm() - ab.y() * ac.squaredNorm(),
                          ab.x() * ac.squaredNorm() - ac.x() * ab.squaredNorm());
  *centre = a + o / d;
  *radius = (*centre - a).norm();
}

double signedAngle(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return std::atan2(cross2(a, b), a.dot(b));
}

void fitSeam(StripSeam& seam, double diagonal) {
  const auto& s = seam.samples;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : s) c += p;
  c /= static_cast<double>(s.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : s) cov += (p - c) * (p - c).transpose();
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU);
  seam.planePoint = c;
  seam.planeNormal = svd.matrixU().col(2);
  seam.xAxis = svd.matrixU().col(0);
  seam.yAxis = seam.planeNormal.cross(seam.xAxis);
  double planeDist = 0.0, extent = 0.0;
  for (const auto& p : s) {
    planeDist = std::max(planeDist, std::abs((p - c).dot(seam.planeNormal)));
    extent = std::max(extent, (p - c).norm());
  }
  seam.planeResidual = diagonal > 0 ? planeDist / diagonal : planeDist;
  // Conic in scaled plane coordinates (x, y) / extent, smallest singular vector.
  const double scale = extent > 0 ? extent : 1.0;
  Eigen::MatrixXd a(s.size(), 6);
  for (size_t k = 0; k < s.size(); ++k) {
    const double x = (s[k] - c).dot(seam.xAxis) / scale, y = (s[k] - c).dot(seam.yAxis) / scale;
    a.row(static_cast<Eigen::Index>(k)) << x * x, x * y, y * y, x, y, 1.0;
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> conic(a, Eigen::ComputeFullV);
  const Eigen::VectorXd q = conic.matrixV().col(5);
  double worst = 0.0;
  for (size_t k = 0; k < s.size(); ++k) {
    const double x = a(static_cast<Eigen::Index>(k), 3), y = a(static_cast<Eigen::Index>(k), 4);
    const double value = q(0) * x * x + q(1) * x * y + q(2) * y * y + q(3) * x + q(4) * y + q(5);
    const double gx = 2 * q(0) * x + q(1) * y + q(3), gy = q(1) * x + 2 * q(2) * y + q(4);
    const double g = std::hypot(gx, gy);
    worst = std::max(worst, g > 0 ? std::abs(value) / g : std::abs(value));
  }
  seam.conicResidual = worst * scale / (diagonal > 0 ? diagonal : 1.0);
  std::array<double, 6> k = {q(0) / (scale * scale), q(1) / (scale * scale), q(2) / (scale * scale),
                             q(3) / scale,           q(4) / scale,           q(5)};
  double norm = 0.0;
  for (double v : k) norm += v * v;
  norm = std::sqrt(norm);
  for (int i = 0; i < 6; ++i) seam.coefficients[i] = k[i] / norm;
  // Type from the Bézier weights (W1² / (W0 W2)), or a line when the control points are collinear.
  const auto& h = seam.homogeneous;
  const double w0 = h[0].w(), w1 = h[1].w(), w2 = h[2].w();
  const Eigen::Vector3d x0 = h[0].head<3>() / w0, x2 = h[2].head<3>() / w2;
  const Eigen::Vector3d d1 = h[1].head<3>() - w1 * x0; // direction to the middle point (valid if w1 == 0)
  if ((x2 - x0).cross(d1).norm() <= 1e-12 * (x2 - x0).norm() * d1.norm()) {
    seam.type = "line";
    return;
  }
  const double kappa = w1 * w1 / (w0 * w2);
  if (w0 * w2 < 0 || kappa > 1.0 + 1e-12)
    seam.type = "hyperbola";
  else if (kappa >= 1.0 - 1e-12)
    seam.type = "parabola";
  else
    seam.type = "ellipse";
}
} // namespace

std::string toString(StripFamily family) {
  return family == StripFamily::U ? "u" : "v";
}
StripFamily stripFamilyFromString(const std::string& name) {
  if (name == "u") return StripFamily::U;
  if (name == "v") return StripFamily::V;
  throw std::invalid_argument("family must be u or v, not \"" + name + "\"");
}
std::string toString(ConeType type) {
  return type == ConeType::Cone ? "cone" : type == ConeType::Cylinder ? "cylinder" : "plane";
}

Eigen::Vector3d TangentCone::normalAt(const Eigen::Vector3d& x) const {
  switch (type) {
  case ConeType::Cone: {
    // In the frame of the edge circle (centre `point` on the axis): stable however far the apex is.
    const Eigen::Vector3d radial = perpendicular(x - point, axis);
    if (radial.norm() == 0.0) return Eigen::Vector3d::Zero();
    return (std::cos(halfAngle) * radial.normalized() - std::sin(halfAngle) * axis).normalized();
  }
  case ConeType::Cylinder: {
    const Eigen::Vector3d radial = perpendicular(x - point, axis);
    return radial.norm() > 0 ? Eigen::Vector3d(radial.normalized()) : Eigen::Vector3d::Zero();
  }
  default:
    return axis;
  }
}

double TangentCone::distance(const Eigen::Vector3d& x) const {
  switch (type) {
  case ConeType::Cone: {
    // Axial coordinate h from the circle's centre, radial distance rr: the ruling through the circle
    // is rr − radius = h tan(halfAngle) in the (h, rr) half-plane.
    const Eigen::Vector3d y = x - point;
    const double h = y.dot(axis), rr = perpendicular(y, axis).norm();
    return std::abs((rr - radius) * std::cos(halfAngle) - h * std::sin(halfAngle));
  }
  case ConeType::Cylinder:
    return std::abs(perpendicular(x - point, axis).norm() - radius);
  default:
    return std::abs((x - point).dot(axis));
  }
}

TangentCone tangentConeAlongArc(const CircularArc& arc, const Eigen::Vector3d& normal, double degenerate) {
  TangentCone cone;
  const Eigen::Vector3d n = normal.normalized();
  if (arc.isStraight()) {
    cone.type = ConeType::Plane;
    cone.axis = n;
    cone.point = arc.start();
    return cone;
  }
  const Eigen::Vector3d c = arc.centre(), a = arc.planeNormal();
  const double r = arc.radius();
  const Eigen::Vector3d rho = (arc.start() - c) / r;
  const double alpha = n.dot(rho), beta = n.dot(a);
  if (std::abs(beta) <= degenerate) {
    cone.type = ConeType::Cylinder;
    cone.axis = a;
    cone.point = c;
    cone.radius = r;
  } else if (std::abs(alpha) <= degenerate) {
    cone.type = ConeType::Plane;
    cone.axis = a;
    cone.point = arc.start();
  } else {
    // The rulings −β ρ + α a meet the axis at c + (r α / β) a; half-angle atan(|β| / |α|).
    cone.type = ConeType::Cone;
    const double s = (alpha / beta) > 0 ? 1.0 : -1.0;
    cone.axis = -s * a;
    cone.point = c;
    cone.radius = r;
    cone.halfAngle = std::atan2(std::abs(beta), std::abs(alpha));
    cone.apex = c - (r * std::abs(alpha) / std::abs(beta)) * cone.axis;
  }
  return cone;
}

Eigen::Vector3d NamedBezierPatch::point(double u, double v) const {
  const double bu[3] = {(1 - u) * (1 - u), 2 * u * (1 - u), u * u};
  const double bv[3] = {(1 - v) * (1 - v), 2 * v * (1 - v), v * v};
  Eigen::Vector4d h = Eigen::Vector4d::Zero();
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < 3; ++i) h += bu[i] * bv[j] * homogeneous[i + 3 * j];
  return h.head<3>() / h.w();
}

Eigen::Vector3d StripSeam::point(double t) const {
  const Eigen::Vector4d h = quadraticHomogeneous(homogeneous, t);
  return h.head<3>() / h.w();
}

StripModel buildStripModel(const CyclidicCas& cas, const StripOptions& options, const std::string& file,
                           const LogFn& log) {
  if (cas.patches.size() != cas.mesh.faces.size())
    throw InputError(file, "the structure has no cyclide patches (strips need a cyclidic CAS with patches)");
  if (cas.mesh.faces.empty() || cas.mesh.vertices.empty())
    throw InputError(file, "the structure has no faces (strips need a cyclidic CAS with patches)");
  if (options.seamSamples < 4 || options.seamSamples % 4 != 0)
    throw std::invalid_argument("StripOptions::seamSamples must be a positive multiple of 4");
  const MeshTopology topo(cas.mesh, file);
  const std::vector<int> family = edgeFamilies(topo, file);
  const int wanted = options.family == StripFamily::U ? 0 : 1;
  const auto& pos = cas.mesh.vertices;
  StripModel model;
  model.family = options.family;
  {
    Eigen::Vector3d lo = pos.front(), hi = pos.front();
    for (const auto& p : pos) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    model.diagonal = (hi - lo).norm();
  }
  const double diag = model.diagonal > 0 ? model.diagonal : 1.0;
  StripMetrics& m = model.metrics;

  // Strips along the flow lines of the family; edges with their cones; pieces per adjacent face.
  std::vector<int> stripEdgeOfEdge(topo.numEdges(), -1);
  std::vector<std::array<int, 2>> piecesOf; // per strip edge: left, right piece (-1 if none)
  for (const FlowLine& line : topo.flowLines()) {
    if (line.halfedges.empty() || family[topo.edge(line.halfedges.front())] != wanted) continue;
    Strip strip;
    strip.closed = line.closed;
    strip.vertices = line.vertices;
    const int sid = static_cast<int>(model.strips.size());
    for (int h : line.halfedges) {
      StripEdge se;
      se.edge = topo.edge(h);
      se.strip = sid;
      se.from = topo.origin(h);
      se.to = topo.target(h);
      se.leftFace = topo.face(h);
      se.rightFace = topo.face(topo.twin(h));
      const CasEdge& ce = cas.edges[se.edge];
      const CircularArc arc =
          ce.v == se.from ? CircularArc(pos[ce.v], pos[ce.w], ce.avw) : CircularArc(pos[ce.w], pos[ce.v], ce.awv);
      se.normal = cas.frames[se.from].col(2);
      se.cone = tangentConeAlongArc(arc, se.normal);
      const int index = static_cast<int>(model.edges.size());
      stripEdgeOfEdge[se.edge] = index;
      strip.edges.push_back(index);
      std::array<int, 2> pieces{{-1, -1}};
      for (int side = 0; side < 2; ++side) {
        const int f = side == 0 ? se.leftFace : se.rightFace;
        if (f < 0) continue;
        bool forward = true;
        const int k = faceSide(cas.mesh, f, se.from, se.to, &forward);
        const CyclidePatch& patch = cas.patches[f];
        StripPiece piece;
        piece.stripEdge = index;
        piece.face = f;
        piece.side = side == 0 ? +1 : -1;
        piece.patch.name =
            "strip" + std::to_string(sid) + "_edge" + std::to_string(se.edge) + "_face" + std::to_string(f);
        for (int i = 0; i < 3; ++i) {
          const int mm = forward ? i : 2 - i;
          const auto [ei, ej] = sideIndex(k, mm, 0);
          const auto [mi, mj] = sideIndex(k, mm, 1);
          const Eigen::Vector4d e = homogeneousOf(patch, ei, ej), mid = homogeneousOf(patch, mi, mj);
          piece.patch.homogeneous[i] = e;
          piece.patch.homogeneous[i + 3] = 0.5 * (e + mid);
          piece.patch.homogeneous[i + 6] = mid;
        }
        pieces[side] = static_cast<int>(model.pieces.size());
        model.pieces.push_back(std::move(piece));
      }
      piecesOf.push_back(pieces);
      model.edges.push_back(std::move(se));
    }
    model.strips.push_back(std::move(strip));
  }
  for (const StripEdge& se : model.edges) {
    if (se.cone.type == ConeType::Cone) ++m.numCones;
    if (se.cone.type == ConeType::Cylinder) ++m.numCylinders;
    if (se.cone.type == ConeType::Plane) ++m.numPlanes;
  }

  // A piece must not pass through infinity: its homogeneous weight keeps one sign.
  for (const StripPiece& piece : model.pieces) {
    double lo = INFINITY, hi = -INFINITY;
    for (int a = 0; a <= 8; ++a)
      for (int b = 0; b <= 8; ++b) {
        const double u = a / 8.0, v = b / 8.0;
        const double bu[3] = {(1 - u) * (1 - u), 2 * u * (1 - u), u * u};
        const double bv[3] = {(1 - v) * (1 - v), 2 * v * (1 - v), v * v};
        double w = 0.0;
        for (int j = 0; j < 3; ++j)
          for (int i = 0; i < 3; ++i) w += bu[i] * bv[j] * piece.patch.weight(i, j);
        lo = std::min(lo, w), hi = std::max(hi, w);
      }
    if (lo <= 0.0 && hi >= 0.0)
      throw ComputationError(file + ": the strip piece " + piece.patch.name +
                             " reaches infinity (its seam conic leaves the face through a point at infinity: a "
                             "transversal arc of 180 degrees or more)");
  }

  // Tangency of every cone to its patch along the edge, and the pieces on their cones.
  for (const StripPiece& piece : model.pieces) {
    const StripEdge& se = model.edges[piece.stripEdge];
    bool forward = true;
    const int k = faceSide(cas.mesh, piece.face, se.from, se.to, &forward);
    const CyclidePatch& patch = cas.patches[piece.face];
    for (int s = 0; s <= options.samples; ++s) {
      const double t = static_cast<double>(s) / options.samples;
      const Eigen::Vector2d uv = sideParameter(k, forward ? t : 1.0 - t);
      const Eigen::Vector3d p = patch.point(uv.x(), uv.y());
      const double err = patch.normal(uv.x(), uv.y()).cross(se.cone.normalAt(p)).norm();
      if (err > m.maxTangencyError) m.maxTangencyError = err, m.worstTangencyEdge = piece.stripEdge;
      for (double v : {0.0, 0.5, 1.0}) {
        const double res = se.cone.distance(piece.patch.point(t, v)) / diag;
        if (res > m.maxConeResidual) m.maxConeResidual = res, m.worstConeResidualEdge = piece.stripEdge;
      }
    }
  }

  // G1 at the nodes: consecutive cones have the same normal along the node's ruling.
  for (const Strip& strip : model.strips) {
    const size_t n = strip.edges.size();
    for (size_t i = 0; i + 1 < n + (strip.closed ? 1 : 0); ++i) {
      const int a = strip.edges[i], b = strip.edges[(i + 1) % n];
      const StripEdge &ea = model.edges[a], &eb = model.edges[b];
      std::vector<Eigen::Vector3d> points = {pos[ea.to]};
      for (int side = 0; side < 2; ++side) {
        const int pa = piecesOf[a][side];
        if (pa < 0) continue;
        const Eigen::Vector3d end = model.pieces[pa].patch.point(1.0, 1.0);
        points.push_back(0.5 * (pos[ea.to] + end));
        points.push_back(end);
      }
      for (const auto& x : points) {
        double err = ea.cone.normalAt(x).cross(eb.cone.normalAt(x)).norm();
        err = std::max(err, std::max(ea.cone.distance(x), eb.cone.distance(x)) / diag);
        if (err > m.maxG1Error) m.maxG1Error = err, m.worstG1Edge = b;
      }
    }
  }

  // Seams: the middle row of every face between its two family edges.
  for (int f = 0; f < topo.numFaces(); ++f) {
    StripSeam seam;
    seam.face = f;
    const auto& face = cas.mesh.faces[f];
    int k = -1;
    for (int side = 0; side < 4 && k < 0; ++side) {
      const int h = topo.findHalfedge(face[side], face[(side + 1) % 4]);
      if (family[topo.edge(h)] == wanted) k = side;
    }
    if (k < 0) throw ComputationError(file + ": face " + std::to_string(f) + " has no edge of the family");
    for (int s = 0; s < 2; ++s) {
      const int side = (k + 2 * s) % 4;
      const int h = topo.findHalfedge(face[side], face[(side + 1) % 4]);
      seam.stripEdges[s] = stripEdgeOfEdge[topo.edge(h)];
    }
    // In the direction of stripEdges[0]'s flow.
    const StripEdge& se = model.edges[seam.stripEdges[0]];
    bool forward = true;
    faceSide(cas.mesh, f, se.from, se.to, &forward);
    for (int i = 0; i < 3; ++i) {
      const auto [mi, mj] = sideIndex(k, forward ? i : 2 - i, 1);
      seam.homogeneous[i] = homogeneousOf(cas.patches[f], mi, mj);
    }
    for (int s = 0; s <= options.seamSamples; ++s) seam.samples.push_back(seam.point(double(s) / options.seamSamples));
    fitSeam(seam, model.diagonal);
    const double res = std::max(seam.planeResidual, seam.conicResidual);
    if (res > m.maxSeamResidual || m.worstSeamFace < 0)
      m.maxSeamResidual = std::max(m.maxSeamResidual, res), m.worstSeamFace = f;
    model.seams.push_back(std::move(seam));
  }

  // Developments, strip by strip, edge by edge: each cone unrolled, then placed so that its first
  // ruling lies on the previous cone's last one.
  const int ns = options.seamSamples;
  for (size_t sidx = 0; sidx < model.strips.size(); ++sidx) {
    const Strip& strip = model.strips[sidx];
    StripDevelopment dev;
    Eigen::Vector2d placeAt(0, 0), placeDir(0, 1); // the node and its left ruling's direction
    auto record = [&](double err) { dev.maxLengthError = std::max(dev.maxLengthError, err); };
    for (size_t i = 0; i < strip.edges.size(); ++i) {
      const StripEdge& se = model.edges[strip.edges[i]];
      const CasEdge& ce = cas.edges[se.edge];
      const CircularArc arc =
          ce.v == se.from ? CircularArc(pos[ce.v], pos[ce.w], ce.avw) : CircularArc(pos[ce.w], pos[ce.v], ce.awv);
      const Eigen::Vector3d v = pos[se.from], w = pos[se.to];
      const Eigen::Vector3d leftV = cas.frames[se.from].col(2).cross(arc.startTangent()).normalized();
      const Eigen::Vector3d leftW = cas.frames[se.to].col(2).cross(arc.tangentAt(1.0)).normalized();
      double step = 0.1 * arc.chordLength();
      if (se.cone.type == ConeType::Cone)
        step = std::min({step, 0.5 * (v - se.cone.apex).norm(), 0.5 * (w - se.cone.apex).norm()});
      auto local = [&](const Eigen::Vector3d& x) { return developLocal(se.cone, v, arc.startTangent(), x); };
      double mirror = 1.0;
      if (cross2(local(arc.pointAt(0.01)) - local(v), local(v + step * leftV) - local(v)) < 0) mirror = -1.0;
      auto oriented = [&](const Eigen::Vector3d& x) {
        const Eigen::Vector2d p = local(x);
        return Eigen::Vector2d(p.x(), mirror * p.y());
      };
      const Eigen::Vector2d p0 = oriented(v), d0 = (oriented(v + step * leftV) - p0).normalized();
      const double rot = signedAngle(d0, placeDir);
      const Eigen::Matrix2d rotation = Eigen::Rotation2Dd(rot).toRotationMatrix();
      auto place = [&](const Eigen::Vector3d& x) -> Eigen::Vector2d { return placeAt + rotation * (oriented(x) - p0); };
      // The flow-line arc.
      StripDevelopment::Arc a;
      a.start = place(v);
      a.end = place(w);
      const Eigen::Vector2d mid = place(arc.pointAt(0.5));
      circleThrough(a.start, mid, a.end, &a.centre, &a.radius);
      a.length3d = arc.length();
      double len2d = (a.end - a.start).norm();
      if (a.radius > 0) {
        a.sweep = signedAngle(a.start - a.centre, mid - a.centre) + signedAngle(mid - a.centre, a.end - a.centre);
        len2d = a.radius * std::abs(a.sweep);
      }
      record(std::abs(len2d - a.length3d) / a.length3d);
      dev.arcs.push_back(a);
      // Rulings at the start node (and at the end node for the last edge) and the seams.
      std::array<std::vector<Eigen::Vector2d>, 2> seams;
      std::array<double, 2> seamLengths{{0.0, 0.0}};
      auto ruling = [&](const Eigen::Vector3d& node, double t) {
        StripDevelopment::Ruling r;
        r.node = place(node);
        r.left = r.right = Eigen::Vector2d(kNaN, kNaN);
        for (int side = 0; side < 2; ++side) {
          const int p = piecesOf[strip.edges[i]][side];
          if (p < 0) continue;
          const Eigen::Vector3d end = model.pieces[p].patch.point(t, 1.0);
          const double l3 = (end - node).norm();
          const Eigen::Vector2d e2 = place(end);
          record(l3 > 0 ? std::abs((e2 - r.node).norm() - l3) / l3 : 0.0);
          (side == 0 ? r.left : r.right) = e2;
          (side == 0 ? r.leftLength3d : r.rightLength3d) = l3;
        }
        return r;
      };
      StripDevelopment::Ruling start = ruling(v, 0.0);
      if (i > 0) {
        // The same ruling from the previous cone's development: must coincide (G1 development).
        const StripDevelopment::Ruling& prev = dev.rulings.back();
        for (const auto& [p, q, l] : {std::tuple(prev.left, start.left, start.leftLength3d),
                                      std::tuple(prev.right, start.right, start.rightLength3d)})
          if (std::isfinite(p.x()) && std::isfinite(q.x()) && l > 0) record((p - q).norm() / l);
        dev.rulings.back() = start;
      } else {
        dev.rulings.push_back(start);
      }
      dev.rulings.push_back(ruling(w, 1.0));
      for (int side = 0; side < 2; ++side) {
        const int p = piecesOf[strip.edges[i]][side];
        if (p < 0) continue;
        std::vector<Eigen::Vector3d> s3;
        for (int s = 0; s <= ns; ++s) s3.push_back(model.pieces[p].patch.point(double(s) / ns, 1.0));
        for (const auto& x : s3) seams[side].push_back(place(x));
        seamLengths[side] = extrapolatedLength(s3);
        const double l2 = extrapolatedLength(seams[side]);
        record(seamLengths[side] > 0 ? std::abs(l2 - seamLengths[side]) / seamLengths[side] : 0.0);
      }
      dev.seams.push_back(seams);
      dev.seamLength3d.push_back(seamLengths);
      // Next cone: its first ruling on this one's last.
      const Eigen::Vector2d nextAt = place(w), nextDir = (place(w + step * leftW) - nextAt).normalized();
      placeAt = nextAt;
      placeDir = nextDir;
    }
    if (dev.maxLengthError > m.maxLengthError || m.worstLengthStrip < 0)
      m.maxLengthError = std::max(m.maxLengthError, dev.maxLengthError), m.worstLengthStrip = static_cast<int>(sidx);
    model.developments.push_back(std::move(dev));
  }
  logMessage(log, LogLevel::Debug,
             std::to_string(model.strips.size()) + " strips, " + std::to_string(model.edges.size()) + " cones, " +
                 std::to_string(model.seams.size()) + " seams");
  return model;
}

void refuseBadStrips(const StripModel& model, const StripTolerances& tol, const std::string& file) {
  const StripMetrics& m = model.metrics;
  auto edgeName = [&](int i) {
    if (i < 0) return std::string("-");
    const StripEdge& e = model.edges[i];
    return "strip " + std::to_string(e.strip) + " edge " + std::to_string(e.edge) + " (" + std::to_string(e.from) +
           "-" + std::to_string(e.to) + ", " + toString(e.cone.type) + ")";
  };
  const double tangency = std::max(m.maxTangencyError, m.maxConeResidual);
  if (tangency > tol.tangency)
    throw ComputationError(
        file + ": a tangent cone departs from its patch by " + formatShort(tangency) + " (at " +
        edgeName(m.maxTangencyError >= m.maxConeResidual ? m.worstTangencyEdge : m.worstConeResidualEdge) + "; limit " +
        formatShort(tol.tangency) + ", --max-tangency-error)");
  if (m.maxG1Error > tol.g1)
    throw ComputationError(file + ": consecutive cones are not G1 at a node: " + formatShort(m.maxG1Error) +
                           " (before " + edgeName(m.worstG1Edge) + "; limit " + formatShort(tol.g1) +
                           ", --max-g1-error)");
  if (m.maxSeamResidual > tol.seam)
    throw ComputationError(file + ": the seam in face " + std::to_string(m.worstSeamFace) +
                           " is not a planar conic to " + formatShort(m.maxSeamResidual) + " of the diagonal (limit " +
                           formatShort(tol.seam) + ", --max-seam-residual)");
  if (m.maxLengthError > tol.length)
    throw ComputationError(file + ": the development of strip " + std::to_string(m.worstLengthStrip) +
                           " changes lengths by " + formatShort(m.maxLengthError) + " (relative; limit " +
                           formatShort(tol.length) + ", --max-length-error)");
}

std::vector<NamedBezierPatch> stripPatches(const StripModel& model) {
  std::vector<NamedBezierPatch> out;
  out.reserve(model.pieces.size());
  for (const StripPiece& p : model.pieces) out.push_back(p.patch);
  return out;
}

} // namespace dupin
