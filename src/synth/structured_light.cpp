#include "objrecon/synth/structured_light.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "objrecon/core/camera.hpp"

namespace objrecon::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("StructuredLightParams: " + what);
}

/// Pixels within `radius` of a depth edge (a 4-neighbour differing by more than `jump`).
MaskImage near_edges(const DepthImage& z, double jump, int radius) {
  MaskImage near(z.width, z.height, 0);
  for (int v = 0; v < z.height; ++v) {
    for (int u = 0; u < z.width; ++u) {
      const float a = z.at(u, v);
      const bool edge = (u + 1 < z.width && std::abs(z.at(u + 1, v) - a) > jump) ||
                        (v + 1 < z.height && std::abs(z.at(u, v + 1) - a) > jump);
      if (!edge) continue;
      for (int y = std::max(0, v - radius); y <= std::min(z.height - 1, v + 1 + radius); ++y) {
        for (int x = std::max(0, u - radius); x <= std::min(z.width - 1, u + 1 + radius); ++x) near.at(x, y) = 1;
      }
    }
  }
  return near;
}

}  // namespace

void StructuredLightParams::validate() const {
  check(ir_focal_px > 0 && std::isfinite(ir_focal_px), "ir_focal_px must be > 0");
  check(baseline_m > 0 && std::isfinite(baseline_m), "baseline_m must be > 0");
  check(disparity_sigma_px >= 0 && std::isfinite(disparity_sigma_px), "disparity_sigma_px must be >= 0");
  check(disparity_step_px >= 0 && std::isfinite(disparity_step_px), "disparity_step_px must be >= 0");
  check(lateral_sigma_px >= 0 && lateral_sigma_px <= 10, "lateral_sigma_px must be in [0, 10]");
  check(edge_jump_m > 0, "edge_jump_m must be > 0");
  check(max_incidence_deg > 0 && max_incidence_deg <= 90, "max_incidence_deg must be in (0, 90]");
  check(min_ir_albedo >= 0 && min_ir_albedo <= 1, "min_ir_albedo must be in [0, 1]");
  check(dropout >= 0 && dropout <= 1, "dropout must be in [0, 1]");
  check(min_depth_m >= 0 && max_depth_m > min_depth_m, "need 0 <= min_depth_m < max_depth_m");
}

double StructuredLightParams::expected_sigma_m(double z) const {
  const double sd2 = disparity_sigma_px * disparity_sigma_px + disparity_step_px * disparity_step_px / 12.0;
  return z * z / (ir_focal_px * baseline_m) * std::sqrt(sd2);
}

MaskImage projector_shadow(const DepthImage& depth, const Intrinsics& K, const StructuredLightParams& params) {
  const double fb = K.fx * params.baseline_m;  // disparity in colour pixels = fb / z
  MaskImage shadow(depth.width, depth.height, 0);
  for (int v = 0; v < depth.height; ++v) {
    double min_right = std::numeric_limits<double>::infinity();
    for (int u = depth.width - 1; u >= 0; --u) {
      const double z = depth.at(u, v);
      if (z <= 0) continue;
      const double up = u - fb / z;  // column in the projector
      if (up > min_right + 0.25) shadow.at(u, v) = 1;
      min_right = std::min(min_right, up);
    }
  }
  return shadow;
}

DepthImage simulate_structured_light(const RenderResult& view, const Intrinsics& K, const std::vector<double>& ir_albedo,
                                     const StructuredLightParams& params, Rng& rng) {
  params.validate();
  const int W = view.depth.width, H = view.depth.height;
  if (!view.owner.same_size(view.depth) || !view.normal.same_size(view.depth)) {
    throw std::invalid_argument("simulate_structured_light: render images differ in size");
  }
  K.validate();
  const MaskImage shadow = projector_shadow(view.depth, K, params);
  const double lateral = params.lateral_sigma_px * K.fx / params.ir_focal_px;  // colour px
  const MaskImage jitter = near_edges(view.depth, params.edge_jump_m, static_cast<int>(std::ceil(3 * lateral)));
  const double fb = params.ir_focal_px * params.baseline_m;
  const double cos_max = std::cos(params.max_incidence_deg * kPi / 180), cos2_max = cos_max * cos_max;
  const double inv_step = params.disparity_step_px > 0 ? 1.0 / params.disparity_step_px : 0.0;

  BernoulliSequence dropout(params.dropout, rng);
  DepthImage out(W, H, 0.0f);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      int su = u, sv = v;  // the pixel whose surface the sensor reports here
      if (jitter.at(u, v) && lateral > 0) {
        su = std::clamp(u + static_cast<int>(std::lround(lateral * rng.normal_fast())), 0, W - 1);
        sv = std::clamp(v + static_cast<int>(std::lround(lateral * rng.normal_fast())), 0, H - 1);
      }
      const double z = view.depth.at(su, sv);
      if (z <= 0 || shadow.at(su, sv)) continue;
      const std::uint16_t id = view.owner.at(su, sv);
      if (id < ir_albedo.size() && ir_albedo[id] < params.min_ir_albedo) continue;
      const Eigen::Vector3d ray = pixel_ray(K, su, sv);  // |n . ray| / |ray| < cos_max, without the root
      const double nr = view.normal.at(su, sv).cast<double>().dot(ray);
      if (nr * nr < cos2_max * ray.squaredNorm()) continue;
      if (dropout.next()) continue;
      double d = fb / z + params.disparity_sigma_px * rng.normal_fast();
      if (d <= 0) continue;
      if (params.disparity_step_px > 0) {  // round to the sub-pixel step (d > 0)
        d = static_cast<double>(static_cast<std::int64_t>(d * inv_step + 0.5)) * params.disparity_step_px;
        if (d <= 0) continue;
      }
      const double zm = fb / d;
      if (zm < params.min_depth_m || zm > params.max_depth_m) continue;
      out.at(u, v) = static_cast<float>(zm);
    }
  }
  return out;
}

}  // namespace objrecon::synth
