#include "eval/SvgLineChart.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "eval/XmlText.hpp"

namespace lcpr {
namespace {

constexpr double kLeft = 64, kRight = 20, kTop = 48, kBottom = 52;

struct Frame2D {
  double x0, x1, y0, y1;  // pixel box
  const SvgAxis& ax;
  const SvgAxis& ay;
  double px(double x) const { return x0 + (x - ax.min) / (ax.max - ax.min) * (x1 - x0); }
  double py(double y) const { return y1 - (y - ay.min) / (ay.max - ay.min) * (y1 - y0); }
  bool inside(double x, double y) const {
    return std::isfinite(x) && std::isfinite(y) && x >= ax.min - 1e-9 && x <= ax.max + 1e-9 &&
           y >= ay.min - 1e-9 && y <= ay.max + 1e-9;
  }
};

std::string num(double v) {
  return fixed(v, 1);
}

void axes(std::ostringstream& s, const Frame2D& f) {
  s << "<g class=\"grid\">";
  for (double t : f.ay.ticks) {
    s << "<line x1=\"" << num(f.x0) << "\" y1=\"" << num(f.py(t)) << "\" x2=\"" << num(f.x1) << "\" y2=\""
      << num(f.py(t)) << "\"/>";
  }
  for (double t : f.ax.ticks) {
    s << "<line x1=\"" << num(f.px(t)) << "\" y1=\"" << num(f.y0) << "\" x2=\"" << num(f.px(t)) << "\" y2=\""
      << num(f.y1) << "\"/>";
  }
  s << "</g><g class=\"axis\"><rect x=\"" << num(f.x0) << "\" y=\"" << num(f.y0) << "\" width=\""
    << num(f.x1 - f.x0) << "\" height=\"" << num(f.y1 - f.y0) << "\" fill=\"none\"/>";
  for (double t : f.ay.ticks) {
    s << "<text class=\"tick\" x=\"" << num(f.x0 - 8) << "\" y=\"" << num(f.py(t) + 4)
      << "\" text-anchor=\"end\">" << xmlEscape(f.ay.text(t)) << "</text>";
  }
  for (double t : f.ax.ticks) {
    s << "<text class=\"tick\" x=\"" << num(f.px(t)) << "\" y=\"" << num(f.y1 + 18)
      << "\" text-anchor=\"middle\">" << xmlEscape(f.ax.text(t)) << "</text>";
  }
  s << "<text class=\"label\" x=\"" << num((f.x0 + f.x1) / 2) << "\" y=\"" << num(f.y1 + 42)
    << "\" text-anchor=\"middle\">" << xmlEscape(f.ax.label) << "</text>";
  s << "<text class=\"label\" transform=\"translate(16," << num((f.y0 + f.y1) / 2)
    << ") rotate(-90)\" text-anchor=\"middle\">" << xmlEscape(f.ay.label) << "</text></g>";
}

void legend(std::ostringstream& s, const std::vector<SvgSeries>& series, double x0) {
  double x = x0;
  s << "<g class=\"legend\">";
  for (const SvgSeries& v : series) {
    s << "<line x1=\"" << num(x) << "\" y1=\"30\" x2=\"" << num(x + 22) << "\" y2=\"30\" stroke=\""
      << xmlEscape(v.color) << "\" stroke-width=\"3\"" << (v.dashed ? " stroke-dasharray=\"6 4\"" : "")
      << "/>";
    s << "<text x=\"" << num(x + 28) << "\" y=\"34\">" << xmlEscape(v.name) << "</text>";
    x += 40 + 7.0 * static_cast<double>(v.name.size());
  }
  s << "</g>";
}

}  // namespace

SvgLineChart::SvgLineChart(std::string id, std::string title, SvgAxis x, SvgAxis y)
    : id_(std::move(id)), title_(std::move(title)), x_(std::move(x)), y_(std::move(y)) {}

std::string SvgLineChart::render() const {
  const Frame2D f{kLeft, width - kRight, kTop, height - kBottom, x_, y_};
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" << xmlEscape(id_)
    << "\" class=\"chart\" viewBox=\"0 0 " << width << " " << height << "\" role=\"img\" aria-label=\""
    << xmlEscape(title_) << "\">";
  s << "<title>" << xmlEscape(title_) << "</title>";
  axes(s, f);
  legend(s, series_, kLeft);
  for (const SvgSeries& v : series_) {
    const std::string color = xmlEscape(v.color);
    s << "<g class=\"series\" data-name=\"" << xmlEscape(v.name) << "\">";
    std::string pts;
    for (const auto& [x, y] : v.points) {
      if (f.inside(x, y)) pts += num(f.px(x)) + "," + num(f.py(y)) + " ";
    }
    if (!pts.empty()) {
      pts.pop_back();
      s << "<polyline fill=\"none\" stroke=\"" << color << "\" stroke-width=\"2.2\" stroke-linejoin=\"round\""
        << (v.dashed ? " stroke-dasharray=\"6 4\"" : "") << " points=\"" << pts << "\"/>";
    }
    if (v.markers) {
      for (const auto& [x, y] : v.points) {
        if (!f.inside(x, y)) continue;
        s << "<circle cx=\"" << num(f.px(x)) << "\" cy=\"" << num(f.py(y)) << "\" r=\"4\" fill=\"" << color
          << "\"><title>" << xmlEscape(v.name + ": " + x_.text(x) + " -> " + fixed(y, 2))
          << "</title></circle>";
      }
    }
    for (const auto& [x, y] : v.highlights) {
      if (!f.inside(x, y)) continue;
      s << "<circle class=\"highlight\" cx=\"" << num(f.px(x)) << "\" cy=\"" << num(f.py(y))
        << "\" r=\"7\" fill=\"white\" stroke=\"" << color << "\" stroke-width=\"3\"><title>"
        << xmlEscape(v.highlight_note + " (" + fixed(x, 3) + ", " + fixed(y, 3) + ")") << "</title></circle>";
    }
    s << "</g>";
  }
  s << "</svg>";
  return s.str();
}

}  // namespace lcpr
