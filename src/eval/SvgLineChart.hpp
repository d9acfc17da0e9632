#pragma once
#include <string>
#include <utility>
#include <vector>

#include "eval/SvgAxis.hpp"

namespace lcpr {

/// One line of a chart.
struct SvgSeries {
  std::string name;                               ///< legend text
  std::string color;                              ///< CSS colour
  std::vector<std::pair<double, double>> points;  ///< (x, y) in data units, drawn in order
  bool markers = true;                            ///< a dot (with a tooltip) at every point
  bool dashed = false;
  /// Points drawn as larger rings with a tooltip (e.g. the max-F1 operating point).
  std::vector<std::pair<double, double>> highlights;
  std::string highlight_note;  ///< tooltip prefix of the highlights
};

/// A self-contained SVG line chart (inline in the report; no scripts, no external resources;
/// well-formed XML).
class SvgLineChart {
 public:
  SvgLineChart(std::string id, std::string title, SvgAxis x, SvgAxis y);

  void add(SvgSeries series) { series_.push_back(std::move(series)); }
  /// The <svg> element.
  std::string render() const;

  int width = 640, height = 380;

 private:
  std::string id_, title_;
  SvgAxis x_, y_;
  std::vector<SvgSeries> series_;
};

}  // namespace lcpr
