#include "surface/curvature_network.h"

#include "common/error.h"
#include "mesh/mesh_topology.h"
#include "surface/reference_surface.h"

#include <Eigen/CholmodSupport>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/Sparse>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <queue>
#include <sstream>
#include <stdexcept>

namespace dupin {

std::string NetworkOptions::validate() const {
  const bool bySpacing = spacing > 0;
  const bool byCount = rows > 0 || cols > 0;
  if (!std::isfinite(spacing) || spacing < 0) return "spacing must be a positive length";
  if (bySpacing && byCount) return "give either a spacing or rows and cols, not both";
  if (!bySpacing && !(rows >= 1 && cols >= 1)) return "give a spacing > 0, or rows >= 1 and cols >= 1";
  if (!(smoothingRings >= 0 && std::isfinite(smoothingRings))) return "smoothingRings must be >= 0";
  if (!(speedWeight > 0 && std::isfinite(speedWeight))) return "speedWeight must be > 0";
  if (maxGridPoints < 4) return "maxGridPoints must be >= 4";
  if (!(boundarySnap >= 0 && boundarySnap < 1)) return "boundarySnap must be in [0, 1)";
  if (!(minBoundaryCellAngle >= 0 && minBoundaryCellAngle < 90)) return "minBoundaryCellAngle must be in [0, 90)";
  return curvature.validate();
}

namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using SparseMatrix = Eigen::SparseMatrix<double>;
using Triplet = Eigen::Triplet<double>;

double seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string format(double value, int precision = 3) {
  std::ostringstream text;
  text.precision(precision);
  text << value;
  return text.str();
}

/// Per-triangle geometry: unit normal, in-plane frame (e1 along the first edge), area, and the
/// gradients of the three barycentric hat functions.
struct TriangleFrame {
  Vector3d normal, e1, e2;
  double area = 0;
  Vector3d hatGradient[3];
};

TriangleFrame triangleFrame(const PolygonMesh& mesh, int f) {
  TriangleFrame t;
  const Vector3d& p0 = mesh.vertices[mesh.faces[f][0]];
  const Vector3d& p1 = mesh.vertices[mesh.faces[f][1]];
  const Vector3d& p2 = mesh.vertices[mesh.faces[f][2]];
  const Vector3d cross = (p1 - p0).cross(p2 - p0);
  const double twiceArea = cross.norm();
  t.area = 0.5 * twiceArea;
  t.normal = cross / twiceArea;
  t.e1 = (p1 - p0).normalized();
  t.e2 = t.normal.cross(t.e1);
  // ∇φ_i = n × (p_k − p_j) / (2A) for the edge (j, k) opposite vertex i, counter-clockwise.
  const Vector3d* p[3] = {&p0, &p1, &p2};
  for (int i = 0; i < 3; ++i) t.hatGradient[i] = t.normal.cross(*p[(i + 2) % 3] - *p[(i + 1) % 3]) / twiceArea;
  return t;
}

/// Solves min ‖A x − b‖² through the normal equations (CHOLMOD's supernodal sparse Cholesky).
Eigen::VectorXd solveLeastSquares(const SparseMatrix& a, const Eigen::VectorXd& b, const char* what) {
  const SparseMatrix normal = SparseMatrix(a.transpose()) * a;
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> solver(normal);
  if (solver.info() != Eigen::Success)
    throw ComputationError(std::string("network: the ") + what + " system could not be factorized");
  Eigen::VectorXd x = solver.solve(a.transpose() * b);
  if (solver.info() != Eigen::Success || !x.allFinite())
    throw ComputationError(std::string("network: the ") + what + " system could not be solved");
  return x;
}

/// Umbilic regions: components of umbilic vertices connected through triangle edges.
std::vector<UmbilicRegion> umbilicRegions(const PolygonMesh& mesh, const std::vector<PrincipalCurvatures>& curvatures,
                                          int& umbilicCount) {
  const int n = mesh.numVertices();
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  const std::function<int(int)> find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  auto umbilic = [&](int v) { return curvatures[v].fitted && curvatures[v].umbilic; };
  for (const auto& face : mesh.faces)
    for (size_t i = 0; i < face.size(); ++i) {
      const int a = face[i], b = face[(i + 1) % face.size()];
      if (umbilic(a) && umbilic(b)) parent[find(a)] = find(b);
    }
  std::vector<int> regionOf(n, -1);
  std::vector<UmbilicRegion> regions;
  std::vector<std::vector<int>> members;
  umbilicCount = 0;
  for (int v = 0; v < n; ++v) {
    if (!umbilic(v)) continue;
    ++umbilicCount;
    const int root = find(v);
    if (regionOf[root] < 0) {
      regionOf[root] = static_cast<int>(regions.size());
      regions.emplace_back();
      members.emplace_back();
    }
    members[regionOf[root]].push_back(v);
  }
  for (size_t r = 0; r < regions.size(); ++r) {
    UmbilicRegion& region = regions[r];
    region.vertices = static_cast<int>(members[r].size());
    region.members = members[r];
    for (int v : members[r]) region.centroid += mesh.vertices[v];
    region.centroid /= region.vertices;
    for (int v : members[r]) region.radius = std::max(region.radius, (mesh.vertices[v] - region.centroid).norm());
  }
  std::stable_sort(regions.begin(), regions.end(),
                   [](const UmbilicRegion& a, const UmbilicRegion& b) { return a.vertices > b.vertices; });
  return regions;
}

/// Angle of an edge vector in a triangle's frame.
double angleIn(const TriangleFrame& t, const Vector3d& v) {
  return std::atan2(v.dot(t.e2), v.dot(t.e1));
}

/// Area of Φ under the network: every domain triangle's (u, v) image clipped against the (u, v)
/// quad of every network face (convex, counter-clockwise: Sutherland–Hodgman), the clipped
/// (u, v) area scaled back to 3D by the triangle's affine map.
double coveredArea(const PolygonMesh& tri, const std::vector<Vector2d>& uv, const std::vector<char>& usable,
                   const std::vector<TriangleFrame>& frames, const NetworkResult& network) {
  const int cols = network.gridCols, rows = network.gridRows;
  auto cellRange = [&](Vector2d lo, Vector2d hi, int& i0, int& i1, int& j0, int& j1) {
    i0 = std::clamp(static_cast<int>(std::floor((lo.x() - network.u0) / network.du)), 0, cols - 1);
    i1 = std::clamp(static_cast<int>(std::floor((hi.x() - network.u0) / network.du)), 0, cols - 1);
    j0 = std::clamp(static_cast<int>(std::floor((lo.y() - network.v0) / network.dv)), 0, rows - 1);
    j1 = std::clamp(static_cast<int>(std::floor((hi.y() - network.v0) / network.dv)), 0, rows - 1);
  };
  std::vector<std::vector<int>> buckets(static_cast<size_t>(cols) * rows);
  for (int f = 0; f < tri.numFaces(); ++f) {
    if (!usable[f]) continue;
    const auto& t = tri.faces[f];
    const Vector2d lo = uv[t[0]].cwiseMin(uv[t[1]]).cwiseMin(uv[t[2]]);
    const Vector2d hi = uv[t[0]].cwiseMax(uv[t[1]]).cwiseMax(uv[t[2]]);
    int i0, i1, j0, j1;
    cellRange(lo, hi, i0, i1, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) buckets[static_cast<size_t>(j) * cols + i].push_back(f);
  }
  auto cross2 = [](const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); };
  std::vector<int> stamp(tri.numFaces(), -1);
  double area = 0;
  std::vector<Vector2d> polygon, clipped;
  for (int q = 0; q < network.quads.numFaces(); ++q) {
    const auto& face = network.quads.faces[q];
    Vector2d lo = network.parameters[face[0]], hi = lo;
    for (int v : face) {
      lo = lo.cwiseMin(network.parameters[v]);
      hi = hi.cwiseMax(network.parameters[v]);
    }
    int i0, i1, j0, j1;
    cellRange(lo, hi, i0, i1, j0, j1);
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i)
        for (int f : buckets[static_cast<size_t>(j) * cols + i]) {
          if (stamp[f] == q) continue;
          stamp[f] = q;
          const auto& t = tri.faces[f];
          polygon = {uv[t[0]], uv[t[1]], uv[t[2]]};
          const double uvArea = 0.5 * cross2(polygon[1] - polygon[0], polygon[2] - polygon[0]);
          if (!(uvArea > 0)) continue;
          for (int k = 0; k < 4 && !polygon.empty(); ++k) {
            const Vector2d a = network.parameters[face[k]], b = network.parameters[face[(k + 1) % 4]];
            clipped.clear();
            for (size_t m = 0; m < polygon.size(); ++m) {
              const Vector2d& p = polygon[m];
              const Vector2d& r = polygon[(m + 1) % polygon.size()];
              const double sp = cross2(b - a, p - a), sr = cross2(b - a, r - a);
              if (sp >= 0) clipped.push_back(p);
              if ((sp >= 0) != (sr >= 0)) clipped.push_back(p + (sp / (sp - sr)) * (r - p));
            }
            polygon.swap(clipped);
          }
          double clippedArea = 0;
          for (size_t m = 2; m < polygon.size(); ++m)
            clippedArea += 0.5 * cross2(polygon[m - 1] - polygon[0], polygon[m] - polygon[0]);
          area += clippedArea / uvArea * frames[f].area;
        }
  }
  return area;
}

} // namespace

