#include "objrecon/core/bcc_drop.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>
#include <tuple>
#include <utility>
#include <stdexcept>

namespace objrecon {
namespace {

/// K of cutoff_distance: the rank of d_c among the pairwise distances, 1-based.
std::uint64_t cutoff_rank(std::size_t m, double fraction) {
  const double pairs = 0.5 * static_cast<double>(m) * static_cast<double>(m - 1);
  const auto k = static_cast<std::uint64_t>(std::llround(fraction * pairs));
  return std::clamp<std::uint64_t>(k, 1, static_cast<std::uint64_t>(pairs));
}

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

/// n sorted ascending, ties by index, with the permutation: a[p] = n[order[p]].
struct Sorted {
  std::vector<float> a;
  std::vector<std::uint32_t> order;
};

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

std::int64_t argmax_first(const std::vector<float>& delta) {
  std::int64_t s = -1;
  float best = -1.0f;  // Algorithm 1, line 4: delta_max <- -1.
  for (std::size_t i = 0; i < delta.size(); ++i) {
    if (delta[i] > best) {  // lines 9-11
      best = delta[i];
      s = static_cast<std::int64_t>(i);
    }
  }
  return s;
}

DensityPeaks density_peaks_sorted(const Sorted& sorted, float dc) {
  const std::vector<float>& a = sorted.a;
  const std::vector<std::uint32_t>& order = sorted.order;
  const std::size_t m = a.size();
  DensityPeaks r;
  r.rho.assign(m, 0);
  r.delta.assign(m, 0.0);
  r.higher.assign(m, -1);
  if (m == 0) return r;
  // first[p]: the first sorted position holding the value a[p] (lowest index among ties).
  std::vector<std::size_t> first(m, 0);
  for (std::size_t p = 1; p < m; ++p) first[p] = a[p] == a[p - 1] ? first[p - 1] : p;

  // Eq. (10) by two pointers: neighbours of sorted position p are the run [lo, hi).
  std::vector<std::int32_t> rho_s(m, 0);
  if (dc > 0) {  // dc <= 0: no pair is closer than dc
    // Branch-free merges: lo(p) = first q with a[p] - a[q] - dc < 0, hi(p) = first q > p with
    // a[q] - a[p] - dc >= 0; the neighbours of p are the run [lo, hi) without p.
    std::vector<std::uint32_t> lo_end(m), hi_end(m);
    std::size_t p = 0, q = 0;
    while (p < m) {
      const bool step_q = q < p && a[p] - a[q] - dc >= 0;
      lo_end[p] = static_cast<std::uint32_t>(q);
      q += step_q;
      p += !step_q;
    }
    p = 0;
    q = 0;
    while (p < m) {
      const bool step_q = q < m && (q <= p || a[q] - a[p] - dc < 0);
      hi_end[p] = static_cast<std::uint32_t>(q);
      q += step_q;
      p += !step_q;
    }
    for (std::size_t t = 0; t < m; ++t) rho_s[t] = static_cast<std::int32_t>(hi_end[t] - lo_end[t] - 1);
  }

  // Eq. (11): nearest strictly denser point to the left and to the right (monotone stacks).
  std::vector<std::int64_t> left(m, -1), right(m, -1), stack;
  stack.reserve(m);
  for (std::size_t p = 0; p < m; ++p) {
    while (!stack.empty() && rho_s[static_cast<std::size_t>(stack.back())] <= rho_s[p]) stack.pop_back();
    left[p] = stack.empty() ? -1 : stack.back();
    stack.push_back(static_cast<std::int64_t>(p));
  }
  stack.clear();
  for (std::size_t p = m; p-- > 0;) {
    while (!stack.empty() && rho_s[static_cast<std::size_t>(stack.back())] <= rho_s[p]) stack.pop_back();
    right[p] = stack.empty() ? -1 : stack.back();
    stack.push_back(static_cast<std::int64_t>(p));
  }
  for (std::size_t p = 0; p < m; ++p) {
    const std::size_t i = order[p];
    r.rho[i] = rho_s[p];
    float best = INFINITY;
    std::int64_t h = -1;
    auto consider = [&](std::int64_t q) {
      if (q < 0) return;
      // Equal values share rho, so the nearest denser point on a side is unique in value;
      // among equal values take the lowest original index, as the oracle does.
      const float d = std::fabs(a[p] - a[static_cast<std::size_t>(q)]);
      const auto idx = static_cast<std::int64_t>(order[first[static_cast<std::size_t>(q)]]);
      if (d < best || (d == best && idx < h)) {
        best = d;
        h = idx;
      }
    };
    consider(left[p]);
    consider(right[p]);
    r.higher[i] = h;
    r.delta[i] = h >= 0 ? best : std::max(a[p] - a.front(), a.back() - a[p]);
  }
  r.s = argmax_first(r.delta);
  return r;
}


}  // namespace

BccMode parse_bcc_mode(const std::string& s) {
  if (s == "paper") return BccMode::Paper;
  if (s == "cluster") return BccMode::Cluster;
  if (s == "none") return BccMode::None;
  throw std::invalid_argument("unknown BCC-Drop mode '" + s + "' (expected paper, cluster or none)");
}

std::string to_string(BccMode m) {
  switch (m) {
    case BccMode::Paper: return "paper";
    case BccMode::Cluster: return "cluster";
    case BccMode::None: return "none";
  }
  return "?";
}

void BccDropParams::validate() const {
  if (!(neighbor_fraction > 0 && neighbor_fraction < 1))
    throw std::invalid_argument("bcc: neighbor_fraction must be in (0, 1)");
  if (!(lambda > 0) || !std::isfinite(lambda)) throw std::invalid_argument("bcc: lambda must be > 0");
  if (!(gap_min_m >= 0) || !(gap_dc_factor >= 0))
    throw std::invalid_argument("bcc: gap_min_m and gap_dc_factor must be >= 0");
  if (!(keep_cluster_fraction > 0 && keep_cluster_fraction <= 1))
    throw std::invalid_argument("bcc: keep_cluster_fraction must be in (0, 1]");
}

float cutoff_distance_naive(const std::vector<float>& n, double fraction) {
  const std::size_t m = n.size();
  if (m < 2) return 0.0;
  std::vector<float> d;
  d.reserve(m * (m - 1) / 2);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j) d.push_back(std::fabs(n[i] - n[j]));
  const std::size_t k = cutoff_rank(m, fraction) - 1;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  return d[k];
}

