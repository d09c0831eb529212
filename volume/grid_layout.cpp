#include "volume/grid_layout.h"

namespace dupin {

namespace {
/// Vertices of the straight line starting with halfedge h.
std::vector<int> walk(const MeshTopology& topo, int h) {
  std::vector<int> line{topo.origin(h)};
  while (h >= 0 && static_cast<int>(line.size()) <= topo.numVertices()) {
    line.push_back(topo.target(h));
    h = straightContinuation(topo, h);
  }
  return line;
}
} // namespace

int straightContinuation(const MeshTopology& topo, int h) {
  const int w = topo.target(h);
  const auto& fan = topo.fan(w);
  const int pos = topo.fanPosition(w, topo.twin(h));
  if (pos < 0) return -1;
  if (!topo.isBoundaryVertex(w)) return fan.size() == 4 ? fan[(pos + 2) % 4] : -1;
  if (fan.size() == 3 && (pos == 0 || pos == 2)) return fan[2 - pos];
  return -1;
}

std::optional<GridLayout> detectGrid(const MeshTopology& topo) {
  if (topo.numComponents() != 1 || topo.boundaryLoops().size() != 1) return std::nullopt;
  int corner = -1;
  for (int v = 0; v < topo.numVertices(); ++v) {
    const int val = topo.valence(v);
    if (topo.isBoundaryVertex(v) ? (val != 2 && val != 3) : val != 4) return std::nullopt;
    if (topo.isBoundaryVertex(v) && val == 2 && corner < 0) corner = v;
  }
  if (corner < 0) return std::nullopt;
  const std::vector<int> row = walk(topo, topo.fan(corner)[0]);
  GridLayout g;
  g.m = static_cast<int>(row.size()) - 1;
  std::vector<std::vector<int>> columns;
  for (size_t i = 0; i < row.size(); ++i) {
    const int v = row[i];
    const auto& fan = topo.fan(v);
    int h = -1;
    if (i == 0)
      h = fan[1];
    else if (i + 1 == row.size())
      h = fan[0] == topo.findHalfedge(v, row[i - 1]) ? fan[1] : fan[0];
    else
      h = fan.size() == 3 ? fan[1] : -1;
    if (h < 0) return std::nullopt;
    columns.push_back(walk(topo, h));
    if (columns.back().size() != columns.front().size()) return std::nullopt;
  }
  g.n = static_cast<int>(columns.front().size()) - 1;
  if (g.m < 1 || g.n < 1 || (g.m + 1) * (g.n + 1) != topo.numVertices() || g.m * g.n != topo.numFaces())
    return std::nullopt;
  g.vertexOf.assign((g.m + 1) * (g.n + 1), -1);
  std::vector<char> used(topo.numVertices(), 0);
  for (int i = 0; i <= g.m; ++i)
    for (int j = 0; j <= g.n; ++j) {
      const int v = columns[i][j];
      if (used[v]) return std::nullopt;
      used[v] = 1;
      g.vertexOf[i + (g.m + 1) * j] = v;
    }
  // neighbours in the grid must be mesh edges
  for (int i = 0; i <= g.m; ++i)
    for (int j = 0; j <= g.n; ++j) {
      if (i < g.m && topo.findHalfedge(g.vertex(i, j), g.vertex(i + 1, j)) < 0) return std::nullopt;
      if (j < g.n && topo.findHalfedge(g.vertex(i, j), g.vertex(i, j + 1)) < 0) return std::nullopt;
    }
  return g;
}

} // namespace dupin