NetworkResult curvatureNetwork(const PolygonMesh& surface, const NetworkOptions& options, const std::string& file,
                               const LogFn& log) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty())
    throw std::invalid_argument("network options: " + problem);

  NetworkResult result;
  PolygonMesh tri;
  try {
    tri = triangulateFaces(surface);
  } catch (const InputError& error) {
    throw error.withFile(file);
  }
  MeshRequirements requirements;
  requirements.faceSize = 3;
  requirements.allowIsolatedVertices = false;
  validateMesh(tri, requirements, file);
  for (int f = 0; f < tri.numFaces(); ++f) {
    const auto& face = tri.faces[f];
    const Vector3d cross =
        (tri.vertices[face[1]] - tri.vertices[face[0]]).cross(tri.vertices[face[2]] - tri.vertices[face[0]]);
    if (!(cross.norm() > 0))
      throw InputError(file, "triangle " + std::to_string(f) + " (of the triangulated surface) has no area");
  }
  if (!orientFacesConsistently(tri)) throw InputError(file, "the surface is not orientable");
  const MeshTopology topology(tri, file);
  {
    const int components = topology.numComponents();
    const auto loops = topology.boundaryLoops();
    const int euler = topology.eulerCharacteristic();
    if (components != 1 || loops.size() != 1 || euler != 1) {
      std::ostringstream why;
      why << "a curvature-line network needs a connected disk-like surface (one boundary loop, Euler "
             "characteristic 1); this one has "
          << components << " component(s), " << loops.size() << " boundary loop(s), Euler characteristic " << euler;
      throw InputError(file, why.str());
    }
  }
  const int numV = tri.numVertices(), numF = tri.numFaces();
  const double diagonal = boundingBoxDiagonal(tri.vertices);

  // 1. Principal directions.
  logMessage(log, LogLevel::Info,
             "network: principal curvatures at " + std::to_string(numV) + " vertices (jet fitting)");
  const std::vector<PrincipalCurvatures> curvatures = principalCurvatures(tri, options.curvature);
  result.umbilicRegions = umbilicRegions(tri, curvatures, result.umbilicVertices);
  for (const auto& c : curvatures) result.unfittedVertices += c.fitted ? 0 : 1;
  logMessage(log, LogLevel::Info,
             "network: curvatures done (" + format(seconds(start)) + " s); smoothing the direction field on " +
                 std::to_string(numF) + " triangles");

  std::vector<TriangleFrame> frames(numF);
  double edgeSum = 0;
  for (int f = 0; f < numF; ++f) {
    frames[f] = triangleFrame(tri, f);
    for (int i = 0; i < 3; ++i)
      edgeSum += (tri.vertices[tri.faces[f][(i + 1) % 3]] - tri.vertices[tri.faces[f][i]]).norm();
  }
  const double meanEdge = edgeSum / (3.0 * numF);

  // 2. Smooth line field, doubled angles z_f ∈ R² per triangle.
  // Data: the anisotropy-weighted mean of the doubled vertex directions projected into the triangle.
  std::vector<Vector2d> data(numF, Vector2d::Zero());
  std::vector<double> confidence(numF, 0.0);
  for (int f = 0; f < numF; ++f) {
    Vector2d sum = Vector2d::Zero();
    for (int v : tri.faces[f]) {
      const PrincipalCurvatures& c = curvatures[v];
      if (!c.fitted) continue;
      const double scale = std::abs(c.k1) + std::abs(c.k2);
      if (!(scale > 1e-9 / diagonal)) continue;
      const double anisotropy = (c.k1 - c.k2) / scale;
      const Vector3d d = c.d1 - frames[f].normal.dot(c.d1) * frames[f].normal;
      if (d.squaredNorm() < 1e-12) continue;
      const double theta = angleIn(frames[f], d);
      sum += anisotropy * Vector2d(std::cos(2 * theta), std::sin(2 * theta));
    }
    sum /= 3.0;
    confidence[f] = sum.norm();
    data[f] = confidence[f] > 0 ? Vector2d(sum / confidence[f]) : Vector2d::Zero();
  }
  // A weak global prior (the first principal axis of the vertex cloud) so that regions without any
  // anisotropy (planes, spheres) still get a definite field.
  Vector3d axis = Vector3d::UnitX();
  {
    Vector3d mean = Vector3d::Zero();
    for (const auto& p : tri.vertices) mean += p;
    mean /= numV;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (const auto& p : tri.vertices) covariance += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
    axis = eigen.eigenvectors().col(2);
  }
  const double smoothing = std::max(options.smoothingRings, 0.5) * meanEdge;
  {
    std::vector<Triplet> triplets;
    std::vector<double> rhs;
    int row = 0;
    // Smoothness across interior edges: z_f − R(2(α_f − α_g)) z_g.
    for (int e = 0; e < topology.numEdges(); ++e) {
      const int h = 2 * e, f = topology.face(h), g = topology.face(h ^ 1);
      if (f < 0 || g < 0) continue;
      const Vector3d edge = tri.vertices[topology.target(h)] - tri.vertices[topology.origin(h)];
      const double rotation = 2.0 * (angleIn(frames[f], edge) - angleIn(frames[g], edge));
      const double c = std::cos(rotation), s = std::sin(rotation);
      triplets.emplace_back(row, 2 * f, 1.0);
      triplets.emplace_back(row, 2 * g, -c);
      triplets.emplace_back(row, 2 * g + 1, s);
      triplets.emplace_back(row + 1, 2 * f + 1, 1.0);
      triplets.emplace_back(row + 1, 2 * g, -s);
      triplets.emplace_back(row + 1, 2 * g + 1, -c);
      rhs.push_back(0);
      rhs.push_back(0);
      row += 2;
    }
    // Data and prior, weighted by area / smoothing² (a smoothing length independent of resolution).
    for (int f = 0; f < numF; ++f) {
      const double base = frames[f].area / (smoothing * smoothing);
      const Vector3d a = axis - frames[f].normal.dot(axis) * frames[f].normal;
      const double priorAngle = angleIn(frames[f], a);
      const Vector2d prior(std::cos(2 * priorAngle), std::sin(2 * priorAngle));
      const double weights[2] = {std::sqrt(base * confidence[f]), std::sqrt(base * 1e-4)};
      const Vector2d targets[2] = {data[f], a.squaredNorm() > 1e-12 ? prior : Vector2d::Zero()};
      for (int k = 0; k < 2; ++k) {
        if (weights[k] == 0) continue;
        triplets.emplace_back(row, 2 * f, weights[k]);
        triplets.emplace_back(row + 1, 2 * f + 1, weights[k]);
        rhs.push_back(weights[k] * targets[k].x());
        rhs.push_back(weights[k] * targets[k].y());
        row += 2;
      }
    }
    SparseMatrix a(row, 2 * numF);
    a.setFromTriplets(triplets.begin(), triplets.end());
    const Eigen::VectorXd z =
        solveLeastSquares(a, Eigen::Map<const Eigen::VectorXd>(rhs.data(), row), "direction field");
    result.fieldD1.resize(numF);
    result.fieldConfidence.resize(numF);
    for (int f = 0; f < numF; ++f) {
      const double theta = 0.5 * std::atan2(z[2 * f + 1], z[2 * f]);
      result.fieldD1[f] = std::cos(theta) * frames[f].e1 + std::sin(theta) * frames[f].e2;
      result.fieldConfidence[f] = std::min(1.0, std::hypot(z[2 * f], z[2 * f + 1]));
    }
  }

  // 3. Combing along a maximum spanning tree of the triangles (Prim), an edge weighing the
  // unambiguity of its sign decision, |d1_f · d1_g|, times the smaller confidence: signs are
  // carried through well-defined, nearly parallel directions first, and decided across umbilic
  // regions and singularities last.
  {
    std::vector<char> done(numF, 0);
    struct Item {
      double weight;
      int face, from;
      bool operator<(const Item& other) const { return weight < other.weight; }
    };
    std::priority_queue<Item> queue;
    auto pushNeighbours = [&](int f) {
      const int h0 = topology.faceHalfedge(f);
      int h = h0;
      do {
        const int g = topology.face(h ^ 1);
        if (g >= 0 && !done[g]) {
          const double weight = std::abs(result.fieldD1[g].dot(result.fieldD1[f])) *
                                std::min(result.fieldConfidence[f], result.fieldConfidence[g]);
          queue.push({weight, g, f});
        }
        h = topology.next(h);
      } while (h != h0);
    };
    const int seed = static_cast<int>(std::max_element(result.fieldConfidence.begin(), result.fieldConfidence.end()) -
                                      result.fieldConfidence.begin());
    done[seed] = 1;
    pushNeighbours(seed);
    while (!queue.empty()) {
      const Item item = queue.top();
      queue.pop();
      if (done[item.face]) continue;
      if (result.fieldD1[item.face].dot(result.fieldD1[item.from]) < 0) result.fieldD1[item.face] *= -1.0;
      done[item.face] = 1;
      pushNeighbours(item.face);
    }
    for (int e = 0; e < topology.numEdges(); ++e) {
      const int f = topology.face(2 * e), g = topology.face(2 * e + 1);
      if (f >= 0 && g >= 0 && result.fieldD1[f].dot(result.fieldD1[g]) < 0) ++result.combingSeams;
    }
  }

  // 4. Level-set functions u (∇u ∥ d1) and v (∇v ∥ d2 = n × d1).
  auto solveFunction = [&](bool second) {
    std::vector<Triplet> triplets;
    std::vector<double> rhs;
    int row = 0;
    double areaSum = 0;
    for (int f = 0; f < numF; ++f) {
      const Vector3d d1 = result.fieldD1[f];
      const Vector3d d2 = frames[f].normal.cross(d1);
      const Vector3d along = second ? d2 : d1, across = second ? Vector3d(-d1) : d2;
      const double w = std::sqrt(frames[f].area);
      const double ws = std::sqrt(frames[f].area * options.speedWeight);
      for (int i = 0; i < 3; ++i) {
        triplets.emplace_back(row, tri.faces[f][i], w * frames[f].hatGradient[i].dot(across));
        triplets.emplace_back(row + 1, tri.faces[f][i], ws * frames[f].hatGradient[i].dot(along));
      }
      rhs.push_back(0);
      rhs.push_back(ws);
      row += 2;
      areaSum += frames[f].area;
    }
    // Gauge: u(first vertex) = 0 (the functions are defined up to a constant).
    triplets.emplace_back(row, 0, std::sqrt(areaSum / numF));
    rhs.push_back(0);
    ++row;
    SparseMatrix a(row, numV);
    a.setFromTriplets(triplets.begin(), triplets.end());
    return solveLeastSquares(a, Eigen::Map<const Eigen::VectorXd>(rhs.data(), row),
                             second ? "v level-set" : "u level-set");
  };
  logMessage(log, LogLevel::Info,
             "network: direction field smoothed over " + format(smoothing) + " (mesh units) (" +
                 format(seconds(start)) + " s); solving the two level-set functions");
  const Eigen::VectorXd u = solveFunction(false);
  const Eigen::VectorXd v = solveFunction(true);
  result.triangles = tri;
  result.surfaceUV.resize(numV);
  for (int i = 0; i < numV; ++i) result.surfaceUV[i] = Vector2d(u[i], v[i]);

  // 5. The grid.
  Vector2d lo = result.surfaceUV[0], hi = result.surfaceUV[0];
  for (const auto& p : result.surfaceUV) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vector2d extent = hi - lo;
  if (!(extent.minCoeff() > 0))
    throw InputError(file, "the curvature-line parameterization of the surface is degenerate");
  if (options.spacing > 0) {
    result.du = result.dv = options.spacing;
    result.gridCols = std::max(1, static_cast<int>(std::ceil(extent.x() / options.spacing)));
    result.gridRows = std::max(1, static_cast<int>(std::ceil(extent.y() / options.spacing)));
    const long long points = (result.gridCols + 1LL) * (result.gridRows + 1LL);
    if (!(extent.x() / options.spacing < 1e8 && extent.y() / options.spacing < 1e8) || points > options.maxGridPoints)
      throw InputError(file, "spacing " + format(options.spacing) + " is far too small for this surface (extent " +
                                 format(extent.x()) + " × " + format(extent.y()) + "): at most " +
                                 std::to_string(options.maxGridPoints) + " grid points");
    const Vector2d centre = 0.5 * (lo + hi);
    result.u0 = centre.x() - 0.5 * result.gridCols * result.du;
    result.v0 = centre.y() - 0.5 * result.gridRows * result.dv;
  } else {
    result.gridCols = options.cols;
    result.gridRows = options.rows;
    if ((result.gridCols + 1LL) * (result.gridRows + 1LL) > options.maxGridPoints)
      throw std::invalid_argument("network options: rows × cols exceeds " + std::to_string(options.maxGridPoints) +
                                  " grid points");
    result.du = extent.x() / result.gridCols;
    result.dv = extent.y() / result.gridRows;
    result.u0 = lo.x();
    result.v0 = lo.y();
  }
  // Triangles with an inverted or degenerate (u, v) image (folds: singular directions, umbilics),
  // and the largest edge-connected region of the others by area: the domain of the network (the
  // (u, v) images of separate regions could overlap).
  std::vector<char> usable(numF, 0);
  for (int f = 0; f < numF; ++f) {
    const auto& face = tri.faces[f];
    const Vector2d a = result.surfaceUV[face[0]], b = result.surfaceUV[face[1]], c = result.surfaceUV[face[2]];
    const double area2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    const double scale = (b - a).squaredNorm() + (c - a).squaredNorm();
    usable[f] = area2 > 1e-12 * scale;
    result.flippedTriangles += !usable[f];
  }
  {
    std::vector<int> region(numF, -1);
    std::vector<double> regionArea;
    double totalArea = 0;
    for (int f = 0; f < numF; ++f) totalArea += frames[f].area;
    for (int f = 0; f < numF; ++f) {
      if (!usable[f] || region[f] >= 0) continue;
      const int id = static_cast<int>(regionArea.size());
      regionArea.push_back(0);
      std::vector<int> stack{f};
      region[f] = id;
      while (!stack.empty()) {
        const int g = stack.back();
        stack.pop_back();
        regionArea[id] += frames[g].area;
        const int h0 = topology.faceHalfedge(g);
        int h = h0;
        do {
          const int k = topology.face(h ^ 1);
          if (k >= 0 && usable[k] && region[k] < 0) {
            region[k] = id;
            stack.push_back(k);
          }
          h = topology.next(h);
        } while (h != h0);
      }
    }
    if (regionArea.empty()) throw InputError(file, "the curvature-line parameterization folds everywhere");
    const int largest = static_cast<int>(std::max_element(regionArea.begin(), regionArea.end()) - regionArea.begin());
    for (int f = 0; f < numF; ++f) usable[f] = region[f] == largest;
    result.domainAreaFraction = regionArea[largest] / totalArea;
  }
  // Locate the half-step grid (vertices, edge midpoints and cell centres) triangle by triangle.
  const int halfCols = 2 * result.gridCols + 1, halfRows = 2 * result.gridRows + 1;
  std::vector<int> located(static_cast<size_t>(halfCols) * halfRows, -1);
  std::vector<Vector3d> position(located.size());
  for (int f = 0; f < numF; ++f) {
    if (!usable[f]) continue;
    const auto& face = tri.faces[f];
    const Vector2d a = result.surfaceUV[face[0]], b = result.surfaceUV[face[1]], c = result.surfaceUV[face[2]];
    const double area2 = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    const Vector2d fmin = a.cwiseMin(b).cwiseMin(c), fmax = a.cwiseMax(b).cwiseMax(c);
    const int i0 = std::max(0, static_cast<int>(std::ceil((fmin.x() - result.u0) / (0.5 * result.du))));
    const int i1 = std::min(halfCols - 1, static_cast<int>(std::floor((fmax.x() - result.u0) / (0.5 * result.du))));
    const int j0 = std::max(0, static_cast<int>(std::ceil((fmin.y() - result.v0) / (0.5 * result.dv))));
    const int j1 = std::min(halfRows - 1, static_cast<int>(std::floor((fmax.y() - result.v0) / (0.5 * result.dv))));
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const size_t k = static_cast<size_t>(j) * halfCols + i;
        if (located[k] >= 0) continue;
        const Vector2d p(result.u0 + 0.5 * i * result.du, result.v0 + 0.5 * j * result.dv);
        const double l1 = ((p - a).x() * (c - a).y() - (p - a).y() * (c - a).x()) / area2;
        const double l2 = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / area2;
        const double l0 = 1.0 - l1 - l2;
        const double eps = -1e-12;
        if (l0 < eps || l1 < eps || l2 < eps) continue;
        located[k] = f;
        position[k] = l0 * tri.vertices[face[0]] + l1 * tri.vertices[face[1]] + l2 * tri.vertices[face[2]];
      }
  }
  auto isLocated = [&](int hi_, int hj) { return located[static_cast<size_t>(hj) * halfCols + hi_] >= 0; };
  // The median half step in 3D (the spacing check of the cells).
  auto pointAt = [&](int hi_, int hj) -> const Vector3d& { return position[static_cast<size_t>(hj) * halfCols + hi_]; };
  double medianStep = 0;
  {
    std::vector<double> steps;
    for (int hj = 0; hj < halfRows; ++hj)
      for (int hi_ = 0; hi_ < halfCols; ++hi_) {
        if (!isLocated(hi_, hj)) continue;
        if (hi_ + 1 < halfCols && isLocated(hi_ + 1, hj))
          steps.push_back((pointAt(hi_ + 1, hj) - pointAt(hi_, hj)).norm());
        if (hj + 1 < halfRows && isLocated(hi_, hj + 1))
          steps.push_back((pointAt(hi_, hj + 1) - pointAt(hi_, hj)).norm());
      }
    if (!steps.empty()) {
      std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
      medianStep = steps[steps.size() / 2];
    }
  }
  // The boundary of the domain in (u, v): sides of domain triangles whose neighbour is missing
  // (∂Φ) or outside the domain (a fold), bucketed by grid cell for closest-point queries.
  struct BoundarySide {
    int a, b;       // vertices of Φ
    bool ofSurface; // on ∂Φ (not on the rim of a folded region)
  };
  std::vector<BoundarySide> sides;
  for (int f = 0; f < numF; ++f) {
    if (!usable[f]) continue;
    const int h0 = topology.faceHalfedge(f);
    int h = h0;
    do {
      const int g = topology.face(h ^ 1);
      if (g < 0 || !usable[g]) sides.push_back({topology.origin(h), topology.target(h), g < 0});
      h = topology.next(h);
    } while (h != h0);
  }
  const int cols = result.gridCols, rows = result.gridRows;
  const double cellDiagonal = std::hypot(result.du, result.dv);
  const double step = std::min(result.du, result.dv);
  std::vector<std::vector<int>> sideBuckets(static_cast<size_t>(cols) * rows);
  if (options.boundaryCells)
    for (int s = 0; s < static_cast<int>(sides.size()); ++s) {
      const Vector2d a = result.surfaceUV[sides[s].a], b = result.surfaceUV[sides[s].b];
      const Vector2d lo2 = a.cwiseMin(b).array() - cellDiagonal, hi2 = a.cwiseMax(b).array() + cellDiagonal;
      const int i0 = std::max(0, static_cast<int>(std::floor((lo2.x() - result.u0) / result.du)));
      const int i1 = std::min(cols - 1, static_cast<int>(std::floor((hi2.x() - result.u0) / result.du)));
      const int j0 = std::max(0, static_cast<int>(std::floor((lo2.y() - result.v0) / result.dv)));
      const int j1 = std::min(rows - 1, static_cast<int>(std::floor((hi2.y() - result.v0) / result.dv)));
      for (int j = j0; j <= j1; ++j)
        for (int i = i0; i <= i1; ++i) sideBuckets[static_cast<size_t>(j) * cols + i].push_back(s);
    }
  // Closest point of the domain boundary to grid vertex (i, j), among the sides within a cell
  // diagonal of it (all of them are in the bucket of a cell that contains the vertex).
  struct BoundaryPoint {
    double distance = std::numeric_limits<double>::infinity();
    Vector2d uv = Vector2d::Zero();
    Vector3d point = Vector3d::Zero();
    bool ofSurface = false;
  };
  auto closestBoundary = [&](int i, int j) {
    BoundaryPoint best;
    const Vector2d p(result.u0 + i * result.du, result.v0 + j * result.dv);
    for (int s : sideBuckets[static_cast<size_t>(std::min(j, rows - 1)) * cols + std::min(i, cols - 1)]) {
      const Vector2d a = result.surfaceUV[sides[s].a], b = result.surfaceUV[sides[s].b];
      const Vector2d ab = b - a;
      const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      const Vector2d q = a + t * ab;
      const double d = (p - q).norm();
      if (d < best.distance) {
        best.distance = d;
        best.uv = q;
        best.point = (1 - t) * tri.vertices[sides[s].a] + t * tri.vertices[sides[s].b];
        best.ofSurface = sides[s].ofSurface;
      }
    }
    return best;
  };
  // Grid vertices: interior (on the domain, farther than boundarySnap steps from its boundary) or
  // moved to the closest point of the boundary (outside the domain, or inside but close to it).
  const size_t numGridVertices = static_cast<size_t>(cols + 1) * (rows + 1);
  std::vector<char> interior(numGridVertices, 0);
  std::vector<BoundaryPoint> moved(numGridVertices);
  auto gridVertex = [&](int i, int j) { return static_cast<size_t>(j) * (cols + 1) + i; };
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i <= cols; ++i) {
      const size_t k = gridVertex(i, j);
      const bool onDomain = isLocated(2 * i, 2 * j);
      if (!options.boundaryCells) {
        interior[k] = onDomain;
        continue;
      }
      moved[k] = closestBoundary(i, j);
      interior[k] = onDomain && moved[k].distance >= options.boundarySnap * step;
    }
  std::vector<char> cell(static_cast<size_t>(cols) * rows, 0);
  auto cellAt = [&](int i, int j) -> char& { return cell[static_cast<size_t>(j) * cols + i]; };
  auto hasCell = [&](int i, int j) { return i >= 0 && j >= 0 && i < cols && j < rows && cellAt(i, j); };
  auto cornerUV = [&](int i, int j) -> Vector2d {
    const size_t k = gridVertex(i, j);
    return interior[k] ? Vector2d(result.u0 + i * result.du, result.v0 + j * result.dv) : moved[k].uv;
  };
  auto cornerPoint = [&](int i, int j) -> Vector3d {
    const size_t k = gridVertex(i, j);
    return interior[k] ? pointAt(2 * i, 2 * j) : moved[k].point;
  };
  const double minAngle = options.minBoundaryCellAngle * M_PI / 180.0;
  int complete = 0, boundaryCandidates = 0;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      const int ci[4] = {i, i + 1, i + 1, i}, cj[4] = {j, j, j + 1, j + 1};
      int inside = 0;
      for (int k = 0; k < 4; ++k) inside += interior[gridVertex(ci[k], cj[k])];
      if (inside == 0 || (inside < 4 && !options.boundaryCells)) continue;
      bool all = true;
      if (inside == 4) {
        // A whole cell: its 3 × 3 half-step points all on Φ, with consistent 3D spacing (a half
        // step at most 4 median half steps: points of one cell located on separate sheets of an
        // overlapping (u, v) image are far apart in space).
        for (int dj = 0; dj <= 2 && all; ++dj)
          for (int di = 0; di <= 2 && all; ++di) all = isLocated(2 * i + di, 2 * j + dj);
        for (int dj = 0; dj <= 2 && all; ++dj)
          for (int di = 0; di <= 2 && all; ++di) {
            const Vector3d& p = pointAt(2 * i + di, 2 * j + dj);
            if (di < 2 && (pointAt(2 * i + di + 1, 2 * j + dj) - p).norm() > 4 * medianStep) all = false;
            if (dj < 2 && (pointAt(2 * i + di, 2 * j + dj + 1) - p).norm() > 4 * medianStep) all = false;
          }
        complete += all;
      } else {
        // A cell cut by the boundary, its outer corners moved onto the boundary: kept if it stays
        // a convex quad in (u, v) with corner angles in [minAngle, 180° − minAngle], sides at least
        // a fifth of a step, and 3D sides like those of whole cells.
        ++boundaryCandidates;
        Vector2d q[4];
        for (int k = 0; k < 4; ++k) {
          const size_t g = gridVertex(ci[k], cj[k]);
          if (!interior[g] && !std::isfinite(moved[g].distance)) all = false;
          q[k] = cornerUV(ci[k], cj[k]);
        }
        for (int k = 0; k < 4 && all; ++k) {
          const Vector2d e0 = q[(k + 1) % 4] - q[k], e1 = q[(k + 3) % 4] - q[k];
          if (e0.norm() < 0.2 * step) {
            all = false;
            break;
          }
          const double cross = e0.x() * e1.y() - e0.y() * e1.x();
          const double angle = std::atan2(cross, e0.dot(e1));
          if (!(angle >= minAngle && angle <= M_PI - minAngle)) all = false;
          if ((cornerPoint(ci[(k + 1) % 4], cj[(k + 1) % 4]) - cornerPoint(ci[k], cj[k])).norm() > 8 * medianStep)
            all = false;
        }
      }
      cellAt(i, j) = all;
    }
  // Pinched corners: a grid vertex whose present cells are two diagonal ones only.
  for (bool changed = true; changed;) {
    changed = false;
    for (int j = 0; j <= rows; ++j)
      for (int i = 0; i <= cols; ++i) {
        const bool c00 = hasCell(i - 1, j - 1), c10 = hasCell(i, j - 1), c01 = hasCell(i - 1, j), c11 = hasCell(i, j);
        if (c00 && c11 && !c10 && !c01) {
          cellAt(i, j) = 0;
          changed = true;
        } else if (c10 && c01 && !c00 && !c11) {
          cellAt(i, j - 1) = 0;
          changed = true;
        }
      }
  }
  // The largest edge-connected component of cells.
  std::vector<int> component(cell.size(), -1);
  int best = -1, bestSize = 0, numComponents = 0;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i) {
      if (!cellAt(i, j) || component[static_cast<size_t>(j) * cols + i] >= 0) continue;
      const int id = numComponents++;
      int size = 0;
      std::vector<std::pair<int, int>> stack{{i, j}};
      component[static_cast<size_t>(j) * cols + i] = id;
      while (!stack.empty()) {
        const auto [ci, cj] = stack.back();
        stack.pop_back();
        ++size;
        const int ni[4] = {ci + 1, ci - 1, ci, ci}, nj[4] = {cj, cj, cj + 1, cj - 1};
        for (int k = 0; k < 4; ++k)
          if (hasCell(ni[k], nj[k]) && component[static_cast<size_t>(nj[k]) * cols + ni[k]] < 0) {
            component[static_cast<size_t>(nj[k]) * cols + ni[k]] = id;
            stack.emplace_back(ni[k], nj[k]);
          }
      }
      if (size > bestSize) {
        bestSize = size;
        best = id;
      }
    }
  if (bestSize == 0) {
    std::ostringstream why;
    why << "the curvature-line network is empty: a grid of " << cols << " × " << rows << " cells of "
        << format(result.du) << " × " << format(result.dv) << " has no usable cell on the surface (extent "
        << format(extent.x()) << " × " << format(extent.y()) << "); use a smaller spacing or more rows and cols";
    throw InputError(file, why.str());
  }
  // The mesh.
  std::vector<int> vertexIndex(numGridVertices, -1);
  auto vertexAt = [&](int i, int j) {
    const size_t k = gridVertex(i, j);
    int& index = vertexIndex[k];
    if (index < 0) {
      index = result.quads.numVertices();
      result.quads.vertices.push_back(cornerPoint(i, j));
      result.parameters.push_back(cornerUV(i, j));
      result.gridIndex.emplace_back(i, j);
      result.onSurfaceBoundary.push_back(!interior[k] && moved[k].ofSurface);
      result.onFoldBoundary.push_back(!interior[k] && !moved[k].ofSurface);
    }
    return index;
  };
  int boundaryCells = 0;
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < cols; ++i)
      if (cellAt(i, j) && component[static_cast<size_t>(j) * cols + i] == best) {
        result.quads.faces.push_back({vertexAt(i, j), vertexAt(i + 1, j), vertexAt(i + 1, j + 1), vertexAt(i, j + 1)});
        boundaryCells += !(interior[gridVertex(i, j)] && interior[gridVertex(i + 1, j)] &&
                           interior[gridVertex(i + 1, j + 1)] && interior[gridVertex(i, j + 1)]);
      }
  result.boundaryQuads = boundaryCells;
  result.droppedQuads = complete - (result.quads.numFaces() - boundaryCells);
  result.droppedBoundaryQuads = boundaryCandidates - boundaryCells;

  // Angle of each network edge against the field at its midpoint (u-edges follow d1, v-edges d2);
  // edges with a corner moved onto the boundary follow the boundary and are not counted.
  double angleSum = 0;
  int angleEdges = 0;
  std::vector<std::pair<int, int>> edges;
  for (const auto& quad : result.quads.faces)
    for (int k = 0; k < 4; ++k) edges.emplace_back(std::minmax(quad[k], quad[(k + 1) % 4]));
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  for (const auto& [a, b] : edges) {
    if (result.onSurfaceBoundary[a] || result.onFoldBoundary[a] || result.onSurfaceBoundary[b] ||
        result.onFoldBoundary[b])
      continue;
    const Eigen::Vector2i ga = result.gridIndex[a], gb = result.gridIndex[b];
    const bool alongU = ga.y() == gb.y();
    const int f = located[static_cast<size_t>(ga.y() + gb.y()) * halfCols + (ga.x() + gb.x())]; // the midpoint
    if (f < 0) continue;
    const Vector3d d1 = result.fieldD1[f];
    const Vector3d expected = alongU ? d1 : Vector3d(frames[f].normal.cross(d1));
    Vector3d chord = result.quads.vertices[b] - result.quads.vertices[a];
    chord -= frames[f].normal.dot(chord) * frames[f].normal;
    const double angle = std::atan2(chord.cross(expected).norm(), std::abs(chord.dot(expected))) * 180.0 / M_PI;
    angleSum += angle;
    ++angleEdges;
    result.maxAngleError = std::max(result.maxAngleError, angle);
  }
  result.meanAngleError = angleEdges == 0 ? 0.0 : angleSum / angleEdges;
  {
    double surfaceArea = 0, quadArea = 0;
    for (int f = 0; f < numF; ++f) surfaceArea += frames[f].area;
    const auto& q = result.quads.vertices;
    auto triangle = [&](int a, int b, int c) { return 0.5 * (q[b] - q[a]).cross(q[c] - q[a]).norm(); };
    for (const auto& face : result.quads.faces)
      quadArea += 0.5 * (triangle(face[0], face[1], face[2]) + triangle(face[0], face[2], face[3]) +
                         triangle(face[1], face[2], face[3]) + triangle(face[1], face[3], face[0]));
    result.quadAreaFraction = surfaceArea > 0 ? quadArea / surfaceArea : 0.0;
    result.coveredAreaFraction =
        surfaceArea > 0 ? coveredArea(tri, result.surfaceUV, usable, frames, result) / surfaceArea : 0.0;
  }
  result.uncoveredByFolds = std::max(0.0, 1.0 - result.domainAreaFraction);
  result.uncoveredInDomain = std::max(0.0, result.domainAreaFraction - result.coveredAreaFraction);
  // Which umbilic regions lie under the network (point in a quad's (u, v) image, on a domain triangle).
  if (!result.umbilicRegions.empty()) {
    std::vector<char> inDomain(numV, 0);
    for (int f = 0; f < numF; ++f)
      if (usable[f])
        for (int v : tri.faces[f]) inDomain[v] = 1;
    std::vector<std::vector<int>> quadBuckets(static_cast<size_t>(cols) * rows);
    auto cellOf = [&](const Vector2d& p) {
      return Eigen::Vector2i(std::clamp(static_cast<int>(std::floor((p.x() - result.u0) / result.du)), 0, cols - 1),
                             std::clamp(static_cast<int>(std::floor((p.y() - result.v0) / result.dv)), 0, rows - 1));
    };
    for (int q = 0; q < result.quads.numFaces(); ++q) {
      Eigen::Vector2i lo2 = cellOf(result.parameters[result.quads.faces[q][0]]), hi2 = lo2;
      for (int v : result.quads.faces[q]) {
        lo2 = lo2.cwiseMin(cellOf(result.parameters[v]));
        hi2 = hi2.cwiseMax(cellOf(result.parameters[v]));
      }
      for (int j = lo2.y(); j <= hi2.y(); ++j)
        for (int i = lo2.x(); i <= hi2.x(); ++i) quadBuckets[static_cast<size_t>(j) * cols + i].push_back(q);
    }
    auto underNetwork = [&](int v) {
      if (!inDomain[v]) return false;
      const Vector2d p = result.surfaceUV[v];
      const Eigen::Vector2i c = cellOf(p);
      for (int q : quadBuckets[static_cast<size_t>(c.y()) * cols + c.x()]) {
        bool inside = true;
        for (int k = 0; k < 4 && inside; ++k) {
          const Vector2d a = result.parameters[result.quads.faces[q][k]];
          const Vector2d b = result.parameters[result.quads.faces[q][(k + 1) % 4]];
          inside = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x() >= 0;
        }
        if (inside) return true;
      }
      return false;
    };
    for (UmbilicRegion& region : result.umbilicRegions) {
      int covered = 0;
      for (int v : region.members) covered += underNetwork(v);
      region.coveredFraction = region.members.empty() ? 0.0 : static_cast<double>(covered) / region.members.size();
    }
  }
  result.seconds = seconds(start);

  std::ostringstream summary;
  summary << "network: " << result.quads.numVertices() << " vertices, " << result.quads.numFaces() << " quads (grid "
          << cols << " × " << rows << ", step " << format(result.du) << " × " << format(result.dv) << "); "
          << format(100 * result.coveredAreaFraction) << " % of the area covered (" << result.boundaryQuads
          << " quads cut by the boundary); " << result.umbilicVertices << " umbilic vertices in "
          << result.umbilicRegions.size() << " region(s); " << result.flippedTriangles
          << " folded triangles; edges vs field: mean " << format(result.meanAngleError) << "°, max "
          << format(result.maxAngleError) << "°; " << format(result.seconds) << " s";
  logMessage(log, LogLevel::Info, summary.str());
  return result;
}

} // namespace dupin
