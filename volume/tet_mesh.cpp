#include "volume/tet_mesh.h"

#include "common/error.h"
#include "volume/self_intersection.h"
#include "volume/tessellation.h"

#include <tetgen.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cmath>
#include <string>
#include <vector>

namespace dupin {

namespace {

using Clock = std::chrono::steady_clock;

/// Letters of TetGen switches accepted from a design (numbers use digits, '.', 'e', '-', '+', '/').
constexpr const char* kAllowedSwitchChars = "pqaYTSOMAzQ0123456789.e-+/";

std::string checkedSwitches(const TetMeshOptions& options) {
  std::string s = options.switches;
  if (!s.empty() && s[0] == '-') s.erase(0, 1);
  const std::string allowed = kAllowedSwitchChars;
  for (char c : s)
    if (allowed.find(c) == std::string::npos)
      throw InputError("", "TetGen switches \"" + options.switches + "\": '" + std::string(1, c) +
                               "' is not accepted (allowed: p, q, a, Y, T, S, O, M, A with their numbers)");
  if (s.find('p') == std::string::npos)
    throw InputError("", "TetGen switches \"" + options.switches + "\" must contain 'p' (mesh the cell faces)");
  if (s.find('A') == std::string::npos) s += 'A'; // region attributes: the cell of every tet
  if (options.maxVolume > 0.0) s += 'a';          // per-region volume bounds (regionlist)
  return s + "zQ";
}

std::string tetgenErrorMeaning(int code) {
  switch (code) {
  case 1:
    return "out of memory";
  case 2:
    return "internal error";
  case 3:
    return "self-intersection detected";
  case 4:
    return "very small input feature size (try a larger subdivision or the T switch)";
  case 5:
    return "two very close input facets (try the Y switch)";
  case 10:
    return "input error";
  default:
    return "unknown error";
  }
}

std::string cellName(const VolumeStructure& vol, int cell) {
  return "cell " + std::to_string(cell) + " (layer " + std::to_string(cell / vol.numBaseFaces() + 1) + ", CAS face " +
         std::to_string(cell % vol.numBaseFaces()) + ")";
}

} // namespace

double tetSignedVolume(const TetMesh& mesh, int t) {
  const auto& q = mesh.tets[t];
  const Eigen::Vector3d& a = mesh.vertices[q[0]];
  return (mesh.vertices[q[1]] - a).dot((mesh.vertices[q[2]] - a).cross(mesh.vertices[q[3]] - a)) / 6.0;
}

double tetVolume(const TetMesh& mesh) {
  double v = 0.0;
  for (int t = 0; t < mesh.numTets(); ++t) v += tetSignedVolume(mesh, t);
  return v;
}

int invertedTets(const TetMesh& mesh) {
  int n = 0;
  for (int t = 0; t < mesh.numTets(); ++t)
    if (!(tetSignedVolume(mesh, t) > 0.0)) ++n;
  return n;
}

TetMesh tetrahedralizeShell(const VolumeStructure& vol, const TetMeshOptions& options, const LogFn& log) {
  if (options.subdivisions < 1) throw InputError("", "tet mesh subdivisions must be at least 1");
  if (!(options.maxVolume >= 0.0) || !std::isfinite(options.maxVolume))
    throw InputError("", "tet mesh maximum volume must be >= 0 (0 = none)");
  std::string switches = checkedSwitches(options);
  const auto t0 = Clock::now();

  TriangleMesh plc = tessellateCellFaces(vol, Subdivisions{options.subdivisions, options.subdivisions});
  const double diagonal = boundingBoxDiagonal(plc.vertices);
  const int welded = weldCoincidentVertices(plc, 1e-12 * diagonal);
  if (welded > 0)
    logMessage(log, LogLevel::Warning, "tet mesh: welded " + std::to_string(welded) + " coincident points");
  const auto intersections = findSelfIntersections(plc, 3);
  if (!intersections.empty()) {
    std::string where;
    for (const auto& pr : intersections) {
      if (!where.empty()) where += "; ";
      where += pr[0] == pr[1]
                   ? "a degenerate face triangle of " + cellName(vol, plc.triangleCell[pr[0]])
                   : cellName(vol, plc.triangleCell[pr[0]]) + " and " + cellName(vol, plc.triangleCell[pr[1]]);
    }
    throw InputError("", "the cell faces intersect each other (" + where +
                             "): a layer folds back or cells overlap (e.g. a layer thicker than the radius of "
                             "curvature of the CAS on its normal side); cannot tetrahedralize");
  }
  logMessage(log, LogLevel::Debug,
             "tet mesh: " + std::to_string(plc.numTriangles()) + " facets, " + std::to_string(plc.numVertices()) +
                 " points, no self-intersection");

  // tetgenio frees its arrays with delete[]; fill it with new[]'d arrays only.
  tetgenio in, out;
  in.firstnumber = 0;
  in.numberofpoints = plc.numVertices();
  in.pointlist = new REAL[3 * static_cast<size_t>(plc.numVertices())];
  for (int v = 0; v < plc.numVertices(); ++v)
    for (int c = 0; c < 3; ++c) in.pointlist[3 * v + c] = plc.vertices[v][c];
  in.facetlist = new tetgenio::facet[plc.numTriangles()];
  for (int t = 0; t < plc.numTriangles(); ++t) {
    tetgenio::facet& f = in.facetlist[t];
    f.numberofpolygons = 0;
    f.polygonlist = nullptr;
    f.numberofholes = 0;
    f.holelist = nullptr;
  }
  in.numberoffacets = plc.numTriangles(); // every facet is valid for deinitialize() from here on
  for (int t = 0; t < plc.numTriangles(); ++t) {
    tetgenio::facet& f = in.facetlist[t];
    f.polygonlist = new tetgenio::polygon[1];
    f.numberofpolygons = 1;
    f.polygonlist[0].numberofvertices = 3;
    f.polygonlist[0].vertexlist = new int[3]{plc.triangles[t][0], plc.triangles[t][1], plc.triangles[t][2]};
  }
  const int numCells = static_cast<int>(vol.cells.size());
  in.numberofregions = numCells;
  in.regionlist = new REAL[5 * static_cast<size_t>(numCells)];
  for (int c = 0; c < numCells; ++c) {
    const Eigen::Vector3d seed = vol.cells[c].point(0.5, 0.5, 0.5);
    REAL* r = in.regionlist + 5 * static_cast<size_t>(c);
    r[0] = seed.x();
    r[1] = seed.y();
    r[2] = seed.z();
    r[3] = c;
    r[4] = options.maxVolume > 0.0 ? options.maxVolume : -1.0;
  }

  std::vector<char> buffer(switches.begin(), switches.end());
  buffer.push_back('\0');
  try {
    tetrahedralize(buffer.data(), &in, &out);
  } catch (int code) {
    throw ComputationError("TetGen failed with switches \"" + switches + "\": " + tetgenErrorMeaning(code) + " (code " +
                           std::to_string(code) + ")");
  }
  if (out.numberoftetrahedronattributes < 1 || out.numberofcorners < 4)
    throw ComputationError("TetGen returned no region attributes (switches \"" + switches + "\")");

  TetMesh mesh;
  const int base = out.firstnumber;
  mesh.vertices.resize(out.numberofpoints);
  for (int v = 0; v < out.numberofpoints; ++v)
    mesh.vertices[v] = Eigen::Vector3d(out.pointlist[3 * v], out.pointlist[3 * v + 1], out.pointlist[3 * v + 2]);
  mesh.tets.resize(out.numberoftetrahedra);
  mesh.tetCell.resize(out.numberoftetrahedra);
  mesh.tetLayer.resize(out.numberoftetrahedra);
  std::vector<int> tetsPerCell(numCells, 0);
  for (int t = 0; t < out.numberoftetrahedra; ++t) {
    const int* q = out.tetrahedronlist + static_cast<size_t>(t) * out.numberofcorners;
    // TetGen's corner order already has det(b - a, c - a, d - a) > 0 (checked by the tests).
    mesh.tets[t] = {q[0] - base, q[1] - base, q[2] - base, q[3] - base};
    const double attribute = out.tetrahedronattributelist[static_cast<size_t>(t) * out.numberoftetrahedronattributes];
    const int cell = static_cast<int>(std::lround(attribute));
    if (cell < 0 || cell >= numCells || std::abs(attribute - cell) > 1e-9)
      throw ComputationError("TetGen gave tet " + std::to_string(t) + " the region attribute " +
                             std::to_string(attribute) + ", which is no cell");
    mesh.tetCell[t] = cell;
    mesh.tetLayer[t] = cell / vol.numBaseFaces();
    ++tetsPerCell[cell];
  }
  for (int c = 0; c < numCells; ++c)
    if (tetsPerCell[c] == 0)
      throw ComputationError("tet mesh: " + cellName(vol, c) +
                             " got no tets (its centre seed lies outside its tessellated faces)");
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  logMessage(log, LogLevel::Info,
             "tet mesh: " + std::to_string(mesh.numTets()) + " tets, " + std::to_string(mesh.numVertices()) +
                 " points, switches \"" + switches + "\", " + std::to_string(seconds) + " s");
  return mesh;
}

} // namespace dupin
