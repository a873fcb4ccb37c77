// Shared by batch.cpp and batch_merge.cpp: how digests are written in the JSON files.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>

namespace objrecon::pipeline::detail {

/// 16 lower-case hex digits.
[[nodiscard]] inline std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace objrecon::pipeline::detail
