#include "cas/panel_files.h"

#include "common/atomic_file.h"
#include "common/format.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <ostream>

namespace dupin {

namespace {
using nlohmann::json;

json vec3(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

json vec2(const Eigen::Vector2d& v) {
  return json::array({v.x(), v.y()});
}

json finiteOrNull(double x) {
  return std::isfinite(x) ? json(x) : json(nullptr);
}

json panelRef(const std::vector<Panel>& panels, int i) {
  if (i < 0) return nullptr;
  return json{{"index", i}, {"layer", panels[i].layer}, {"face", panels[i].face}};
}

/// A number with round-trip precision for SVG and OBJ.
std::string exact(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

/// Physical size of `length` mesh units in an SVG unit ("" if unknown units).
std::string physical(double length, const std::string& units) {
  static const std::map<std::string, std::pair<double, std::string>> toSvg = {
      {"mm", {1.0, "mm"}}, {"cm", {1.0, "cm"}}, {"m", {1000.0, "mm"}},
      {"km", {1e6, "mm"}}, {"in", {1.0, "in"}}, {"ft", {12.0, "in"}}};
  const auto it = toSvg.find(units);
  if (it == toSvg.end()) return exact(length);
  return exact(length * it->second.first) + it->second.second;
}

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}
} // namespace

json panelsToJson(const std::vector<Panel>& panels, const PanelSummary& summary, const PanelSheet& sheet,
                  const PanelsFileInfo& info) {
  json list = json::array();
  for (size_t i = 0; i < panels.size(); ++i) {
    const Panel& p = panels[i];
    json vertices = json::array(), outline = json::array(), placed = json::array();
    for (int c = 0; c < 4; ++c) {
      vertices.push_back(vec3(p.vertices[c]));
      outline.push_back(vec2(p.outline[c]));
      if (i < sheet.placements.size()) placed.push_back(vec2(sheet.placements[i].outline[c]));
    }
    json entry{{"layer", p.layer},
               {"face", p.face},
               {"vertex_ids", p.vertexIds},
               {"vertices", vertices},
               {"centroid", vec3(p.centroid)},
               {"normal", vec3(p.normal)},
               {"x_axis", vec3(p.xAxis)},
               {"y_axis", vec3(p.yAxis)},
               {"planarity", p.planarity},
               {"plane_distance", p.planeDistance},
               {"edge_lengths", p.edgeLengths},
               {"diagonals", p.diagonals},
               {"area", p.area},
               {"circumradius", finiteOrNull(p.circumradius)},
               {"crossed", p.crossed},
               {"gap", p.gap},
               {"sag", p.sag},
               {"gap_parameter", vec2(p.gapParameter)},
               {"outline", outline}};
    if (i < sheet.placements.size())
      entry["sheet"] = json{{"outline", placed},
                            {"rotation_deg", sheet.placements[i].rotationDeg},
                            {"label", panelLabel(p)},
                            {"label_position", vec2(sheet.placements[i].labelPosition)}};
    list.push_back(std::move(entry));
  }
  const double d = summary.diagonal;
  json s{{"num_panels", summary.numPanels},
         {"num_layers", summary.numLayers},
         {"num_crossed", summary.numCrossed},
         {"bounding_box_diagonal", d},
         {"max_planarity", summary.maxPlanarity},
         {"worst_planarity_panel", panelRef(panels, summary.worstPlanarityPanel)},
         {"max_gap", summary.maxGap},
         {"max_gap_relative", d > 0 ? summary.maxGap / d : 0.0},
         {"worst_gap_panel", panelRef(panels, summary.worstGapPanel)},
         {"max_sag", summary.maxSag},
         {"min_edge_length", summary.minEdge},
         {"max_edge_length", summary.maxEdge},
         {"min_area", summary.minArea},
         {"max_area", summary.maxArea},
         {"total_area", summary.totalArea},
         {"max_circumradius", finiteOrNull(summary.maxCircumradius)}};
  return json{{"format", "dupin.panels"},
              {"version", kPanelsJsonVersion},
              {"source", info.source},
              {"structure", info.structure},
              {"units", info.units.empty() ? std::string("input mesh units") : info.units},
              {"max_planarity_limit", info.maxPlanarity},
              {"gap_samples_per_side", info.options.samplesPerSide},
              {"sheet", json{{"width", sheet.width}, {"height", sheet.height}, {"margin", sheet.margin}}},
              {"summary", s},
              {"panels", list}};
}

void writePanelsJson(const std::string& path, const std::vector<Panel>& panels, const PanelSummary& summary,
                     const PanelSheet& sheet, const PanelsFileInfo& info) {
  const json doc = panelsToJson(panels, summary, sheet, info);
  writeFileAtomically(path, [&](std::ostream& out) { out << doc.dump() << '\n'; });
}

void writePanelsObj(const std::string& path, const std::vector<Panel>& panels) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "# dupin panels: one planar face per panel (docs/panels.md)\n";
    // The vertices the panels use, once each, numbered in order of first use.
    std::map<int, int> objIndex;
    std::vector<const Eigen::Vector3d*> points;
    std::vector<std::array<int, 4>> faces(panels.size());
    for (size_t i = 0; i < panels.size(); ++i)
      for (int c = 0; c < 4; ++c) {
        const int id = panels[i].vertexIds[c];
        // A panel without structure ids (library use) gets vertices of its own.
        auto it = id >= 0 ? objIndex.find(id) : objIndex.end();
        if (it == objIndex.end()) {
          points.push_back(&panels[i].vertices[c]);
          const int k = static_cast<int>(points.size());
          if (id >= 0) objIndex[id] = k;
          faces[i][c] = k;
        } else {
          faces[i][c] = it->second;
        }
      }
    for (const Eigen::Vector3d* p : points)
      out << "v " << exact(p->x()) << ' ' << exact(p->y()) << ' ' << exact(p->z()) << '\n';
    int layer = -1;
    for (size_t i = 0; i < panels.size(); ++i) {
      if (panels[i].layer != layer) {
        layer = panels[i].layer;
        out << "g layer_" << layer << '\n';
      }
      out << 'f';
      for (int c = 0; c < 4; ++c) out << ' ' << faces[i][c];
      out << '\n';
    }
  });
}

