#include "cas/panels.h"

#include "common/error.h"
#include "common/format.h"

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>

namespace dupin {

namespace {
double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Distance from s to the segment [a, b] in the plane.
double segmentDistance(const Eigen::Vector2d& s, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((s - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (s - (a + t * ab)).norm();
}

/// Even-odd rule (a crossed outline counts its two lobes as inside).
bool insideOutline(const std::array<Eigen::Vector2d, 4>& poly, const Eigen::Vector2d& s) {
  bool inside = false;
  for (int i = 0, j = 3; i < 4; j = i++) {
    const Eigen::Vector2d &a = poly[i], &b = poly[j];
    if ((a.y() > s.y()) != (b.y() > s.y()) && s.x() < a.x() + (s.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y()))
      inside = !inside;
  }
  return inside;
}

/// Maximizes f over [0,1]² from (u, v) by a compass search: the eight neighbours at distance `step`
/// (clamped to the square), moving to the best improvement, halving the step when none improves.
Eigen::Vector2d refineMaximum(const std::function<double(double, double)>& f, Eigen::Vector2d x, double& best,
                              double step) {
  static const int du[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dv[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  while (step > 1e-7) {
    Eigen::Vector2d next = x;
    double nextValue = best;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector2d y(std::clamp(x.x() + du[k] * step, 0.0, 1.0), std::clamp(x.y() + dv[k] * step, 0.0, 1.0));
      const double value = f(y.x(), y.y());
      if (value > nextValue) {
        nextValue = value;
        next = y;
      }
    }
    if (nextValue > best) {
      best = nextValue;
      x = next;
    } else {
      step *= 0.5;
    }
  }
  return x;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  return values[mid];
}
} // namespace

double distanceToPanel(const Panel& panel, const Eigen::Vector3d& point) {
  const Eigen::Vector3d p = point - panel.centroid;
  const double h = p.dot(panel.normal);
  const Eigen::Vector2d s(p.dot(panel.xAxis), p.dot(panel.yAxis));
  if (insideOutline(panel.outline, s)) return std::abs(h);
  double d = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) d = std::min(d, segmentDistance(s, panel.outline[i], panel.outline[(i + 1) % 4]));
  return std::hypot(h, d);
}

Panel makePanel(const std::array<Eigen::Vector3d, 4>& corners, const Eigen::Vector3d& up, double diagonal) {
  Panel panel;
  panel.vertices = corners;
  panel.centroid = (corners[0] + corners[1] + corners[2] + corners[3]) / 4.0;
  Eigen::Matrix<double, 4, 3> centred;
  for (int i = 0; i < 4; ++i) centred.row(i) = (corners[i] - panel.centroid).transpose();
  // Least-squares plane: the right singular vector of the smallest singular value (the SVD of the
  // centred points, not the eigenvectors of their covariance, which would square the condition).
  const Eigen::JacobiSVD<Eigen::Matrix<double, 4, 3>> svd(centred, Eigen::ComputeFullV);
  Eigen::Vector3d n = svd.matrixV().col(2).normalized();
  // Orientation: along `up`, or along the face's own turning sense (Newell) without one.
  Eigen::Vector3d ref = up;
  if (!(ref.squaredNorm() > 0.0)) {
    ref.setZero();
    for (int i = 0; i < 4; ++i) ref += corners[i].cross(corners[(i + 1) % 4]);
  }
  if (n.dot(ref) < 0.0) n = -n;
  panel.normal = n;
  for (int i = 0; i < 4; ++i)
    panel.planeDistance = std::max(panel.planeDistance, std::abs((corners[i] - panel.centroid).dot(n)));
  panel.planarity = diagonal > 0.0 ? panel.planeDistance / diagonal : panel.planeDistance;
  Eigen::Vector3d x = corners[1] - corners[0];
  x -= x.dot(n) * n;
  panel.xAxis = x.normalized();
  panel.yAxis = n.cross(panel.xAxis);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d p = corners[i] - panel.centroid;
    panel.outline[i] = Eigen::Vector2d(p.dot(panel.xAxis), p.dot(panel.yAxis));
    panel.edgeLengths[i] = (corners[(i + 1) % 4] - corners[i]).norm();
  }
  panel.diagonals = {(corners[2] - corners[0]).norm(), (corners[3] - corners[1]).norm()};
  double twiceArea = 0.0;
  for (int i = 0; i < 4; ++i) twiceArea += cross2(panel.outline[i], panel.outline[(i + 1) % 4]);
  panel.area = std::abs(twiceArea) / 2.0;
  // Crossed: the turns at the four corners do not all have the same sense.
  int positive = 0, negative = 0;
  for (int i = 0; i < 4; ++i) {
    const double turn =
        cross2(panel.outline[(i + 1) % 4] - panel.outline[i], panel.outline[(i + 2) % 4] - panel.outline[(i + 1) % 4]);
    positive += turn > 0.0;
    negative += turn < 0.0;
  }
  panel.crossed = positive > 0 && negative > 0;
  // Circle through the flat corners (algebraic least squares x² + y² + D x + E y + F = 0; exact
  // for concyclic corners).
  Eigen::Matrix<double, 4, 3> a;
  Eigen::Vector4d b;
  for (int i = 0; i < 4; ++i) {
    a.row(i) << panel.outline[i].x(), panel.outline[i].y(), 1.0;
    b(i) = -panel.outline[i].squaredNorm();
  }
  const Eigen::Vector3d def = a.colPivHouseholderQr().solve(b);
  const double r2 = 0.25 * (def(0) * def(0) + def(1) * def(1)) - def(2);
  panel.circumradius = r2 > 0.0 ? std::sqrt(r2) : std::numeric_limits<double>::infinity();
  return panel;
}

void measurePanelGap(Panel& panel, const CyclidePatch& patch, const PanelOptions& options) {
  const int n = std::max(1, options.samplesPerSide);
  auto gapAt = [&](double u, double v) { return distanceToPanel(panel, patch.point(u, v)); };
  auto sagAt = [&](double u, double v) { return std::abs((patch.point(u, v) - panel.centroid).dot(panel.normal)); };
  double gap = -1.0, sag = -1.0;
  Eigen::Vector2d gapAtBest(0, 0), sagAtBest(0, 0);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double u = static_cast<double>(i) / n, v = static_cast<double>(j) / n;
      const Eigen::Vector3d p = patch.point(u, v);
      const double g = distanceToPanel(panel, p), s = std::abs((p - panel.centroid).dot(panel.normal));
      if (g > gap) {
        gap = g;
        gapAtBest = {u, v};
      }
      if (s > sag) {
        sag = s;
        sagAtBest = {u, v};
      }
    }
  panel.gapParameter = refineMaximum(gapAt, gapAtBest, gap, 1.0 / n);
  refineMaximum(sagAt, sagAtBest, sag, 1.0 / n);
  panel.gap = gap;
  panel.sag = sag;
}

std::vector<Panel> casPanels(const CyclidicCas& cas, const PanelOptions& options) {
  const double diagonal = boundingBoxDiagonal(cas.mesh.vertices);
  const bool withPatches = static_cast<int>(cas.patches.size()) == cas.mesh.numFaces();
  std::vector<Panel> panels;
  panels.reserve(cas.mesh.faces.size());
  for (int f = 0; f < cas.mesh.numFaces(); ++f) {
    const std::vector<int>& face = cas.mesh.faces[f];
    std::array<Eigen::Vector3d, 4> corners;
    Eigen::Vector3d up = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      corners[i] = cas.mesh.vertices[face[i]];
      if (!cas.frames.empty()) up += cas.frames[face[i]].col(2);
    }
    Panel panel = makePanel(corners, up, diagonal);
    panel.layer = 0;
    panel.face = f;
    for (int i = 0; i < 4; ++i) panel.vertexIds[i] = face[i];
    if (withPatches) measurePanelGap(panel, cas.patches[f], options);
    panels.push_back(std::move(panel));
  }
  return panels;
}

