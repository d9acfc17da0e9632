#include "train/FrameFailureText.hpp"

#include <sstream>

#include "pipeline/DescriptorPipeline.hpp"

namespace lcpr {

std::string encodeFrameFailures(const std::vector<FrameFailure>& failures, std::size_t offset) {
  std::string s;
  for (const FrameFailure& f : failures) {
    std::string message = f.message;
    for (char& c : message)
      if (c == '\n' || c == '\t') c = ' ';
    s += std::to_string(f.index + offset) + "\t" + f.token + "\t" + message + "\n";
  }
  return s;
}

void decodeFrameFailures(const std::string& text, std::vector<FrameFailure>& out) {
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto a = line.find('\t');
    if (a == std::string::npos) continue;
    const auto b = line.find('\t', a + 1);
    if (b == std::string::npos || line.find_first_not_of("0123456789") != a || a == 0) continue;
    out.push_back({std::stoul(line.substr(0, a)), line.substr(a + 1, b - a - 1), line.substr(b + 1)});
  }
}

}  // namespace lcpr
