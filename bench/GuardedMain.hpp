#pragma once
// Shared by the benchmark programs: the same error policy as the lcpr executable. An lcpr::Error
// (bad option, missing file, a precision this CPU cannot run), an allocation failure or any other
// exception ends the program with one line "<program>: error: <what>" and exit code 1, never
// with std::terminate's abort. A LibTorch error's text spans lines (a backtrace follows its
// message): its first line is printed.
#include <cstdio>
#include <exception>
#include <new>
#include <string>

namespace lcpr::bench {

/// Runs body(argc, argv) and returns its exit code; an exception becomes one line and 1.
template <typename Body>
int guardedMain(const char* program, int argc, char** argv, Body body) {
  try {
    return body(argc, argv);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: error: out of memory (try smaller sizes or fewer iterations)\n", program);
  } catch (const std::exception& e) {
    const std::string what = e.what();
    std::fprintf(stderr, "%s: error: %s\n", program, what.substr(0, what.find('\n')).c_str());
  } catch (...) {
    std::fprintf(stderr, "%s: error: unknown exception\n", program);
  }
  return 1;
}

}  // namespace lcpr::bench
