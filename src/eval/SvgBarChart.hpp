#pragma once
#include <string>
#include <vector>

#include "eval/SvgAxis.hpp"

namespace lcpr {

/// A self-contained SVG grouped bar chart: one group per category, one bar per series; NaN
/// values are drawn as a dash (not applicable). Well-formed XML, no scripts.
class SvgBarChart {
 public:
  struct Series {
    std::string name, color;
    std::vector<double> values;  ///< one per category (NaN: not applicable)
  };

  SvgBarChart(std::string id, std::string title, std::vector<std::string> categories, SvgAxis y);

  void add(Series series) { series_.push_back(std::move(series)); }
  std::string render() const;

  int width = 720, height = 360;

 private:
  std::string id_, title_;
  std::vector<std::string> categories_;
  SvgAxis y_;
  std::vector<Series> series_;
};

}  // namespace lcpr
