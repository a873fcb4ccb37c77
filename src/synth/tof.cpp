#include "objrecon/synth/tof.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "fast_math.hpp"
#include "objrecon/core/camera.hpp"

namespace objrecon::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

using detail::ceil_i64;
using detail::floor_i64;
using detail::quantise;

void check(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("TofParams: " + what);
}

/// Depth gradient (per depth pixel) of `z` at (u, v) along (du, dv), from neighbours on the
/// same surface; 0 when neither is.
double gradient(const DepthImage& z, int u, int v, int du, int dv, double jump) {
  const float c = z.at(u, v);
  auto same = [&](int x, int y) { return z.inside(x, y) && z.at(x, y) > 0 && std::abs(z.at(x, y) - c) < jump; };
  const bool fwd = same(u + du, v + dv), back = same(u - du, v - dv);
  if (fwd && back) return 0.5 * (z.at(u + du, v + dv) - z.at(u - du, v - dv));
  if (fwd) return z.at(u + du, v + dv) - c;
  if (back) return c - z.at(u - du, v - dv);
  return 0;
}

/// Mean over `ring` of cos(p) cos(q) for neighbours q that lie in front of p's tangent plane
/// and face p (the multipath concavity C of TofParams), in [0, 1].
float concavity(const RenderResult& view, const std::vector<Eigen::Vector3f>& X, std::size_t u, std::size_t v,
                const std::array<Eigen::Vector2i, 16>& ring) {
  const int W = view.depth.width, H = view.depth.height;
  const std::size_t k = view.depth.index(static_cast<int>(u), static_cast<int>(v));
  const Eigen::Vector3f& Xp = X[k];
  Eigen::Vector3f n = view.normal.data[k];
  if (n.dot(Xp) > 0) n = -n;
  float sum = 0;
  for (const auto& d : ring) {
    const int x = static_cast<int>(u) + d.x(), y = static_cast<int>(v) + d.y();
    if (x < 0 || y < 0 || x >= W || y >= H) continue;
    const std::size_t q = view.depth.index(x, y);
    if (view.depth.data[q] <= 0) continue;
    const Eigen::Vector3f dq = X[q] - Xp;
    const float out_p = n.dot(dq);  // q lies in front of p's tangent plane ...
    if (out_p <= 0) continue;
    Eigen::Vector3f nq = view.normal.data[q];
    if (nq.dot(X[q]) > 0) nq = -nq;  // the side the camera (the light source) sees
    const float out_q = -nq.dot(dq);  // ... and faces p
    if (out_q > 0) sum += out_p * out_q / dq.squaredNorm();
  }
  return sum / static_cast<float>(ring.size());
}

}  // namespace

void TofParams::validate() const {
  check(width > 0 && height > 0 && width <= 4096 && height <= 4096, "size must be in 1..4096");
  K.validate();
  check(position_m.allFinite(), "position_m must be finite");
  check(std::isfinite(a0_mm + a1_mm + a2_mm + a3_mm), "noise coefficients must be finite");
  check(max_noise_theta_deg >= 0 && max_noise_theta_deg < 90, "max_noise_theta_deg must be in [0, 90)");
  check(border_gain >= 0 && std::isfinite(border_gain), "border_gain must be >= 0");
  check(edge_jump_m > 0, "edge_jump_m must be > 0");
  check(flying_share >= 0 && flying_share <= 1, "flying_share must be in [0, 1]");
  check(flying_mix_min >= 0 && flying_mix_min <= 0.5, "flying_mix_min must be in [0, 0.5]");
  check(multipath_gain_m >= 0 && std::isfinite(multipath_gain_m), "multipath_gain_m must be >= 0");
  check(multipath_radius_px >= 2 && multipath_radius_px <= 64, "multipath_radius_px must be in 2..64");
  check(grazing_start_deg >= 0 && grazing_end_deg > grazing_start_deg && grazing_end_deg <= 90,
        "need 0 <= grazing_start_deg < grazing_end_deg <= 90");
  check(min_amplitude >= 0 && std::isfinite(min_amplitude), "min_amplitude must be >= 0");
  check(dropout >= 0 && dropout <= 1, "dropout must be in [0, 1]");
  check(quantum_m >= 0 && std::isfinite(quantum_m), "quantum_m must be >= 0");
  check(min_depth_m >= 0 && max_depth_m > min_depth_m, "need 0 <= min_depth_m < max_depth_m");
  check(footprint_scale >= 1 && footprint_scale <= 3, "footprint_scale must be in [1, 3]");
}

double TofParams::axial_sigma_m(double z, double theta, double rho) const {
  const double t = std::min(theta, max_noise_theta_deg * kPi / 180);
  const double g = t / (0.5 * kPi - t);
  const double mm = a0_mm + a1_mm * z + a2_mm * z * z + a3_mm * z * std::sqrt(z) * g * g;
  return std::max(0.0, 1e-3 * mm * (1 + border_gain * rho * rho));
}

