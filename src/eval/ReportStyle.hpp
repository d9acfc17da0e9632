#pragma once
// The style sheet of lcpr's HTML pages (the evaluation report and the comparison of runs): inline
// CSS, so that each page is one self-contained file.

namespace lcpr {

/// The CSS text, for a <style> element.
const char* reportStyleCss();

}  // namespace lcpr
