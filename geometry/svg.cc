#include "geometry/svg.h"

#include <cmath>
#include <cstdio>
#include <fstream>

namespace mdle::geometry {
namespace {

const char* const kPalette[] = {"#1f4e9c", "#c0392b", "#1e8449", "#8e44ad", "#d35400", "#117a8b"};

std::string F(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", x);
  return buf;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

SvgPicture::SvgPicture(const Box& view, double width_px) : view_(view) {
  const double w = std::max(view.width(), 1e-9), h = std::max(view.height(), 1e-9);
  scale_ = (width_px - 2 * margin_ - 150) / w;  // 150 px for the legend on the right
  width_ = width_px;
  height_ = h * scale_ + 2 * margin_ + 20;
}

double SvgPicture::X(double x) const { return margin_ + (x - view_.xmin) * scale_; }
double SvgPicture::Y(double y) const { return margin_ + 20 + (view_.ymax - y) * scale_; }

void SvgPicture::Legend(const std::string& label, const std::string& colour,
                        const std::string& kind) {
  if (label.empty()) return;
  for (const LegendEntry& e : legend_)
    if (e.label == label) return;
  legend_.push_back({label, colour, kind});
}

void SvgPicture::AddWorld(const World& w) {
  std::string& s = layers_[kObstacles];
  for (const Obstacle& o : w.obstacles()) {
    if (o.kind == Obstacle::Kind::kCircle) {
      s += "<circle cx=\"" + F(X(o.circle.center.x())) + "\" cy=\"" + F(Y(o.circle.center.y())) +
           "\" r=\"" + F(L(o.circle.radius)) + "\" class=\"obstacle\"/>\n";
    } else {
      s += "<polygon class=\"obstacle\" points=\"";
      for (const Point& p : o.polygon) s += F(X(p.x())) + "," + F(Y(p.y())) + " ";
      s += "\"/>\n";
    }
  }
  const Box& b = w.bounds();
  s += "<rect class=\"walls\" x=\"" + F(X(b.xmin)) + "\" y=\"" + F(Y(b.ymax)) + "\" width=\"" +
       F(L(b.width())) + "\" height=\"" + F(L(b.height())) + "\"/>\n";
  if (!w.obstacles().empty()) Legend("obstacles", "#b8b8b8", "fill");
}

void SvgPicture::AddDisks(const std::vector<Disk>& disks, const std::string& label,
                          const std::string& colour) {
  std::string& s = layers_[kDisks];
  for (const Disk& d : disks)
    s += "<circle cx=\"" + F(X(d.center.x())) + "\" cy=\"" + F(Y(d.center.y())) + "\" r=\"" +
         F(L(d.radius)) + "\" fill=\"" + colour + "\" fill-opacity=\"0.18\" stroke=\"" + colour +
         "\" stroke-width=\"0.8\"/>\n";
  Legend(label, colour, "fill");
}

void SvgPicture::AddLinks(const std::vector<Disk>& disks,
                          const std::vector<std::pair<int, int>>& links, const std::string& label,
                          const std::string& colour) {
  std::string& s = layers_[kAreas];
  for (const auto& [i, j] : links) {
    if (i < 0 || j < 0 || i >= static_cast<int>(disks.size()) || j >= static_cast<int>(disks.size()))
      continue;
    s += "<line x1=\"" + F(X(disks[i].center.x())) + "\" y1=\"" + F(Y(disks[i].center.y())) +
         "\" x2=\"" + F(X(disks[j].center.x())) + "\" y2=\"" + F(Y(disks[j].center.y())) +
         "\" stroke=\"" + colour + "\" stroke-width=\"0.8\" stroke-dasharray=\"3 2\"/>\n";
  }
  Legend(label, colour, "dash");
}

void SvgPicture::AddTrajectory(const std::vector<Point>& points, const std::string& label,
                               const std::string& colour_in, double width_px, bool dashed) {
  const std::string colour = colour_in.empty() ? kPalette[palette_next_++ % 6] : colour_in;
  std::string& s = layers_[kPaths];
  s += "<polyline fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"" + F(width_px) +
       "\" stroke-linejoin=\"round\" stroke-linecap=\"round\"" +
       (dashed ? " stroke-dasharray=\"6 4\"" : "") + " points=\"";
  for (const Point& p : points) s += F(X(p.x())) + "," + F(Y(p.y())) + " ";
  s += "\"/>\n";
  Legend(label, colour, dashed ? "dash" : "line");
}

void SvgPicture::AddRays(const Scan& scan, const Pose& pose, const std::string& label) {
  std::string& s = layers_[kRays];
  const std::string colour = "#e67e22";
  for (const RayReading& r : scan.rays) {
    const bool active = r.group != SensorGroup::kTail || scan.reversing;
    s += "<line x1=\"" + F(X(pose.x)) + "\" y1=\"" + F(Y(pose.y)) + "\" x2=\"" + F(X(r.end.x())) +
         "\" y2=\"" + F(Y(r.end.y())) + "\" stroke=\"" + colour + "\" stroke-width=\"1\"" +
         (r.hit ? "" : " stroke-dasharray=\"2 3\"") + (active ? "" : " stroke-opacity=\"0.35\"") +
         "/>\n";
    if (r.hit)
      s += "<circle cx=\"" + F(X(r.end.x())) + "\" cy=\"" + F(Y(r.end.y())) +
           "\" r=\"2.5\" fill=\"" + colour + "\"/>\n";
  }
  Legend(label, colour, "line");
}

void SvgPicture::AddRobot(const Pose& pose, double radius, const std::string& label) {
  std::string& s = layers_[kMarkers];
  const double hx = pose.x + radius * std::cos(pose.theta), hy = pose.y + radius * std::sin(pose.theta);
  s += "<circle cx=\"" + F(X(pose.x)) + "\" cy=\"" + F(Y(pose.y)) + "\" r=\"" + F(L(radius)) +
       "\" fill=\"#ffffff\" stroke=\"#222\" stroke-width=\"1.2\"/>\n";
  s += "<line x1=\"" + F(X(pose.x)) + "\" y1=\"" + F(Y(pose.y)) + "\" x2=\"" + F(X(hx)) +
       "\" y2=\"" + F(Y(hy)) + "\" stroke=\"#222\" stroke-width=\"1.5\"/>\n";
  Legend(label, "#222", "dot");
}

void SvgPicture::AddBoxes(const std::vector<Box>& boxes, const std::string& label,
                          const std::string& colour) {
  std::string& s = layers_[kAreas];
  for (const Box& b : boxes)
    s += "<rect x=\"" + F(X(b.xmin)) + "\" y=\"" + F(Y(b.ymax)) + "\" width=\"" +
         F(std::max(L(b.width()), 0.3)) + "\" height=\"" + F(std::max(L(b.height()), 0.3)) +
         "\" fill=\"" + colour + "\" fill-opacity=\"0.12\" stroke=\"" + colour +
         "\" stroke-width=\"0.6\"/>\n";
  Legend(label, colour, "fill");
}

void SvgPicture::AddPolygon(const std::vector<Point>& polygon, const std::string& label,
                            const std::string& colour) {
  std::string& s = layers_[kAreas];
  s += "<polygon fill=\"" + colour + "\" fill-opacity=\"0.12\" stroke=\"" + colour +
       "\" stroke-width=\"1\" points=\"";
  for (const Point& p : polygon) s += F(X(p.x())) + "," + F(Y(p.y())) + " ";
  s += "\"/>\n";
  Legend(label, colour, "fill");
}

void SvgPicture::AddMarker(const Point& p, MarkerKind kind, const std::string& label,
                           std::optional<double> heading, double size, const std::string& colour_in) {
  std::string& s = layers_[kMarkers];
  const double x = X(p.x()), y = Y(p.y());
  std::string colour = colour_in;
  switch (kind) {
    case MarkerKind::kStart:
      if (colour.empty()) colour = "#1e8449";
      s += "<circle cx=\"" + F(x) + "\" cy=\"" + F(y) + "\" r=\"5\" fill=\"" + colour + "\"/>\n";
      if (heading) {
        const double len = 18;
        s += "<line x1=\"" + F(x) + "\" y1=\"" + F(y) + "\" x2=\"" + F(x + len * std::cos(*heading)) +
             "\" y2=\"" + F(y - len * std::sin(*heading)) + "\" stroke=\"" + colour +
             "\" stroke-width=\"2\" marker-end=\"url(#arrow)\"/>\n";
      }
      Legend(label, colour, "dot");
      break;
    case MarkerKind::kGoal:
      if (colour.empty()) colour = "#c0392b";
      s += "<circle cx=\"" + F(x) + "\" cy=\"" + F(y) + "\" r=\"" + F(std::max(L(size), 5.0)) +
           "\" fill=\"none\" stroke=\"" + colour + "\" stroke-width=\"1.8\"/>\n";
      s += "<circle cx=\"" + F(x) + "\" cy=\"" + F(y) + "\" r=\"2\" fill=\"" + colour + "\"/>\n";
      Legend(label, colour, "dot");
      break;
    case MarkerKind::kPoint:
      if (colour.empty()) colour = "#222";
      s += "<circle cx=\"" + F(x) + "\" cy=\"" + F(y) + "\" r=\"3\" fill=\"" + colour + "\"/>\n";
      Legend(label, colour, "dot");
      break;
    case MarkerKind::kCross:
      if (colour.empty()) colour = "#c0392b";
      s += "<path d=\"M" + F(x - 5) + "," + F(y - 5) + " L" + F(x + 5) + "," + F(y + 5) + " M" +
           F(x - 5) + "," + F(y + 5) + " L" + F(x + 5) + "," + F(y - 5) + "\" stroke=\"" + colour +
           "\" stroke-width=\"2\"/>\n";
      Legend(label, colour, "dot");
      break;
  }
}

void SvgPicture::AddText(const Point& p, const std::string& text, double size_px) {
  layers_[kText] += "<text x=\"" + F(X(p.x())) + "\" y=\"" + F(Y(p.y())) + "\" font-size=\"" +
                    F(size_px) + "\">" + Escape(text) + "</text>\n";
}

std::string SvgPicture::ToString() const {
  std::string s;
  s += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + F(width_) + "\" height=\"" +
       F(height_) + "\" viewBox=\"0 0 " + F(width_) + " " + F(height_) +
       "\" font-family=\"Helvetica, Arial, sans-serif\">\n";
  s += "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"8\" refY=\"5\" markerWidth=\"6\" "
       "markerHeight=\"6\" orient=\"auto-start-reverse\"><path d=\"M0,0 L10,5 L0,10 z\" "
       "fill=\"#1e8449\"/></marker>\n<style>.obstacle{fill:#b8b8b8;stroke:#6e6e6e;stroke-width:1}"
       ".walls{fill:none;stroke:#333;stroke-width:3}</style></defs>\n";
  s += "<rect width=\"100%\" height=\"100%\" fill=\"#ffffff\"/>\n";
  for (const std::string& layer : layers_) s += layer;
  // title
  if (!title_.empty())
    s += "<text x=\"" + F(margin_) + "\" y=\"" + F(margin_ - 8) +
         "\" font-size=\"16\" font-weight=\"bold\">" + Escape(title_) + "</text>\n";
  // scale bar: 1, 2 or 5 times a power of ten, about a fifth of the view
  const double target = view_.width() / 5;
  const double p10 = std::pow(10.0, std::floor(std::log10(target)));
  double len = p10;
  for (double m : {1.0, 2.0, 5.0})
    if (m * p10 <= target) len = m * p10;
  const double bx = margin_, by = height_ - 14;
  s += "<g stroke=\"#222\" stroke-width=\"1.5\"><line x1=\"" + F(bx) + "\" y1=\"" + F(by) +
       "\" x2=\"" + F(bx + L(len)) + "\" y2=\"" + F(by) + "\"/><line x1=\"" + F(bx) + "\" y1=\"" +
       F(by - 4) + "\" x2=\"" + F(bx) + "\" y2=\"" + F(by + 4) + "\"/><line x1=\"" +
       F(bx + L(len)) + "\" y1=\"" + F(by - 4) + "\" x2=\"" + F(bx + L(len)) + "\" y2=\"" +
       F(by + 4) + "\"/></g>\n";
  char lbl[32];
  std::snprintf(lbl, sizeof lbl, "%g m", len);
  s += "<text x=\"" + F(bx + L(len) + 6) + "\" y=\"" + F(by + 4) + "\" font-size=\"11\">" + lbl +
       "</text>\n";
  // legend
  const double lx = width_ - 150 + 10;
  double ly = margin_ + 30;
  for (const LegendEntry& e : legend_) {
    if (e.kind == "fill")
      s += "<rect x=\"" + F(lx) + "\" y=\"" + F(ly - 9) + "\" width=\"18\" height=\"12\" fill=\"" +
           e.colour + "\" fill-opacity=\"0.5\" stroke=\"" + e.colour + "\"/>\n";
    else if (e.kind == "dot")
      s += "<circle cx=\"" + F(lx + 9) + "\" cy=\"" + F(ly - 3) + "\" r=\"4\" fill=\"" + e.colour +
           "\"/>\n";
    else
      s += "<line x1=\"" + F(lx) + "\" y1=\"" + F(ly - 3) + "\" x2=\"" + F(lx + 18) + "\" y2=\"" +
           F(ly - 3) + "\" stroke=\"" + e.colour + "\" stroke-width=\"2\"" +
           (e.kind == "dash" ? " stroke-dasharray=\"4 2\"" : "") + "/>\n";
    s += "<text x=\"" + F(lx + 24) + "\" y=\"" + F(ly + 1) + "\" font-size=\"12\">" +
         Escape(e.label) + "</text>\n";
    ly += 18;
  }
  s += "</svg>\n";
  return s;
}

void SvgPicture::Save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary);
  MDLE_THROW_UNLESS(out.good(), (SourceLocation{path, 0, 0, {}}), "cannot write file");
  out << ToString();
  MDLE_THROW_UNLESS(out.good(), (SourceLocation{path, 0, 0, {}}), "cannot write file");
}

}  // namespace mdle::geometry