TofResult apply_tof_model(const RenderResult& view, const std::vector<double>& ir_albedo, const TofParams& p, Rng& rng,
                          int u0, int v0) {
  p.validate();
  const int W = view.depth.width, H = view.depth.height;
  if (!view.owner.same_size(view.depth) || !view.normal.same_size(view.depth) || u0 < 0 || v0 < 0 ||
      u0 + W > p.width || v0 + H > p.height) {
    throw std::invalid_argument("apply_tof_model: the render does not fit the depth camera window");
  }
  const Intrinsics& K = p.K;
  std::vector<Eigen::Vector3f> X(view.depth.size());
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t k = view.depth.index(u, v);
      X[k] = backproject(K, u + u0, v + v0, view.depth.data[k]).cast<float>();
    }
  }
  // Concavity ring: 8 directions at the full and half radius.
  std::array<Eigen::Vector2i, 16> ring;
  for (int i = 0; i < 8; ++i) {
    const double a = kPi / 4 * i;
    for (int s = 0; s < 2; ++s) {
      const double r = s == 0 ? p.multipath_radius_px : 0.5 * p.multipath_radius_px;
      ring[2 * i + s] = {static_cast<int>(std::lround(r * std::cos(a))), static_cast<int>(std::lround(r * std::sin(a)))};
    }
  }
  std::vector<float> concavity_cache(view.depth.size(), -1.0f);
  BernoulliSequence dropout(p.dropout, rng);
  const double cos_graze = std::cos(p.grazing_start_deg * kPi / 180);
  const double graze_span = (p.grazing_end_deg - p.grazing_start_deg) * kPi / 180;
  TofResult out;
  out.tof = DepthImage(p.width, p.height, 0.0f);
  out.flying = MaskImage(p.width, p.height, 0);
  const std::array<Eigen::Vector2i, 4> nb{Eigen::Vector2i(1, 0), Eigen::Vector2i(-1, 0), Eigen::Vector2i(0, 1),
                                          Eigen::Vector2i(0, -1)};
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const std::size_t k = view.depth.index(u, v);
      const double z = view.depth.data[k];
      if (z <= 0) continue;
      const Eigen::Vector3f& Xp = X[k];
      const double r = Xp.norm();
      Eigen::Vector3f n = view.normal.data[k];
      double c = -n.dot(Xp) / r;
      if (c < 0) n = -n, c = -c;
      c = std::min(c, 1.0);
      const std::uint16_t id = view.owner.data[k];
      const double albedo = id < ir_albedo.size() ? ir_albedo[id] : 0.5;
      if (albedo * c / (r * r) < p.min_amplitude) continue;  // too little light comes back
      double theta = 0;
      if (c < cos_graze) {
        theta = std::acos(c);
        if (rng.uniform() < (theta - p.grazing_start_deg * kPi / 180) / graze_span) continue;
      }
      if (dropout.next()) continue;
      double zm = z;
      double jump = p.edge_jump_m, z_nb = 0;
      for (const auto& d : nb) {
        const int x = u + d.x(), y = v + d.y();
        if (x < 0 || y < 0 || x >= W || y >= H) continue;
        const double zq = view.depth.at(x, y);
        if (zq > 0 && std::abs(zq - z) > jump) jump = std::abs(zq - z), z_nb = zq;
      }
      if (z_nb > 0 && rng.bernoulli(p.flying_share)) {  // the pixel sees both surfaces: mixed phase
        const double a = rng.uniform(p.flying_mix_min, 1 - p.flying_mix_min);
        zm = a * z + (1 - a) * z_nb;
        out.flying.at(u + u0, v + v0) = 1;
      } else if (p.multipath_gain_m > 0) {  // light bounced off nearby surfaces that face this one
        // Concavity varies slowly: it is evaluated at the even-even pixel of each 2x2 block
        // and shared within the block where that pixel is on the same surface.
        const int au = u & ~1, av = v & ~1;
        const std::size_t a = view.depth.index(au, av);
        const bool shared = view.depth.data[a] > 0 && std::abs(view.depth.data[a] - z) < p.edge_jump_m;
        const std::size_t at = shared ? a : k;
        float& cached = concavity_cache[at];
        if (cached < 0) cached = concavity(view, X, at % static_cast<std::size_t>(W), at / static_cast<std::size_t>(W), ring);
        zm += p.multipath_gain_m * cached;
      }
      if (c >= cos_graze) theta = c < 1 ? std::acos(c) : 0.0;
      const double du = (u + u0 - K.cx) / K.cx, dv = (v + v0 - K.cy) / K.cy;
      const double rho2 = 0.5 * (du * du + dv * dv);
      zm += p.axial_sigma_m(z, theta, std::sqrt(rho2)) * rng.normal_fast();
      if (zm < p.min_depth_m || zm > p.max_depth_m) continue;
      if (p.quantum_m > 0) zm = quantise(zm, p.quantum_m, 1 / p.quantum_m);
      out.tof.at(u + u0, v + v0) = static_cast<float>(zm);
    }
  }
  return out;
}

