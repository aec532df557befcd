// Helpers shared by the perception tests.
#pragma once

#include "participants/lib/scene/scene.hpp"

#include <cstdlib>
#include <string>

namespace vlrr::perception::testing {

inline std::string source_dir() {
  if (const char* d = std::getenv("VLRR_SOURCE_DIR")) return d;
  const std::string f = __FILE__;  // .../participants/lib/perception/test_util.hpp
  return f.substr(0, f.rfind("/participants/"));
}

inline Scene paper_scene(int n) { return load_scene(source_dir() + "/scenes/scene" + std::to_string(n) + ".yaml"); }

}  // namespace vlrr::perception::testing
