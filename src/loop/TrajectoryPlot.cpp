#include "loop/TrajectoryPlot.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <sstream>

#include "data/FileBytes.hpp"

namespace lcpr {
namespace {

std::string escapeXml(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '&')
      out += "&amp;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

}  // namespace

std::string TrajectoryPlot::svg() const {
  double lo_x = std::numeric_limits<double>::max(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  for (const auto* t : {&truth, &drifted, &optimised})
    for (const Pose& p : *t) {
      lo_x = std::min(lo_x, p.translation[0]), hi_x = std::max(hi_x, p.translation[0]);
      lo_y = std::min(lo_y, p.translation[1]), hi_y = std::max(hi_y, p.translation[1]);
    }
  if (lo_x > hi_x) lo_x = lo_y = 0.0, hi_x = hi_y = 1.0;
  const double size = 800.0, margin = 40.0;
  const double span = std::max({hi_x - lo_x, hi_y - lo_y, 1.0});
  const double scale = (size - 2 * margin) / span;
  const auto xOf = [&](const Pose& p) { return margin + (p.translation[0] - lo_x) * scale; };
  const auto yOf = [&](const Pose& p) { return size - margin - (p.translation[1] - lo_y) * scale; };
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << size << "\" height=\"" << size + 60
    << "\" viewBox=\"0 0 " << size << " " << size + 60
    << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  const std::vector<Pose>& anchor = optimised.empty() ? drifted : optimised;
  for (const LoopEdge& e : loops)
    if (e.from < anchor.size() && e.to < anchor.size())
      o << "<line x1=\"" << xOf(anchor[e.from]) << "\" y1=\"" << yOf(anchor[e.from]) << "\" x2=\""
        << xOf(anchor[e.to]) << "\" y2=\"" << yOf(anchor[e.to])
        << "\" stroke=\"#2a9d8f\" stroke-width=\"1\" stroke-dasharray=\"3,2\"/>\n";
  const struct {
    const std::vector<Pose>* poses;
    const char* colour;
    const char* name;
  } lines[] = {{&truth, "#222222", "ground truth"},
               {&drifted, "#e63946", "drifted odometry"},
               {&optimised, "#1d3557", "optimised"}};
  double legend_x = margin;
  for (const auto& l : lines) {
    if (l.poses->empty()) continue;
    o << "<polyline fill=\"none\" stroke=\"" << l.colour << "\" stroke-width=\"2\" points=\"";
    for (const Pose& p : *l.poses) o << xOf(p) << "," << yOf(p) << " ";
    o << "\"/>\n<rect x=\"" << legend_x << "\" y=\"" << size + 20 << "\" width=\"14\" height=\"4\" fill=\""
      << l.colour << "\"/><text x=\"" << legend_x + 20 << "\" y=\"" << size + 26
      << "\" font-family=\"sans-serif\" font-size=\"13\">" << l.name << "</text>\n";
    legend_x += 180;
  }
  if (!loops.empty())
    o << "<text x=\"" << legend_x << "\" y=\"" << size + 26
      << "\" font-family=\"sans-serif\" font-size=\"13\" fill=\"#2a9d8f\">" << loops.size()
      << " loop edges (dashed)</text>\n";
  // A scale bar of a round length: 1, 2 or 5 times a power of ten metres, 60-150 px long.
  double bar = 1.0;
  while (bar * scale < 60.0) bar *= (std::to_string(bar)[0] == '2') ? 2.5 : 2.0;
  o << "<text x=\"" << margin << "\" y=\"24\" font-family=\"sans-serif\" font-size=\"15\">"
    << escapeXml(title) << "</text>\n<line x1=\"" << size - margin - bar * scale << "\" y1=\"" << size + 45
    << "\" x2=\"" << size - margin << "\" y2=\"" << size + 45
    << "\" stroke=\"black\" stroke-width=\"2\"/><text x=\"" << size - margin - bar * scale << "\" y=\""
    << size + 40 << "\" font-family=\"sans-serif\" font-size=\"11\">" << bar << " m</text>\n</svg>\n";
  return o.str();
}

void TrajectoryPlot::write(const std::filesystem::path& path) const {
  writeFileAtomic(path, svg());
}

}  // namespace lcpr