DepthImage register_tof(const DepthImage& tof, const TofParams& p, const Intrinsics& K, int width, int height) {
  p.validate();
  K.validate();
  if (!tof.same_size(p.width, p.height)) throw std::invalid_argument("register_tof: depth image is not width x height");
  DepthImage reg(width, height, 0.0f);
  for (int v = 0; v < tof.height; ++v) {
    for (int u = 0; u < tof.width; ++u) {
      const double z = tof.at(u, v);
      if (z <= 0) continue;
      const Eigen::Vector3d Xc = backproject(p.K, u, v, z) + p.position_m;
      if (Xc.z() <= 0) continue;
      const Eigen::Vector2d q = project(K, Xc);
      const double su = K.fx / p.K.fx * z / Xc.z(), sv = K.fy / p.K.fy * z / Xc.z();  // colour px per depth px
      const double hu = 0.5 * p.footprint_scale * su, hv = 0.5 * p.footprint_scale * sv;
      if (!(std::abs(q.x()) < 1e9 && std::abs(q.y()) < 1e9)) continue;
      const int cu0 = static_cast<int>(std::max<std::int64_t>(0, ceil_i64(q.x() - hu)));
      const int cu1 = static_cast<int>(std::min<std::int64_t>(width - 1, floor_i64(q.x() + hu)));
      const int cv0 = static_cast<int>(std::max<std::int64_t>(0, ceil_i64(q.y() - hv)));
      const int cv1 = static_cast<int>(std::min<std::int64_t>(height - 1, floor_i64(q.y() + hv)));
      if (cu0 > cu1 || cv0 > cv1) continue;
      const double gu = gradient(tof, u, v, 1, 0, p.edge_jump_m) / su, gv = gradient(tof, u, v, 0, 1, p.edge_jump_m) / sv;
      for (int y = cv0; y <= cv1; ++y) {
        for (int x = cu0; x <= cu1; ++x) {
          double zc = Xc.z() + gu * (x - q.x()) + gv * (y - q.y());
          if (zc <= 0) continue;
          float& dst = reg.at(x, y);
          if (dst == 0 || zc < dst) dst = static_cast<float>(zc);
        }
      }
    }
  }
  if (p.quantum_m > 0) {  // the registered image keeps the sensor's quantisation
    const double inv_q = 1 / p.quantum_m;
    for (float& z : reg.data) z = z > 0 ? static_cast<float>(quantise(z, p.quantum_m, inv_q)) : 0.0f;
  }
  return reg;
}

TofResult simulate_tof(const std::vector<RenderObject>& objects, const std::vector<double>& ir_albedo,
                       const Intrinsics& K, int width, int height, const TofParams& p, Rng& rng) {
  p.validate();
  K.validate();
  // The window of depth pixels that can land in the colour image: the colour image corners
  // between the near and far limits, widened by the multipath ring.
  double umin = p.width, umax = 0, vmin = p.height, vmax = 0;
  for (int c = 0; c < 4; ++c) {
    for (const double z : {p.min_depth_m, p.max_depth_m}) {
      const double cu = c & 1 ? width - 1 : 0, cv = c & 2 ? height - 1 : 0;
      const Eigen::Vector2d q = project(p.K, backproject(K, cu, cv, std::max(z, 0.05)) - p.position_m);
      umin = std::min(umin, q.x()), umax = std::max(umax, q.x());
      vmin = std::min(vmin, q.y()), vmax = std::max(vmax, q.y());
    }
  }
  const int margin = p.multipath_radius_px + 3;
  const int u0 = std::clamp(static_cast<int>(std::floor(umin)) - margin, 0, p.width - 1);
  const int v0 = std::clamp(static_cast<int>(std::floor(vmin)) - margin, 0, p.height - 1);
  const int u1 = std::clamp(static_cast<int>(std::ceil(umax)) + margin, u0, p.width - 1);
  const int v1 = std::clamp(static_cast<int>(std::ceil(vmax)) + margin, v0, p.height - 1);

  std::vector<RenderObject> from_tof = objects;
  const Eigen::Isometry3d T_tof_cam(Eigen::Translation3d(-p.position_m));
  for (auto& o : from_tof) o.T_cam_obj = T_tof_cam * o.T_cam_obj;
  Intrinsics Kw = p.K;
  Kw.cx -= u0;
  Kw.cy -= v0;
  RasterParams rp;
  rp.width = u1 - u0 + 1;
  rp.height = v1 - v0 + 1;
  TofResult out = apply_tof_model(render(from_tof, Kw, rp), ir_albedo, p, rng, u0, v0);
  out.registered = register_tof(out.tof, p, K, width, height);
  return out;
}

}  // namespace objrecon::synth