void writePanelsSvg(const std::string& path, const std::vector<Panel>& panels, const PanelSheet& sheet,
                    const std::string& units) {
  writeFileAtomically(path, [&](std::ostream& out) {
    const double stroke = std::max(sheet.margin * 0.15, 1e-9 * sheet.width);
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << physical(sheet.width, units)
        << "\" height=\"" << physical(sheet.height, units) << "\" viewBox=\"0 0 " << exact(sheet.width) << ' '
        << exact(sheet.height) << "\">\n"
        << "<title>dupin panels: cutting sheet (" << panels.size() << " panels, mesh units"
        << (units.empty() ? std::string() : ": " + units) << ")</title>\n"
        << "<g fill=\"none\" stroke=\"black\" stroke-width=\"" << exact(stroke) << "\" font-family=\"sans-serif\">\n";
    for (const PanelSheet::Heading& h : sheet.headings)
      out << "<text class=\"heading\" x=\"" << exact(sheet.margin) << "\" y=\"" << exact(h.y) << "\" font-size=\""
          << exact(sheet.headingSize) << "\" fill=\"black\" stroke=\"none\">"
          << (h.layer == 0 ? std::string("layer 0 (the CAS)") : "layer " + std::to_string(h.layer)) << "</text>\n";
    for (size_t i = 0; i < panels.size() && i < sheet.placements.size(); ++i) {
      const Panel& p = panels[i];
      const PanelSheet::Placement& pl = sheet.placements[i];
      out << "<g class=\"panel\" id=\"panel-L" << p.layer << "-F" << p.face << "\">\n<title>"
          << xmlEscape(panelLabel(p)) << ": edges";
      for (double e : p.edgeLengths) out << ' ' << formatShort(e);
      out << "; diagonals " << formatShort(p.diagonals[0]) << ' ' << formatShort(p.diagonals[1]) << "</title>\n";
      out << "<polygon points=\"";
      for (int c = 0; c < 4; ++c) out << (c ? " " : "") << exact(pl.outline[c].x()) << ',' << exact(pl.outline[c].y());
      out << "\"/>\n<text class=\"label\" x=\"" << exact(pl.labelPosition.x()) << "\" y=\""
          << exact(pl.labelPosition.y()) << "\" font-size=\"" << exact(pl.labelSize)
          << "\" text-anchor=\"middle\" dominant-baseline=\"central\" fill=\"black\" stroke=\"none\">"
          << xmlEscape(panelLabel(p)) << "</text>\n</g>\n";
    }
    out << "</g>\n</svg>\n";
  });
}

} // namespace dupin
