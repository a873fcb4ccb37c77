#include "sorted_distances.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <tuple>
#include <utility>

namespace objrecon::detail {
namespace {

/// Number of pairs i < j of the sorted values a[0..m) with a[j] - a[i] <= d, d >= 0; a[m]
/// must be +inf. Branch-free merges of the sequences a[i] + d and a[j]: each step depends on
/// the one before (load, subtract, compare), so the range of i is split into kLanes
/// independent merges that run interleaved.
std::uint64_t count_pairs_le(const float* a, std::size_t m, float d) {
  if (!(d >= 0) || m < 2) return 0;
  constexpr std::size_t kLanes = 4;
  std::size_t i[kLanes], end[kLanes], j[kLanes];
  std::uint64_t c[kLanes];
  for (std::size_t l = 0; l < kLanes; ++l) {
    i[l] = m * l / kLanes;
    end[l] = m * (l + 1) / kLanes;
    const std::size_t i0 = i[l];
    j[l] = static_cast<std::size_t>(
        std::partition_point(a + i0, a + m, [&](const float& x) { return x - a[i0] <= d; }) - a);
    c[l] = 0;
  }
  for (bool any = true; any;) {
    any = false;
    for (std::size_t l = 0; l < kLanes; ++l) {
      const auto active = static_cast<std::size_t>(i[l] < end[l]);
      const auto step_j = active & static_cast<std::size_t>(a[j[l]] - a[i[l]] <= d);
      const std::size_t leave = active & (1 - step_j);
      c[l] += (j[l] - i[l] - 1) & (0 - leave);  // leaving i: it pairs with i+1 .. j-1
      j[l] += step_j;
      i[l] += leave;
      any |= active != 0;
    }
  }
  return c[0] + c[1] + c[2] + c[3];
}

/// The largest pairwise distance <= d (below = true) or the smallest one > d (below = false)
/// of the sorted values a[0..m), a[m] = +inf, d >= 0.
float extreme_distance(const float* a, std::size_t m, float d, bool below) {
  float best = below ? -1.0f : INFINITY;
  std::size_t i = 0, j = 0;
  while (i < m) {
    const auto step_j = static_cast<std::size_t>(a[j] - a[i] <= d);
    if (!step_j) {
      if (below && j > i + 1) best = std::max(best, a[j - 1] - a[i]);
      if (!below && j < m) best = std::min(best, a[j] - a[i]);
    }
    j += step_j;
    i += 1 - step_j;
  }
  return best;
}

/// end[i] = first j > i with a[j] - a[i] > d, for the sorted a[0..m), a[m] = +inf.
void run_ends(const float* a, std::size_t m, float d, std::vector<std::uint32_t>& end) {
  std::size_t i = 0, j = 0;
  while (i < m) {
    const auto step_j = static_cast<std::size_t>(j <= i || a[j] - a[i] <= d);
    end[i] = static_cast<std::uint32_t>(j);
    j += step_j;
    i += 1 - step_j;
  }
}

}  // namespace

/// K of cutoff_distance: the rank of d_c among the pairwise distances, 1-based.
std::uint64_t cutoff_rank(std::size_t m, double fraction) {
  const double pairs = 0.5 * static_cast<double>(m) * static_cast<double>(m - 1);
  const auto k = static_cast<std::uint64_t>(std::llround(fraction * pairs));
  return std::clamp<std::uint64_t>(k, 1, static_cast<std::uint64_t>(pairs));
}

/// Sorts by (value, index). Distances are mapped monotonically to 22-bit keys and sorted by
/// a stable two-pass LSD radix sort (11 bits a pass, O(m)); a final insertion pass orders the
/// rare runs of values that share a key.
Sorted sort_values(const std::vector<float>& n) {
  const std::size_t m = n.size();
  Sorted s;
  s.a.resize(m);
  s.order.resize(m);
  float top = 0;
  bool plain = true;
  for (float x : n) {
    plain &= x >= 0 && std::isfinite(x);
    top = std::max(top, x);
  }
  if (!plain) {  // negative or non-finite values are not distances: comparison sort
    std::vector<std::pair<float, std::uint32_t>> vi(m);
    for (std::size_t i = 0; i < m; ++i) vi[i] = {n[i], static_cast<std::uint32_t>(i)};
    std::sort(vi.begin(), vi.end());
    for (std::size_t p = 0; p < m; ++p) std::tie(s.a[p], s.order[p]) = vi[p];
    return s;
  }
  constexpr int kBits = 11;
  constexpr std::uint32_t kMask = (1u << kBits) - 1;
  const float scale = top > 0 ? static_cast<float>((1u << (2 * kBits)) - 1) / top : 0.0f;
  std::vector<std::uint32_t> key(m), key2(m), idx(m), idx2(m);
  for (std::size_t i = 0; i < m; ++i) {
    key[i] = std::min(static_cast<std::uint32_t>(n[i] * scale), (1u << (2 * kBits)) - 1);
    idx[i] = static_cast<std::uint32_t>(i);
  }
  std::vector<std::uint32_t> count(std::size_t{1} << kBits);
  for (int shift = 0; shift < 2 * kBits; shift += kBits) {
    std::fill(count.begin(), count.end(), 0u);
    for (auto k : key) ++count[(k >> shift) & kMask];
    std::uint32_t sum = 0;
    for (auto& c : count) sum += std::exchange(c, sum);
    for (std::size_t i = 0; i < m; ++i) {
      const std::uint32_t pos = count[(key[i] >> shift) & kMask]++;
      key2[pos] = key[i];
      idx2[pos] = idx[i];
    }
    key.swap(key2);
    idx.swap(idx2);
  }
  for (std::size_t p = 0; p < m; ++p) {
    const std::uint32_t i = idx[p];
    const float v = n[i];
    std::size_t q = p;
    while (q > 0 && (s.a[q - 1] > v || (s.a[q - 1] == v && s.order[q - 1] > i))) {
      s.a[q] = s.a[q - 1];
      s.order[q] = s.order[q - 1];
      --q;
    }
    s.a[q] = v;
    s.order[q] = i;
  }
  return s;
}

/// cutoff_distance over sorted values.
float cutoff_sorted(const std::vector<float>& sorted, double fraction) {
  const std::size_t m = sorted.size();
  if (m < 2) return 0.0f;
  std::vector<float> pad(sorted);
  pad.push_back(INFINITY);  // sentinel for the merges
  const float* a = pad.data();
  const std::uint64_t k = cutoff_rank(m, fraction);
  const double kk = static_cast<double>(k);
  // Invariant: count(lo) < k <= count(hi). Secant steps on the pair count (which grows about
  // linearly in d for small d) through the last two evaluations, with bisection whenever a
  // step fails to halve the bracket, until few pairs lie in (lo, hi]; then select among those.
  float lo = -1.0f, hi = a[m - 1] - a[0];
  double c_lo = 0, c_hi = static_cast<double>(m) * static_cast<double>(m - 1) / 2;
  const double small = 256;  // counting is branch-free and cheap; selecting is not
  // First guess: k pairs need about L = k / m index offsets, so d ~ a typical L-offset gap
  // (median of a strided sample of them).
  const std::size_t L = std::clamp<std::size_t>(static_cast<std::size_t>(kk / static_cast<double>(m)), 1, m - 1);
  std::array<float, 63> sample{};
  std::size_t ns = 0;
  for (std::size_t i = 0; i + L < m && ns < sample.size(); i += std::max<std::size_t>(1, (m - L) / sample.size()))
    sample[ns++] = a[i + L] - a[i];
  std::nth_element(sample.begin(), sample.begin() + static_cast<std::ptrdiff_t>(ns / 2), sample.begin() + static_cast<std::ptrdiff_t>(ns));
  float mid = sample[ns / 2];
  double px = 0, pc = 0;  // previous evaluation for the secant; the origin to start with
  bool bisect = false;
  for (int it = 0; it < 200 && c_hi - c_lo > small; ++it) {
    const float x0 = std::max(lo, 0.0f);
    if (bisect) mid = 0.5f * (x0 + hi);
    if (!(mid > lo && mid < hi)) mid = 0.5f * (x0 + hi);
    if (!(mid > lo && mid < hi)) return hi;  // no float strictly between: all of (lo, hi] is hi
    const double before = c_hi - c_lo;
    const auto c = static_cast<double>(count_pairs_le(a, m, mid));
    if (c == kk) return extreme_distance(a, m, mid, true);       // the k-th is the largest <= mid
    if (c == kk - 1) return extreme_distance(a, m, mid, false);  // ... or the smallest > mid
    if (c >= kk) {
      hi = mid;
      c_hi = c;
    } else {
      lo = mid;
      c_lo = c;
    }
    bisect = (c_hi - c_lo) > 0.5 * before && it > 0;
    // Aim between k-1 and k, so that a step lands on one of the shortcuts above.
    const double target = kk - 0.5;
    const auto next = static_cast<float>(c != pc ? mid + (target - c) * (mid - px) / (c - pc) : 0.5 * (x0 + hi));
    px = mid;
    pc = c;
    mid = next;
  }
  // Enumerate the distances in (lo, hi]: two branch-free merges give, for each i, the run
  // of j with lo < a[j] - a[i] <= hi.
  std::vector<float> cand;
  cand.reserve(static_cast<std::size_t>(c_hi - c_lo) + 1);
  std::vector<std::uint32_t> j_lo(m), j_hi(m);
  run_ends(a, m, std::max(lo, 0.0f), j_lo);
  run_ends(a, m, hi, j_hi);
  for (std::size_t i = 0; i < m; ++i) {
    std::size_t j = std::max<std::size_t>(j_lo[i], i + 1);
    if (lo < 0) j = i + 1;  // nothing is <= lo: every pair up to hi counts
    for (; j < j_hi[i]; ++j) cand.push_back(a[j] - a[i]);
  }
  const auto r = static_cast<std::ptrdiff_t>(k - static_cast<std::uint64_t>(c_lo) - 1);
  std::nth_element(cand.begin(), cand.begin() + r, cand.end());
  return cand[static_cast<std::size_t>(r)];
}

}  // namespace objrecon::detail
