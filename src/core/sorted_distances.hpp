// Sorted 1D distances for BCC-Drop: an O(m) radix sort and branch-free pair counting, which
// give the exact cut-off distance d_c of Eq. (10) in O(m) passes. Internal to objrecon::core.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace objrecon::detail {

/// n sorted ascending, ties by index, with the permutation: a[p] = n[order[p]].
struct Sorted {
  std::vector<float> a;
  std::vector<std::uint32_t> order;
};

/// Sorts by (value, index) in O(m) for non-negative finite values (else a comparison sort).
[[nodiscard]] Sorted sort_values(const std::vector<float>& n);

/// The K-th smallest of the m(m-1)/2 pairwise distances of the sorted values,
/// K = max(1, round(fraction * m(m-1)/2)); 0 for m < 2.
[[nodiscard]] float cutoff_sorted(const std::vector<float>& sorted, double fraction);

/// K of cutoff_sorted: the rank of d_c among the pairwise distances, 1-based.
[[nodiscard]] std::uint64_t cutoff_rank(std::size_t m, double fraction);

}  // namespace objrecon::detail
