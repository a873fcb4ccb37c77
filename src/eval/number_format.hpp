// Internal: how the reports write numbers (Markdown text and JSON values).
#pragma once

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

namespace objrecon::eval::detail {

/// Fixed-point text with `decimals` digits; "-" for NaN or infinity.
[[nodiscard]] inline std::string fmt(double x, int decimals) {
  if (!std::isfinite(x)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  return buf;
}

/// The number as JSON; null for NaN or infinity.
[[nodiscard]] inline nlohmann::json num(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

}  // namespace objrecon::eval::detail