PanelSummary summarizePanels(const std::vector<Panel>& panels, double diagonal) {
  PanelSummary s;
  s.numPanels = static_cast<int>(panels.size());
  s.diagonal = diagonal;
  if (panels.empty()) return s;
  s.minEdge = s.minArea = std::numeric_limits<double>::infinity();
  int maxLayer = -1;
  for (int i = 0; i < s.numPanels; ++i) {
    const Panel& p = panels[i];
    maxLayer = std::max(maxLayer, p.layer);
    s.numCrossed += p.crossed;
    if (s.worstPlanarityPanel < 0 || p.planarity > s.maxPlanarity) {
      s.maxPlanarity = p.planarity;
      s.worstPlanarityPanel = i;
    }
    if (s.worstGapPanel < 0 || p.gap > s.maxGap) {
      s.maxGap = p.gap;
      s.worstGapPanel = i;
    }
    s.maxSag = std::max(s.maxSag, p.sag);
    for (double e : p.edgeLengths) {
      s.minEdge = std::min(s.minEdge, e);
      s.maxEdge = std::max(s.maxEdge, e);
    }
    s.minArea = std::min(s.minArea, p.area);
    s.maxArea = std::max(s.maxArea, p.area);
    s.totalArea += p.area;
    s.maxCircumradius = std::max(s.maxCircumradius, p.circumradius);
  }
  s.numLayers = maxLayer + 1;
  return s;
}

