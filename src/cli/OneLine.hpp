#pragma once
// Error messages as the CLI prints them: one line of bounded length, whatever the message holds
// (an option value of megabytes, a library's multi-line trace).
#include <cstddef>
#include <string>

namespace lcpr::cli {

/// `message` with line breaks and tabs as spaces, cut to at most `limit` characters, the middle
/// replaced by " ... " (the start names the file or option, the end the problem).
inline std::string oneLine(const std::string& message, std::size_t limit = 600) {
  std::string s = message;
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  if (s.size() <= limit) return s;
  const auto continuation = [&](std::size_t i) { return (static_cast<unsigned char>(s[i]) & 0xC0) == 0x80; };
  std::size_t head = limit * 2 / 3, from = s.size() - (limit - head - 5);
  while (head > 0 && continuation(head)) --head;  // never cut a UTF-8 sequence
  while (from < s.size() && continuation(from)) ++from;
  return s.substr(0, head) + " ... " + s.substr(from);
}

}  // namespace lcpr::cli
