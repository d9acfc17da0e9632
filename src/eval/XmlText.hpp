#pragma once
// Text for the HTML report and its SVG plots, which are written as well-formed XML (so that an
// XML parser, not only a browser, reads them).
#include <cmath>
#include <cstdio>
#include <string>

namespace lcpr {

/// Escapes &, <, >, " and ' for XML text and attribute values.
inline std::string xmlEscape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// A number with `decimals` decimals ("97.34"); "n/a" for NaN.
inline std::string fixed(double v, int decimals) {
  if (std::isnan(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace lcpr
