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

/// Number of pairs i < j of the sorted values a with a[j] - a[i] <= d (two pointers).
std::uint64_t count_pairs_le(const std::vector<double>& a, double d) {
  std::uint64_t c = 0;
  std::size_t j = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (j < i + 1) j = i + 1;
    while (j < a.size() && a[j] - a[i] <= d) ++j;
    c += j - i - 1;
  }
  return c;
}

/// n sorted ascending, ties by index, with the permutation: a[p] = n[order[p]].
struct Sorted {
  std::vector<double> a;
  std::vector<std::uint32_t> order;
};

/// Sorts by (value, index). Distances are non-negative, so their float32 images sort as
/// unsigned integers: an LSD radix sort on those (11 bits a pass, stable) orders everything
/// except values that round to the same float, which a final insertion pass fixes in O(m).
Sorted sort_values(const std::vector<double>& n) {
  const std::size_t m = n.size();
  Sorted s;
  s.a.resize(m);
  s.order.resize(m);
  std::vector<std::uint32_t> key(m), key2(m), idx(m), idx2(m);
  bool plain = true;
  for (std::size_t i = 0; i < m; ++i) {
    plain &= n[i] >= 0 && std::isfinite(n[i]) && !std::signbit(n[i]);
    const float f = static_cast<float>(n[i]);
    std::memcpy(&key[i], &f, sizeof(float));
    idx[i] = static_cast<std::uint32_t>(i);
  }
  if (!plain) {  // negative or non-finite values are not distances: comparison sort
    std::vector<std::pair<double, std::uint32_t>> vi(m);
    for (std::size_t i = 0; i < m; ++i) vi[i] = {n[i], static_cast<std::uint32_t>(i)};
    std::sort(vi.begin(), vi.end());
    for (std::size_t p = 0; p < m; ++p) std::tie(s.a[p], s.order[p]) = vi[p];
    return s;
  }
  constexpr int kBits = 11;
  constexpr std::uint32_t kMask = (1u << kBits) - 1;
  std::uint32_t all_or = 0, all_and = ~0u;
  for (auto k : key) {
    all_or |= k;
    all_and &= k;
  }
  std::vector<std::uint32_t> count(std::size_t{1} << kBits);
  for (int shift = 0; shift < 32; shift += kBits) {
    if ((((all_or ^ all_and) >> shift) & kMask) == 0) continue;  // digit equal in every key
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
    s.a[p] = n[idx[p]];
    s.order[p] = idx[p];
  }
  // Insertion pass on (double, index): only runs of equal float keys can be out of order.
  for (std::size_t p = 1; p < m; ++p) {
    const double v = s.a[p];
    const std::uint32_t i = s.order[p];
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
double cutoff_sorted(const std::vector<double>& a, double fraction) {
  const std::size_t m = a.size();
  if (m < 2) return 0.0;
  const std::uint64_t k = cutoff_rank(m, fraction);
  const double kk = static_cast<double>(k);
  // Invariant: count(lo) < k <= count(hi). Secant steps on the pair count (which grows about
  // linearly in d for small d) through the last two evaluations, with bisection whenever a
  // step fails to halve the bracket, until few pairs lie in (lo, hi]; then select among those.
  double lo = -1.0, hi = a.back() - a.front();
  double c_lo = 0, c_hi = static_cast<double>(m) * static_cast<double>(m - 1) / 2;
  const double small = 2.0 * static_cast<double>(m) + 64;
  // First guess: k pairs need about L = k / m index offsets, so d ~ a typical L-offset gap
  // (median of a strided sample of them).
  const std::size_t L = std::clamp<std::size_t>(static_cast<std::size_t>(kk / static_cast<double>(m)), 1, m - 1);
  std::array<double, 63> sample{};
  std::size_t ns = 0;
  for (std::size_t i = 0; i + L < m && ns < sample.size(); i += std::max<std::size_t>(1, (m - L) / sample.size()))
    sample[ns++] = a[i + L] - a[i];
  std::nth_element(sample.begin(), sample.begin() + static_cast<std::ptrdiff_t>(ns / 2), sample.begin() + static_cast<std::ptrdiff_t>(ns));
  double mid = sample[ns / 2];
  double px = 0, pc = 0;  // previous evaluation for the secant; the origin to start with
  bool bisect = false;
  for (int it = 0; it < 200 && c_hi - c_lo > small; ++it) {
    const double x0 = std::max(lo, 0.0);
    if (bisect) mid = 0.5 * (x0 + hi);
    if (!(mid > lo && mid < hi)) mid = 0.5 * (x0 + hi);
    if (!(mid > lo && mid < hi)) return hi;  // no double strictly between: all of (lo, hi] is hi
    const double before = c_hi - c_lo;
    const auto c = static_cast<double>(count_pairs_le(a, mid));
    if (c >= kk) {
      hi = mid;
      c_hi = c;
    } else {
      lo = mid;
      c_lo = c;
    }
    bisect = (c_hi - c_lo) > 0.5 * before && it > 0;
    const double next = c != pc ? mid + (kk - c) * (mid - px) / (c - pc) : 0.5 * (x0 + hi);
    px = mid;
    pc = c;
    mid = next;
  }
  std::vector<double> cand;
  cand.reserve(static_cast<std::size_t>(c_hi - c_lo) + 1);
  std::size_t j_lo = 0, j_hi = 0;
  for (std::size_t i = 0; i < m; ++i) {
    if (j_lo < i + 1) j_lo = i + 1;
    if (j_hi < i + 1) j_hi = i + 1;
    while (j_lo < m && a[j_lo] - a[i] <= lo) ++j_lo;
    while (j_hi < m && a[j_hi] - a[i] <= hi) ++j_hi;
    for (std::size_t j = j_lo; j < j_hi; ++j) cand.push_back(a[j] - a[i]);
  }
  const auto r = static_cast<std::ptrdiff_t>(k - static_cast<std::uint64_t>(c_lo) - 1);
  std::nth_element(cand.begin(), cand.begin() + r, cand.end());
  return cand[static_cast<std::size_t>(r)];
}

std::int64_t argmax_first(const std::vector<double>& delta) {
  std::int64_t s = -1;
  double best = -1.0;  // Algorithm 1, line 4: delta_max <- -1.
  for (std::size_t i = 0; i < delta.size(); ++i) {
    if (delta[i] > best) {  // lines 9-11
      best = delta[i];
      s = static_cast<std::int64_t>(i);
    }
  }
  return s;
}

DensityPeaks density_peaks_sorted(const Sorted& sorted, double dc) {
  const std::vector<double>& a = sorted.a;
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
  std::size_t lo = 0, hi = 0;
  for (std::size_t p = 0; p < m && dc > 0; ++p) {  // dc <= 0: no pair is closer than dc
    while (a[p] - a[lo] - dc >= 0) ++lo;
    if (hi < p + 1) hi = p + 1;
    while (hi < m && a[hi] - a[p] - dc < 0) ++hi;
    rho_s[p] = static_cast<std::int32_t>(hi - lo - 1);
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
    double best = INFINITY;
    std::int64_t h = -1;
    auto consider = [&](std::int64_t q) {
      if (q < 0) return;
      // Equal values share rho, so the nearest denser point on a side is unique in value;
      // among equal values take the lowest original index, as the oracle does.
      const double d = std::fabs(a[p] - a[static_cast<std::size_t>(q)]);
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

double cutoff_distance_naive(const std::vector<double>& n, double fraction) {
  const std::size_t m = n.size();
  if (m < 2) return 0.0;
  std::vector<double> d;
  d.reserve(m * (m - 1) / 2);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j) d.push_back(std::fabs(n[i] - n[j]));
  const std::size_t k = cutoff_rank(m, fraction) - 1;
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  return d[k];
}

double cutoff_distance(const std::vector<double>& n, double fraction) {
  std::vector<double> a(n);
  std::sort(a.begin(), a.end());
  return cutoff_sorted(a, fraction);
}

DensityPeaks density_peaks_naive(const std::vector<double>& n, double dc) {
  const std::size_t m = n.size();
  DensityPeaks r;
  r.rho.assign(m, 0);
  r.delta.assign(m, 0.0);
  r.higher.assign(m, -1);
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = 0; j < m; ++j)
      if (j != i && std::fabs(n[i] - n[j]) - dc < 0) ++r.rho[i];  // Eq. (10), N(x)=1 iff x<0
  for (std::size_t i = 0; i < m; ++i) {
    double best = INFINITY, far = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
      const double d = std::fabs(n[i] - n[j]);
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

DensityPeaks density_peaks(const std::vector<double>& n, double dc) {
  return density_peaks_sorted(sort_values(n), dc);
}


std::vector<double> centroid_distances(const std::vector<Eigen::Vector3f>& points,
                                       Eigen::Vector3d* centroid) {
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  for (const auto& p : points) p0 += p.cast<double>();
  if (!points.empty()) p0 /= static_cast<double>(points.size());  // Algorithm 1, line 4
  std::vector<double> n(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) n[i] = (points[i].cast<double>() - p0).norm();
  if (centroid) *centroid = p0;
  return n;
}

BccDropResult bcc_drop(const std::vector<Eigen::Vector3f>& points, const BccDropParams& params) {
  BccDropResult res;
  const std::size_t m = points.size();
  res.keep.assign(m, 1);
  res.kept = m;
  if (m == 0) return res;
  const std::vector<double> n = centroid_distances(points, &res.centroid);
  if (params.mode == BccMode::None || m < std::max<std::size_t>(params.min_points, 2)) {
    res.radius = *std::max_element(n.begin(), n.end());
    return res;
  }
  const Sorted sorted = sort_values(n);  // sorted once, shared by every step below
  res.dc = cutoff_sorted(sorted.a, params.neighbor_fraction);
  if (params.mode == BccMode::Paper) {
    const DensityPeaks dp = density_peaks_sorted(sorted, res.dc);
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
      res.radius = std::max(res.radius, n[i]);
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
