#include "objrecon/core/bcc_drop.hpp"

#include "sorted_distances.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace objrecon {
namespace {

using detail::cutoff_rank;
using detail::cutoff_sorted;
using detail::Sorted;
using detail::sort_values;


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
