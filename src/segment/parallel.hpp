// Private helper of objrecon::segment: splits a row range over an explicit number of threads.
#pragma once

#include <algorithm>
#include <thread>
#include <vector>

namespace objrecon::segment::detail {

/// Calls body(row_begin, row_end) on `threads` contiguous slices of [0, rows); runs inline when
/// threads <= 1. The body must only write rows of its own slice.
template <typename Body>
void parallel_rows(int rows, int threads, const Body& body) {
  const int n = std::max(1, std::min(threads, rows));
  if (n == 1) {
    body(0, rows);
    return;
  }
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(n - 1));
  const int chunk = (rows + n - 1) / n;
  for (int t = 1; t < n; ++t) {
    const int b = t * chunk, e = std::min(rows, b + chunk);
    if (b < e) pool.emplace_back([&body, b, e] { body(b, e); });
  }
  body(0, std::min(rows, chunk));
  for (auto& th : pool) th.join();
}

}  // namespace objrecon::segment::detail
