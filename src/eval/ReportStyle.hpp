#pragma once
// The style sheet, palette and table cells of lcpr's HTML pages (the evaluation report and the comparison of
// runs): inline CSS, so that each page is one self-contained file.

#include <cstddef>
#include <string>

namespace lcpr {

/// The CSS text, for a <style> element.
const char* reportStyleCss();

/// The colour of the i-th line or bar of a chart (CSS colour; the palette repeats).
std::string reportColor(std::size_t i);

/// A table cell with `v` to `decimals` places, or a dash (class "na") for NaN.
std::string reportCell(double v, int decimals = 2);

/// A Recall@1 cell with its change from `base` (no change shown for a NaN base; a dash for NaN v).
std::string reportDeltaCell(double v, double base);

}  // namespace lcpr
