// Internal: rounding without library calls (std::floor / std::round are calls without SSE4.1).
#pragma once

#include <cstdint>

namespace objrecon::synth::detail {

/// floor(x) for |x| < 2^62.
[[nodiscard]] inline std::int64_t floor_i64(double x) {
  const auto i = static_cast<std::int64_t>(x);
  return x < static_cast<double>(i) ? i - 1 : i;
}

/// ceil(x) for |x| < 2^62.
[[nodiscard]] inline std::int64_t ceil_i64(double x) {
  const auto i = static_cast<std::int64_t>(x);
  return x > static_cast<double>(i) ? i + 1 : i;
}

/// x rounded to the nearest multiple of q, for x >= 0 and inv_q = 1 / q > 0.
[[nodiscard]] inline double quantise(double x, double q, double inv_q) {
  return static_cast<double>(static_cast<std::int64_t>(x * inv_q + 0.5)) * q;
}

}  // namespace objrecon::synth::detail
