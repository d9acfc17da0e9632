#include "eval/ReportStyle.hpp"

#include <cmath>

#include "eval/XmlText.hpp"

namespace lcpr {
namespace {

const char* kCss = R"CSS(
:root { --ink: #1f2937; --muted: #6b7280; --line: #e5e7eb; --card: #ffffff; --bg: #f5f7fb; --accent: #2563eb; }
* { box-sizing: border-box; }
body { margin: 0; font-family: -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif;
       color: var(--ink); background: var(--bg); line-height: 1.5; }
header { background: linear-gradient(120deg, #1e3a8a, #2563eb 60%, #0891b2); color: white; padding: 28px 0 22px; }
header h1 { margin: 0 0 4px; font-size: 26px; font-weight: 650; letter-spacing: 0.2px; }
header p { margin: 0; opacity: 0.88; font-size: 14px; }
nav { margin-top: 14px; display: flex; flex-wrap: wrap; gap: 8px; }
nav a { color: white; text-decoration: none; font-size: 13px; padding: 3px 10px; border-radius: 999px;
        background: rgba(255, 255, 255, 0.16); }
nav a:hover { background: rgba(255, 255, 255, 0.3); }
.wrap { max-width: 1120px; margin: 0 auto; padding: 0 24px; }
main { padding: 20px 0 40px; }
section { background: var(--card); border-radius: 14px; padding: 20px 24px; margin: 18px 0;
          box-shadow: 0 1px 2px rgba(16, 24, 40, 0.06), 0 1px 8px rgba(16, 24, 40, 0.04); }
h2 { margin: 0 0 6px; font-size: 19px; }
h3 { margin: 18px 0 6px; font-size: 15px; }
p.note { margin: 2px 0 12px; color: var(--muted); font-size: 13.5px; max-width: 900px; }
.cards { display: grid; grid-template-columns: repeat(auto-fit, minmax(150px, 1fr)); gap: 12px; margin-top: 12px; }
.card { border: 1px solid var(--line); border-radius: 12px; padding: 12px 14px; }
.card .k { color: var(--muted); font-size: 12.5px; text-transform: uppercase; letter-spacing: 0.5px; }
.card .v { font-size: 28px; font-weight: 650; font-variant-numeric: tabular-nums; }
.card .s { color: var(--muted); font-size: 12px; }
table { border-collapse: collapse; width: 100%; font-size: 13.5px; font-variant-numeric: tabular-nums; margin: 6px 0 4px; }
th, td { padding: 7px 10px; border-bottom: 1px solid var(--line); text-align: right; white-space: nowrap; }
th:first-child, td:first-child { text-align: left; }
th { color: var(--muted); font-weight: 600; font-size: 12.5px; background: #fafbfc; }
tr:hover td { background: #f8fafc; }
td.na { color: #9ca3af; }
.delta-neg { color: #e11d48; font-size: 12px; margin-left: 6px; }
.delta-pos { color: #059669; font-size: 12px; margin-left: 6px; }
.grid2 { display: grid; grid-template-columns: repeat(auto-fit, minmax(460px, 1fr)); gap: 18px; align-items: start; }
svg.chart { width: 100%; max-width: 860px; display: block; margin: 0 auto; height: auto; background: white; }
svg.chart .grid line { stroke: #eef0f4; stroke-width: 1; }
svg.chart .axis rect, svg.chart .axis line { stroke: #9ca3af; stroke-width: 1; }
svg.chart text { font-family: inherit; fill: #374151; font-size: 12px; }
svg.chart text.label { font-size: 12.5px; fill: #4b5563; font-weight: 600; }
svg.chart text.value { font-size: 10.5px; fill: #4b5563; }
svg.chart text.na { fill: #9ca3af; font-size: 14px; }
svg.chart .legend text { font-size: 12.5px; }
.empty { color: var(--muted); font-style: italic; }
code { background: #f3f4f6; padding: 1px 5px; border-radius: 4px; font-size: 12.5px; }
footer { color: var(--muted); font-size: 12.5px; padding: 0 0 30px; }
ul.failures li { font-size: 13px; margin: 3px 0; }
)CSS";

const char* kPalette[] = {"#2563eb", "#e11d48", "#059669", "#d97706", "#7c3aed", "#0891b2", "#4b5563"};

}  // namespace

const char* reportStyleCss() {
  return kCss;
}

std::string reportColor(std::size_t i) {
  return kPalette[i % (sizeof kPalette / sizeof kPalette[0])];
}

std::string reportCell(double v, int decimals) {
  if (std::isnan(v)) return "<td class=\"na\">&#8211;</td>";
  return "<td>" + fixed(v, decimals) + "</td>";
}

std::string reportDeltaCell(double v, double base) {
  if (std::isnan(v)) return "<td class=\"na\">&#8211;</td>";
  std::string s = "<td>" + fixed(v, 2);
  if (!std::isnan(base)) {
    const double d = v - base;
    s += std::string("<span class=\"") + (d < -0.005 ? "delta-neg" : "delta-pos") + "\">" +
         (d >= 0 ? "+" : "") + fixed(d, 2) + "</span>";
  }
  return s + "</td>";
}

}  // namespace lcpr
