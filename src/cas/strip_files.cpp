#include "cas/strip_files.h"

#include "common/atomic_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

namespace dupin {

namespace {
std::string exact(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}
nlohmann::json vec(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}
nlohmann::json homogeneousJson(const Eigen::Vector4d& h) {
  return {h.x(), h.y(), h.z(), h.w()};
}
nlohmann::json cartesianJson(const Eigen::Vector4d& h) {
  if (h.w() == 0.0) return nullptr;
  return vec(Eigen::Vector3d(h.head<3>() / h.w()));
}
} // namespace

nlohmann::json stripsToJson(const StripModel& model, const std::string& source) {
  const StripMetrics& m = model.metrics;
  nlohmann::json doc;
  doc["format"] = "dupin.strips";
  doc["version"] = kStripsJsonVersion;
  doc["source"] = source;
  doc["family"] = toString(model.family);
  doc["diagonal"] = model.diagonal;
  doc["summary"] = {{"strips", model.strips.size()},
                    {"edges", model.edges.size()},
                    {"pieces", model.pieces.size()},
                    {"seams", model.seams.size()},
                    {"cones", m.numCones},
                    {"cylinders", m.numCylinders},
                    {"planes", m.numPlanes},
                    {"max_tangency_error", m.maxTangencyError},
                    {"max_cone_residual", m.maxConeResidual},
                    {"max_g1_error", m.maxG1Error},
                    {"max_seam_residual", m.maxSeamResidual},
                    {"max_length_error", m.maxLengthError}};
  nlohmann::json strips = nlohmann::json::array();
  for (size_t s = 0; s < model.strips.size(); ++s) {
    const Strip& strip = model.strips[s];
    nlohmann::json edges = nlohmann::json::array();
    for (int e : strip.edges) edges.push_back(model.edges[e].edge);
    strips.push_back({{"id", s}, {"closed", strip.closed}, {"vertices", strip.vertices}, {"edges", edges}});
  }
  doc["strips"] = strips;
  nlohmann::json edges = nlohmann::json::array();
  for (const StripEdge& e : model.edges) {
    nlohmann::json j = {{"edge", e.edge},
                        {"strip", e.strip},
                        {"from", e.from},
                        {"to", e.to},
                        {"left_face", e.leftFace},
                        {"right_face", e.rightFace},
                        {"type", toString(e.cone.type)},
                        {"normal_at_from", vec(e.normal)}};
    if (e.cone.type == ConeType::Cone) {
      j["apex"] = vec(e.cone.apex);
      j["axis"] = vec(e.cone.axis);
      j["half_angle"] = e.cone.halfAngle;
      j["half_angle_deg"] = e.cone.halfAngle * 180.0 / M_PI;
      j["circle_centre"] = vec(e.cone.point);
      j["circle_radius"] = e.cone.radius;
    } else if (e.cone.type == ConeType::Cylinder) {
      j["axis"] = vec(e.cone.axis);
      j["axis_point"] = vec(e.cone.point);
      j["radius"] = e.cone.radius;
    } else {
      j["normal"] = vec(e.cone.axis);
      j["point"] = vec(e.cone.point);
    }
    edges.push_back(j);
  }
  doc["edges"] = edges;
  nlohmann::json seams = nlohmann::json::array();
  for (const StripSeam& s : model.seams) {
    nlohmann::json hom = nlohmann::json::array(), cart = nlohmann::json::array(), samples = nlohmann::json::array();
    for (const auto& h : s.homogeneous) hom.push_back(homogeneousJson(h)), cart.push_back(cartesianJson(h));
    const int stride = std::max<int>(1, static_cast<int>(s.samples.size() - 1) / 16);
    for (size_t k = 0; k < s.samples.size(); k += stride) samples.push_back(vec(s.samples[k]));
    seams.push_back({{"face", s.face},
                     {"edges", {model.edges[s.stripEdges[0]].edge, model.edges[s.stripEdges[1]].edge}},
                     {"strips", {model.edges[s.stripEdges[0]].strip, model.edges[s.stripEdges[1]].strip}},
                     {"type", s.type},
                     {"homogeneous", hom},
                     {"control_points", cart},
                     {"weights", {s.homogeneous[0].w(), s.homogeneous[1].w(), s.homogeneous[2].w()}},
                     {"plane",
                      {{"point", vec(s.planePoint)},
                       {"normal", vec(s.planeNormal)},
                       {"x_axis", vec(s.xAxis)},
                       {"y_axis", vec(s.yAxis)}}},
                     {"conic_coefficients", s.coefficients},
                     {"samples", samples},
                     {"plane_residual", s.planeResidual},
                     {"conic_residual", s.conicResidual}});
  }
  doc["seams"] = seams;
  nlohmann::json pieces = nlohmann::json::array();
  for (const StripPiece& p : model.pieces) {
    nlohmann::json hom = nlohmann::json::array();
    for (const auto& h : p.patch.homogeneous) hom.push_back(homogeneousJson(h));
    pieces.push_back({{"name", p.patch.name},
                      {"strip", model.edges[p.stripEdge].strip},
                      {"edge", model.edges[p.stripEdge].edge},
                      {"face", p.face},
                      {"side", p.side > 0 ? "left" : "right"},
                      {"homogeneous", hom}});
  }
  doc["pieces"] = pieces;
  nlohmann::json devs = nlohmann::json::array();
  for (size_t s = 0; s < model.developments.size(); ++s) {
    const StripDevelopment& d = model.developments[s];
    nlohmann::json arcs = nlohmann::json::array();
    for (size_t i = 0; i < d.arcs.size(); ++i)
      arcs.push_back({{"edge", model.edges[model.strips[s].edges[i]].edge},
                      {"length", d.arcs[i].length3d},
                      {"seam_length_left", d.seamLength3d[i][0]},
                      {"seam_length_right", d.seamLength3d[i][1]}});
    devs.push_back({{"strip", s}, {"edges", arcs}, {"max_length_error", d.maxLengthError}});
  }
  doc["developments"] = devs;
  return doc;
}

void writeStripsJson(const std::string& path, const StripModel& model, const std::string& source) {
  const nlohmann::json doc = stripsToJson(model, source);
  writeFileAtomically(path, [&](std::ostream& out) { out << doc.dump() << '\n'; });
}

void writeStripsSvg(const std::string& path, const StripModel& model) {
  // Bounding box of each development (arcs sampled for their bulge).
  struct Box {
    Eigen::Vector2d lo{INFINITY, INFINITY}, hi{-INFINITY, -INFINITY};
    void add(const Eigen::Vector2d& p) {
      if (std::isfinite(p.x())) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
  };
  std::vector<Box> boxes;
  double width = 0.0, height = 0.0;
  for (const StripDevelopment& d : model.developments) {
    Box b;
    for (const auto& a : d.arcs) {
      b.add(a.start);
      b.add(a.end);
      if (a.radius > 0)
        for (int k = 1; k < 8; ++k) {
          const double ang = std::atan2((a.start - a.centre).y(), (a.start - a.centre).x()) + a.sweep * k / 8.0;
          b.add(a.centre + a.radius * Eigen::Vector2d(std::cos(ang), std::sin(ang)));
        }
    }
    for (const auto& r : d.rulings) b.add(r.node), b.add(r.left), b.add(r.right);
    for (const auto& s : d.seams)
      for (const auto& side : s)
        for (const auto& p : side) b.add(p);
    boxes.push_back(b);
    width = std::max(width, b.hi.x() - b.lo.x());
    height += b.hi.y() - b.lo.y();
  }
  const double margin = 0.05 * std::max(width, 1e-12);
  width += 2 * margin;
  height += margin * (static_cast<double>(boxes.size()) + 1);
  const double stroke = 0.002 * width, font = 0.02 * width;
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        << "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" << exact(width) << "\" height=\""
        << exact(height) << "\" viewBox=\"0 0 " << exact(width) << ' ' << exact(height) << "\">\n"
        << "<title>dupin strips: " << model.strips.size() << " developable strips (family " << toString(model.family)
        << ") developed into the plane, mesh units</title>\n"
        << "<g fill=\"none\" stroke=\"black\" stroke-width=\"" << exact(stroke) << "\" font-family=\"sans-serif\">\n";
    double top = margin;
    for (size_t s = 0; s < model.developments.size(); ++s) {
      const StripDevelopment& d = model.developments[s];
      const Box& b = boxes[s];
      // Sheet coordinates: x − lo.x + margin, mirrored in y (an isometry) below the previous strip.
      const double x0 = margin - b.lo.x(), y0 = top + b.hi.y();
      auto px = [&](const Eigen::Vector2d& p) { return exact(x0 + p.x()) + "," + exact(y0 - p.y()); };
      auto coord = [&](const Eigen::Vector2d& p, const char* xa, const char* ya) {
        return std::string(" ") + xa + "=\"" + exact(x0 + p.x()) + "\" " + ya + "=\"" + exact(y0 - p.y()) + "\"";
      };
      const Strip& strip = model.strips[s];
      out << "<g class=\"strip\" id=\"strip-" << s << "\" data-strip=\"" << s << "\" data-closed=\""
          << (strip.closed ? 1 : 0) << "\">\n";
      // Outline for display: the left seams (or the flow line where there is no left face) and the
      // right ones back.
      std::string outline;
      auto addPoint = [&](const Eigen::Vector2d& p) { outline += (outline.empty() ? "M" : " L") + px(p); };
      for (size_t i = 0; i < d.arcs.size(); ++i)
        if (!d.seams[i][0].empty())
          for (const auto& p : d.seams[i][0]) addPoint(p);
        else
          addPoint(d.arcs[i].start), addPoint(d.arcs[i].end);
      for (size_t i = d.arcs.size(); i-- > 0;)
        if (!d.seams[i][1].empty())
          for (size_t k = d.seams[i][1].size(); k-- > 0;) addPoint(d.seams[i][1][k]);
        else
          addPoint(d.arcs[i].end), addPoint(d.arcs[i].start);
      out << "<path class=\"outline\" fill=\"#dde8f4\" stroke-width=\"" << exact(0.5 * stroke) << "\" d=\"" << outline
          << " Z\"/>\n";
      for (size_t i = 0; i < d.arcs.size(); ++i) {
        const auto& a = d.arcs[i];
        const int edge = model.edges[strip.edges[i]].edge;
        out << "<path class=\"flow\" data-edge=\"" << edge << "\" d=\"M" << px(a.start);
        if (a.radius > 0)
          // y is mirrored: a counter-clockwise sweep becomes clockwise (sweep-flag 0).
          out << " A" << exact(a.radius) << ',' << exact(a.radius) << " 0 " << (std::abs(a.sweep) > M_PI ? 1 : 0) << ','
              << (a.sweep > 0 ? 0 : 1) << ' ' << px(a.end);
        else
          out << " L" << px(a.end);
        out << "\"/>\n";
        for (int side = 0; side < 2; ++side) {
          if (d.seams[i][side].empty()) continue;
          const StripEdge& se = model.edges[strip.edges[i]];
          out << "<polyline class=\"seam\" data-edge=\"" << edge << "\" data-face=\""
              << (side == 0 ? se.leftFace : se.rightFace) << "\" data-side=\"" << (side == 0 ? "left" : "right")
              << "\" points=\"";
          for (size_t k = 0; k < d.seams[i][side].size(); ++k) out << (k ? " " : "") << px(d.seams[i][side][k]);
          out << "\"/>\n";
        }
      }
      for (size_t r = 0; r < d.rulings.size(); ++r) {
        const auto& ru = d.rulings[r];
        const int node = strip.vertices[r % strip.vertices.size()];
        for (int side = 0; side < 2; ++side) {
          const Eigen::Vector2d& end = side == 0 ? ru.left : ru.right;
          if (!std::isfinite(end.x())) continue;
          // The face whose seam ends here: of the edge starting at the node (ending, for the last).
          const StripEdge& se = model.edges[strip.edges[std::min(r, strip.edges.size() - 1)]];
          out << "<line class=\"ruling\" data-node=\"" << node << "\" data-index=\"" << r << "\" data-side=\""
              << (side == 0 ? "left" : "right") << "\" data-face=\"" << (side == 0 ? se.leftFace : se.rightFace) << "\""
              << coord(ru.node, "x1", "y1") << coord(end, "x2", "y2") << "/>\n";
        }
      }
      const Eigen::Vector2d label = d.arcs.front().start;
      out << "<text class=\"label\"" << coord(label, "x", "y") << " font-size=\"" << exact(font)
          << "\" fill=\"black\" stroke=\"none\">S" << s << "</text>\n</g>\n";
      top += b.hi.y() - b.lo.y() + margin;
    }
    out << "</g>\n</svg>\n";
  });
}

} // namespace dupin