float cutoff_distance(const std::vector<float>& n, double fraction) {
  std::vector<float> a(n);
  std::sort(a.begin(), a.end());
  return cutoff_sorted(a, fraction);
}

DensityPeaks density_peaks_naive(const std::vector<float>& n, float dc) {
  const std::size_t m = n.size();
  DensityPeaks r;
  r.rho.assign(m, 0);
  r.delta.assign(m, 0.0);
  r.higher.assign(m, -1);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < m; ++j)
      if (j != i && std::fabs(n[i] - n[j]) - dc < 0) ++r.rho[i];  // Eq. (10), N(x)=1 iff x<0
  for (std::size_t i = 0; i < m; ++i) {
    float best = INFINITY, far = 0.0f;
    for (std::size_t j = 0; j < m; ++j) {
      const float d = std::fabs(n[i] - n[j]);
      far = std::max(far, d);
      // Eq. (11); among equidistant denser points the lower index wins.
      if (r.rho[j] > r.rho[i] && d < best) {
        best = d;
        r.higher[i] = static_cast<std::int64_t>(j);
      }
    }
    r.delta[i] = r.higher[i] >= 0 ? best : far;
  }
  r.s = argmax_first(r.delta);
  return r;
}

DensityPeaks density_peaks(const std::vector<float>& n, float dc) {
  return density_peaks_sorted(sort_values(n), dc);
}


std::vector<float> centroid_distances(const std::vector<Eigen::Vector3f>& points,
                                       Eigen::Vector3d* centroid) {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  for (const auto& p : points) p0 += p.cast<double>();
  if (!points.empty()) p0 /= static_cast<double>(points.size());  // Algorithm 1, line 4
  std::vector<float> n(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    n[i] = static_cast<float>((points[i].cast<double>() - p0).norm());
  if (centroid) *centroid = p0;
  return n;
}

BccDropResult bcc_drop(const std::vector<Eigen::Vector3f>& points, const BccDropParams& params) {
  BccDropResult res;
  const std::size_t m = points.size();
  res.keep.assign(m, 1);
  res.kept = m;
  if (m == 0) return res;
  const std::vector<float> n = centroid_distances(points, &res.centroid);
  if (params.mode == BccMode::None || m < std::max<std::size_t>(params.min_points, 2)) {
    res.radius = *std::max_element(n.begin(), n.end());
    return res;
  }
  const Sorted sorted = sort_values(n);  // sorted once, shared by every step below
  const float dc = cutoff_sorted(sorted.a, params.neighbor_fraction);
  res.dc = dc;
  if (params.mode == BccMode::Paper) {
    const DensityPeaks dp = density_peaks_sorted(sorted, dc);
    res.radius = params.lambda * n[static_cast<std::size_t>(dp.s)];
    res.kept = 0;
    for (std::size_t i = 0; i < m; ++i) {
      res.keep[i] = n[i] < res.radius ? 1 : 0;  // Algorithm 1, line 16
      res.kept += res.keep[i];
    }
    return res;
  }

  // Cluster mode. Density-peak assignment over n alone splits a continuous distribution at
  // every density fluctuation, so clusters are the runs of sorted n that no gap wider than
  // g separates (single linkage at scale g >= d_c); the largest run is the object.
  const double gap = std::max(params.gap_min_m, params.gap_dc_factor * res.dc);
  std::vector<std::int64_t> cluster(m, -1);
  std::vector<std::size_t> sizes(1, 0);
  for (std::size_t p = 0; p < m; ++p) {
    if (p > 0 && sorted.a[p] - sorted.a[p - 1] > gap) sizes.push_back(0);
    cluster[sorted.order[p]] = static_cast<std::int64_t>(sizes.size() - 1);
    ++sizes.back();
  }
  const std::size_t largest = *std::max_element(sizes.begin(), sizes.end());
  const double keep_min = params.keep_cluster_fraction * static_cast<double>(m);
  res.kept = 0;
  res.radius = 0;
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t sz = sizes[static_cast<std::size_t>(cluster[i])];
    res.keep[i] = (sz == largest || static_cast<double>(sz) >= keep_min) ? 1 : 0;
    if (res.keep[i]) {
      ++res.kept;
      res.radius = std::max(res.radius, static_cast<double>(n[i]));
    }
  }
  return res;
}

std::vector<Eigen::Vector3f> normalize_minmax(const std::vector<Eigen::Vector3f>& points) {
  if (points.empty()) return {};
  Eigen::Vector3f lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::vector<Eigen::Vector3f> out(points.size());
  const Eigen::Vector3f ext = hi - lo;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int a = 0; a < 3; ++a)
      out[i][a] = ext[a] > 0 ? (points[i][a] - lo[a]) / ext[a] : 0.0f;  // Eq. (12)-(14)
  return out;
}

}  // namespace objrecon
