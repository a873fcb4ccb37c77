#include "objrecon/eval/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

#include "objrecon/core/camera.hpp"
#include "objrecon/eval/distance_transform.hpp"

namespace objrecon::eval {

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("EvalParams: " + what);
}

template <typename A, typename B>
void require_same_size(const Image<A>& a, const Image<B>& b, const char* fn, const char* what) {
  if (!a.same_size(b)) {
    std::ostringstream os;
    os << fn << ": " << what << " are " << a.width << "x" << a.height << " and " << b.width << "x" << b.height;
    throw std::invalid_argument(os.str());
  }
}

double quantile(const std::vector<double>& sorted, double q) {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double f = pos - static_cast<double>(lo);
  return sorted[lo] + f * (sorted[hi] - sorted[lo]);
}

}  // namespace

void EvalParams::validate() const {
  require(pairs >= 12, "pairs (J) must be >= 12 (Sec. 3.4), got " + std::to_string(pairs));
  require(std::isfinite(contour_band_px) && contour_band_px >= 0,
          "contour_band_px must be finite and >= 0, got " + std::to_string(contour_band_px));
  require(std::isfinite(min_gt_length_m) && min_gt_length_m > 0,
          "min_gt_length_m must be finite and > 0, got " + std::to_string(min_gt_length_m));
  require(max_tries_per_pair >= 1, "max_tries_per_pair must be >= 1, got " + std::to_string(max_tries_per_pair));
  require(match_iou > 0 && match_iou <= 1, "match_iou must be in (0, 1], got " + std::to_string(match_iou));
  require(std::isfinite(coverage_radius_px) && coverage_radius_px >= 0,
          "coverage_radius_px must be finite and >= 0, got " + std::to_string(coverage_radius_px));
  require(std::isfinite(far_threshold_m) && far_threshold_m > 0,
          "far_threshold_m must be finite and > 0, got " + std::to_string(far_threshold_m));
  require(threads >= 1, "threads must be >= 1, got " + std::to_string(threads));
}

Matching match_instances(const LabelImage& predicted, const LabelImage& gt_label,
                         const std::vector<std::uint16_t>& gt_classes, double min_iou) {
  require_same_size(predicted, gt_label, "match_instances", "the predicted and GT label images");
  std::map<std::uint16_t, std::size_t> pred_area, gt_area;
  std::map<std::pair<std::uint16_t, std::uint16_t>, std::size_t> inter;  // (gt, pred) -> pixels
  const std::set<std::uint16_t> wanted(gt_classes.begin(), gt_classes.end());
  for (std::size_t i = 0; i < predicted.size(); ++i) {
    const std::uint16_t p = predicted.data[i];
    const std::uint16_t g = wanted.count(gt_label.data[i]) ? gt_label.data[i] : 0;
    if (p) ++pred_area[p];
    if (g) ++gt_area[g];
    if (p && g) ++inter[{g, p}];
  }
  std::vector<std::tuple<double, std::uint16_t, std::uint16_t>> cand;  // (iou, gt, pred)
  for (const auto& [key, n] : inter) {
    const double uni = static_cast<double>(gt_area[key.first] + pred_area[key.second] - n);
    cand.emplace_back(static_cast<double>(n) / uni, key.first, key.second);
  }
  std::sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) > std::get<0>(b);
    return std::make_pair(std::get<1>(a), std::get<2>(a)) < std::make_pair(std::get<1>(b), std::get<2>(b));
  });
  std::map<std::uint16_t, std::pair<std::uint16_t, double>> gt_to_pred;
  std::set<std::uint16_t> used;
  for (const auto& [iou, g, p] : cand) {
    if (iou < min_iou) break;
    if (gt_to_pred.count(g) || used.count(p)) continue;
    gt_to_pred[g] = {p, iou};
    used.insert(p);
  }
  Matching m;
  for (std::uint16_t c : gt_classes) {
    Match x;
    x.class_id = c;
    if (auto it = gt_to_pred.find(c); it != gt_to_pred.end()) {
      x.pred_id = it->second.first;
      x.iou = it->second.second;
    }
    m.objects.push_back(x);
  }
  m.unmatched_predictions = pred_area.size() - used.size();
  return m;
}