std::vector<int> nonPlanarPanels(const std::vector<Panel>& panels, double maxPlanarity) {
  std::vector<int> out;
  for (int i = 0; i < static_cast<int>(panels.size()); ++i)
    if (!(panels[i].planarity <= maxPlanarity)) out.push_back(i); // NaN counts as not planar
  std::stable_sort(out.begin(), out.end(), [&](int a, int b) { return panels[a].planarity > panels[b].planarity; });
  return out;
}

std::string panelLabel(const Panel& panel) {
  return "L" + std::to_string(panel.layer) + " F" + std::to_string(panel.face);
}

void refuseBadPanels(const std::vector<Panel>& panels, double maxPlanarity, bool allowCrossed,
                     const std::string& file) {
  const std::string prefix = file.empty() ? std::string() : file + ": ";
  auto list = [&](const std::vector<int>& ids, bool values) {
    std::string s;
    const size_t shown = std::min<size_t>(ids.size(), 5);
    for (size_t i = 0; i < shown; ++i)
      s += (i ? ", " : "") + panelLabel(panels[ids[i]]) +
           (values ? " (" + formatShort(panels[ids[i]].planarity) + ")" : std::string());
    if (ids.size() > shown) s += ", ... (" + std::to_string(ids.size()) + " in all)";
    return s;
  };
  const std::vector<int> bad = nonPlanarPanels(panels, maxPlanarity);
  if (!bad.empty())
    throw ComputationError(prefix + std::to_string(bad.size()) + " of " + std::to_string(panels.size()) +
                           " panels are not planar to " + formatShort(maxPlanarity) +
                           " of the bounding-box diagonal (worst, as layer/face: " + list(bad, true) +
                           "): their four vertices are not concyclic, so this is not an exact cyclidic structure "
                           "(a general CAS or an edited file); rebuild it with dupin cas, or pass --max-planarity " +
                           "F to cut panels from the best-fit planes of corners up to F of the diagonal off them");
  if (allowCrossed) return;
  std::vector<int> crossed;
  for (int i = 0; i < static_cast<int>(panels.size()); ++i)
    if (panels[i].crossed) crossed.push_back(i);
  if (!crossed.empty())
    throw ComputationError(prefix + std::to_string(crossed.size()) +
                           " panels cross themselves (their corners are "
                           "not in convex position on their circle; layer/face: " +
                           list(crossed, false) +
                           "): no glass can be cut to such an outline; pass --allow-crossed "
                           "to write them anyway");
}

