#include "eval/SvgBarChart.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "eval/XmlText.hpp"

namespace lcpr {
namespace {

constexpr double kBarLeft = 64, kBarRight = 16, kBarTop = 48, kBarBottom = 74;

std::string barNumber(double v) {
  return fixed(v, 1);
}

}  // namespace

SvgBarChart::SvgBarChart(std::string id, std::string title, std::vector<std::string> categories, SvgAxis y)
    : id_(std::move(id)), title_(std::move(title)), categories_(std::move(categories)), y_(std::move(y)) {}

std::string SvgBarChart::render() const {
  const double x0 = kBarLeft, x1 = width - kBarRight, y0 = kBarTop, y1 = height - kBarBottom;
  auto py = [&](double v) {
    return y1 - (std::clamp(v, y_.min, y_.max) - y_.min) / (y_.max - y_.min) * (y1 - y0);
  };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" id=\"" << xmlEscape(id_)
    << "\" class=\"chart\" viewBox=\"0 0 " << width << " " << height << "\" role=\"img\" aria-label=\""
    << xmlEscape(title_) << "\">";
  s << "<title>" << xmlEscape(title_) << "</title><g class=\"grid\">";
  for (double t : y_.ticks) {
    s << "<line x1=\"" << barNumber(x0) << "\" y1=\"" << barNumber(py(t)) << "\" x2=\"" << barNumber(x1)
      << "\" y2=\"" << barNumber(py(t)) << "\"/>";
  }
  s << "</g><g class=\"axis\"><line x1=\"" << barNumber(x0) << "\" y1=\"" << barNumber(y1) << "\" x2=\""
    << barNumber(x1) << "\" y2=\"" << barNumber(y1) << "\"/>";
  for (double t : y_.ticks) {
    s << "<text class=\"tick\" x=\"" << barNumber(x0 - 8) << "\" y=\"" << barNumber(py(t) + 4)
      << "\" text-anchor=\"end\">" << xmlEscape(y_.text(t)) << "</text>";
  }
  s << "<text class=\"label\" transform=\"translate(16," << barNumber((y0 + y1) / 2)
    << ") rotate(-90)\" text-anchor=\"middle\">" << xmlEscape(y_.label) << "</text></g>";

  // Legend.
  double lx = x0;
  s << "<g class=\"legend\">";
  for (const Series& v : series_) {
    s << "<rect x=\"" << barNumber(lx) << "\" y=\"22\" width=\"14\" height=\"14\" rx=\"3\" fill=\""
      << xmlEscape(v.color) << "\"/><text x=\"" << barNumber(lx + 20) << "\" y=\"34\">" << xmlEscape(v.name)
      << "</text>";
    lx += 36 + 7.0 * static_cast<double>(v.name.size());
  }
  s << "</g>";

  const std::size_t nc = std::max<std::size_t>(1, categories_.size());
  const std::size_t ns = std::max<std::size_t>(1, series_.size());
  const double group = (x1 - x0) / static_cast<double>(nc);
  const double bar = std::min(48.0, group * 0.8 / static_cast<double>(ns));
  for (std::size_t c = 0; c < categories_.size(); ++c) {
    const double gx = x0 + group * static_cast<double>(c) + (group - bar * static_cast<double>(ns)) / 2;
    for (std::size_t k = 0; k < series_.size(); ++k) {
      const Series& v = series_[k];
      const double value = c < v.values.size() ? v.values[c] : std::nan("");
      const double bx = gx + bar * static_cast<double>(k);
      if (std::isnan(value)) {
        s << "<text class=\"na\" x=\"" << barNumber(bx + bar / 2) << "\" y=\"" << barNumber(y1 - 6)
          << "\" text-anchor=\"middle\">&#8211;</text>";
        continue;
      }
      const double top = py(value);
      s << "<rect x=\"" << barNumber(bx + 1) << "\" y=\"" << barNumber(top) << "\" width=\""
        << barNumber(bar - 2) << "\" height=\"" << barNumber(y1 - top) << "\" rx=\"2\" fill=\""
        << xmlEscape(v.color) << "\"><title>"
        << xmlEscape(v.name + ", " + categories_[c] + ": " + fixed(value, 2)) << "</title></rect>";
      if (bar >= 26) {
        s << "<text class=\"value\" x=\"" << barNumber(bx + bar / 2) << "\" y=\"" << barNumber(top - 4)
          << "\" text-anchor=\"middle\">" << fixed(value, 1) << "</text>";
      }
    }
    s << "<text class=\"tick\" text-anchor=\"end\" transform=\"translate("
      << barNumber(x0 + group * (c + 0.5) + 4) << "," << barNumber(y1 + 14) << ") rotate(-28)\">"
      << xmlEscape(categories_[c]) << "</text>";
  }
  s << "</svg>";
  return s.str();
}

}  // namespace lcpr