// Eq. (15): e_j = |L_rec - L_gt| / L_gt for J sampled segments between contour points.
SegmentErrors segment_length_errors(const std::vector<ObjectPoint>& points, const MaskImage& band,
                                    const DepthImage& gt_depth, const LabelImage& gt_owner, std::uint16_t class_id,
                                    const Intrinsics& K, const EvalParams& params, std::uint64_t seed) {
  require_same_size(band, gt_depth, "segment_length_errors", "the band mask and the GT depth");
  require_same_size(band, gt_owner, "segment_length_errors", "the band mask and the GT owner image");
  SegmentErrors out;
  std::vector<std::size_t> cand;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const int u = points[i].u, v = points[i].v;
    if (!band.inside(u, v) || !band.at(u, v) || gt_owner.at(u, v) != class_id || !(gt_depth.at(u, v) > 0)) continue;
    if (!points[i].p.allFinite()) continue;
    cand.push_back(i);
  }
  out.candidates = cand.size();
  if (cand.size() < 2) return out;
  auto gt_point = [&](const ObjectPoint& q) {
    return backproject(K, q.u, q.v, static_cast<double>(gt_depth.at(q.u, q.v)));
  };
  std::mt19937_64 rng(seed);
  std::set<std::pair<std::size_t, std::size_t>> seen;
  const long long tries = static_cast<long long>(params.pairs) * params.max_tries_per_pair;
  for (long long t = 0; t < tries && static_cast<int>(out.rel.size()) < params.pairs; ++t) {
    std::size_t i = cand[rng() % cand.size()], j = cand[rng() % cand.size()];
    if (i == j) continue;
    if (i > j) std::swap(i, j);
    if (!seen.insert({i, j}).second) continue;
    const double l_gt = (gt_point(points[i]) - gt_point(points[j])).norm();
    if (l_gt < params.min_gt_length_m) continue;
    const double l_rec = (points[i].p.cast<double>() - points[j].p.cast<double>()).norm();
    out.abs_m.push_back(std::abs(l_rec - l_gt));
    out.rel.push_back(std::abs(l_rec - l_gt) / l_gt);
  }
  return out;
}

std::vector<double> point_to_surface(const std::vector<ObjectPoint>& points, const MeshDistance& object_mesh,
                                     const Eigen::Isometry3d& T_cam_obj) {
  const Eigen::Isometry3d T_obj_cam = T_cam_obj.inverse();
  std::vector<Eigen::Vector3d> q;
  q.reserve(points.size());
  for (const auto& p : points) q.push_back(T_obj_cam * p.p.cast<double>());
  return object_mesh.distances(q);
}

Coverage coverage(const std::vector<ObjectPoint>& points, const LabelImage& gt_owner, std::uint16_t class_id,
                  double radius_px) {
  Coverage c;
  MaskImage out_pixels(gt_owner.width, gt_owner.height, 0);
  for (const auto& p : points) {
    if (out_pixels.inside(p.u, p.v)) out_pixels.at(p.u, p.v) = 1;
  }
  const Image<float> dt = distance_transform(out_pixels);
  for (std::size_t i = 0; i < gt_owner.size(); ++i) {
    if (gt_owner.data[i] != class_id) continue;
    ++c.visible;
    if (static_cast<double>(dt.data[i]) <= radius_px) ++c.covered;
  }
  return c;
}

Summary summarize(std::vector<double> values) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (values.empty()) return {nan, nan, nan};
  std::sort(values.begin(), values.end());
  const double sum = std::accumulate(values.begin(), values.end(), 0.0);
  return {sum / static_cast<double>(values.size()), quantile(values, 0.5), quantile(values, 0.95)};
}

Histogram::Histogram(double lo_, double bin_width_, std::size_t bins) : lo(lo_), bin_width(bin_width_) {
  if (!std::isfinite(lo) || !(bin_width > 0) || !std::isfinite(bin_width) || bins == 0) {
    throw std::invalid_argument("Histogram: need a finite lo, bin_width > 0 and >= 1 bin (got lo " +
                                std::to_string(lo) + ", width " + std::to_string(bin_width) + ", " +
                                std::to_string(bins) + " bins)");
  }
  counts.assign(bins, 0);
}

void Histogram::add(double value) {
  if (std::isnan(value)) return;
  if (value < lo) {
    ++underflow;
    return;
  }
  const double b = std::floor((value - lo) / bin_width);
  if (b >= static_cast<double>(counts.size())) {
    ++overflow;
  } else {
    ++counts[static_cast<std::size_t>(b)];
  }
}

void Histogram::add(const Histogram& other) {
  if (other.lo != lo || other.bin_width != bin_width || other.counts.size() != counts.size()) {
    throw std::invalid_argument("Histogram: cannot add histograms with different bins");
  }
  for (std::size_t i = 0; i < counts.size(); ++i) counts[i] += other.counts[i];
  overflow += other.overflow;
  underflow += other.underflow;
}

std::size_t Histogram::total() const {
  std::size_t n = overflow + underflow;
  for (const std::size_t c : counts) n += c;
  return n;
}

}  // namespace objrecon::eval