PanelSheet layoutPanelSheet(const std::vector<Panel>& panels, const PanelSheetOptions& options) {
  PanelSheet sheet;
  const int count = static_cast<int>(panels.size());
  sheet.placements.resize(count);
  if (count == 0) return sheet;
  // Per panel: the outline in sheet coordinates (y down, so y -> -y keeps the view from the normal
  // side), rotated so that its bounding box is smallest (a side of the minimal box of a convex quad
  // lies along an edge), then lying flat (wider than tall) for the shelves.
  std::vector<Eigen::Vector2d> size(count);
  std::vector<double> longest(count), heights(count);
  for (int p = 0; p < count; ++p) {
    std::array<Eigen::Vector2d, 4> base;
    for (int i = 0; i < 4; ++i) base[i] = Eigen::Vector2d(panels[p].outline[i].x(), -panels[p].outline[i].y());
    double bestArea = std::numeric_limits<double>::infinity(), bestAngle = 0.0;
    for (int e = 0; e < 4; ++e) {
      const Eigen::Vector2d d = base[(e + 1) % 4] - base[e];
      const double angle = -std::atan2(d.y(), d.x());
      const Eigen::Rotation2Dd rot(angle);
      Eigen::Vector2d lo = rot * base[0], hi = lo;
      for (int i = 1; i < 4; ++i) {
        lo = lo.cwiseMin(rot * base[i]);
        hi = hi.cwiseMax(rot * base[i]);
      }
      double area = (hi - lo).prod(), angleUsed = angle;
      if (hi.y() - lo.y() > hi.x() - lo.x()) angleUsed += M_PI / 2;
      if (area < bestArea * (1.0 - 1e-12)) {
        bestArea = area;
        bestAngle = angleUsed;
      }
    }
    const Eigen::Rotation2Dd rot(bestAngle);
    PanelSheet::Placement& pl = sheet.placements[p];
    for (int i = 0; i < 4; ++i) pl.outline[i] = rot * base[i];
    Eigen::Vector2d lo = pl.outline[0], hi = lo;
    for (int i = 1; i < 4; ++i) {
      lo = lo.cwiseMin(pl.outline[i]);
      hi = hi.cwiseMax(pl.outline[i]);
    }
    for (auto& c : pl.outline) c -= lo; // bounding box from the origin
    pl.rotationDeg = bestAngle * 180.0 / M_PI;
    size[p] = hi - lo;
    heights[p] = size[p].y();
    longest[p] = *std::max_element(panels[p].edgeLengths.begin(), panels[p].edgeLengths.end());
  }
  const double m = options.margin > 0.0 ? options.margin : 0.04 * median(longest);
  double boxArea = 0.0, widest = 0.0;
  for (const auto& s : size) {
    boxArea += (s.x() + m) * (s.y() + m);
    widest = std::max(widest, s.x());
  }
  const double width = std::max(options.width > 0.0 ? options.width : std::sqrt(boxArea) + m, widest + 2 * m);
  sheet.margin = m;
  sheet.width = width;
  sheet.headingSize = std::max(2.0 * m, 0.25 * median(heights));

  std::vector<int> layers;
  for (const Panel& p : panels) layers.push_back(p.layer);
  std::sort(layers.begin(), layers.end());
  layers.erase(std::unique(layers.begin(), layers.end()), layers.end());
  double y = m;
  for (int layer : layers) {
    y += sheet.headingSize;
    sheet.headings.push_back({layer, y});
    y += m;
    std::vector<int> ids;
    for (int p = 0; p < count; ++p)
      if (panels[p].layer == layer) ids.push_back(p);
    // Tallest first; heights equal to 1e-9 (symmetric nets) keep the face order.
    double tallest = 0.0;
    for (int p : ids) tallest = std::max(tallest, size[p].y());
    auto heightKey = [&](int p) { return tallest > 0.0 ? std::llround(size[p].y() / (1e-9 * tallest)) : 0LL; };
    std::stable_sort(ids.begin(), ids.end(), [&](int a, int b) { return heightKey(a) > heightKey(b); });
    double x = m, shelfTop = y, shelfHeight = 0.0;
    for (int p : ids) {
      if (x > m && x + size[p].x() > width - m) { // the row is full: a new shelf below
        shelfTop += shelfHeight + m;
        x = m;
        shelfHeight = 0.0;
      }
      PanelSheet::Placement& pl = sheet.placements[p];
      Eigen::Vector2d centre = Eigen::Vector2d::Zero();
      for (auto& c : pl.outline) {
        c += Eigen::Vector2d(x, shelfTop);
        centre += c / 4.0;
      }
      pl.labelPosition = centre;
      const double chars = static_cast<double>(panelLabel(panels[p]).size());
      pl.labelSize = std::min(0.3 * size[p].y(), size[p].x() / (0.7 * chars));
      x += size[p].x() + m;
      shelfHeight = std::max(shelfHeight, size[p].y());
    }
    y = shelfTop + shelfHeight + m;
  }
  sheet.height = y;
  return sheet;
}

} // namespace dupin
