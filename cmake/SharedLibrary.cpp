// The shared library lcpr::lcpr has no code of its own: it is lcpr_runtime's objects, linked whole
// (src/CMakeLists.txt). CMake needs one source file per library target; this is it.
#include "lcpr/Version.hpp"

extern "C" const char* lcpr_library_version() {
  return LCPR_VERSION_STRING;
}
