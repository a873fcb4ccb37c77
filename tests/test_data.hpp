// Locating ../shared/data from tests. Missing data fails under CI=true and skips elsewhere.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace objrecon::testing {

inline std::filesystem::path data_dir() {
  if (const char* env = std::getenv("OBJRECON_DATA_DIR")) return env;
  return OBJRECON_DATA_DIR;
}

inline bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

}  // namespace objrecon::testing

/// Use at the top of a test: fails under CI=true and skips elsewhere when `rel` is missing.
#define OBJRECON_REQUIRE_DATA(rel)                                                          \
  do {                                                                                     \
    const auto objrecon_p_ = ::objrecon::testing::data_dir() / (rel);                       \
    if (!std::filesystem::exists(objrecon_p_)) {                                           \
      if (::objrecon::testing::in_ci()) FAIL() << "shared data missing: " << objrecon_p_;  \
      GTEST_SKIP() << "shared data missing (" << objrecon_p_                               \
                   << "); set OBJRECON_DATA_DIR or place ../shared beside the repository";  \
    }                                                                                      \
  } while (0)
