#pragma once
// report.html: one self-contained page (inline CSS and SVG; no scripts, fonts or images from
// anywhere) rendered from results.json alone. Sections: summary, precision-recall curves,
// ablation table (several models), occlusion (table and bars per camera and the LiDAR), lighting
// (Recall@1 against brightness; day / night), yaw rotation (Recall@1 against the angle), every
// experiment in one table, unreadable frames, settings. The page is well-formed XML (XHTML
// syntax), so XML tools can read it as well as browsers.
#include <nlohmann/json.hpp>
#include <string>

namespace lcpr {

/// The page for a results document (ResultsJson.hpp's format). Throws lcpr::Error if the
/// document is not an "lcpr-eval" results document.
std::string renderHtmlReport(const nlohmann::json& results);

}  // namespace lcpr
