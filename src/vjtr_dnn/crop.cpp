#include "objrecon/vjtr_dnn/crop.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace objrecon::vjtr_dnn {
namespace {

int floor_div(int a, int b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

}  // namespace

Crop build_crop(const Frame& f, const MaskImage& mask, const BBox& box, const CropParams& p) {
  if (!f.depth.same_size(f.color) || !mask.same_size(f.depth))
    throw std::invalid_argument(
        "vjtr_dnn::build_crop: colour, depth and mask must have the same size");
  if (box.empty()) throw std::invalid_argument("vjtr_dnn::build_crop: empty box");
  const int n = p.size;
  const int m = std::max(box.width(), box.height());
  const int pad = std::max(2, m / 8);
  Crop c;
  c.side = m + 2 * pad;
  c.u0 = floor_div(box.u0 + box.u1 - c.side, 2);
  c.v0 = floor_div(box.v0 + box.v1 - c.side, 2);
  c.n = n;
  const auto nn = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  std::vector<int> us(static_cast<std::size_t>(n)), vs(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    const int off = static_cast<int>((2LL * k + 1) * c.side / (2LL * n));
    us[static_cast<std::size_t>(k)] = c.u0 + off;
    vs[static_cast<std::size_t>(k)] = c.v0 + off;
  }
  std::vector<float> z(nn, 0.0f);
  std::vector<std::uint8_t> in_mask(nn, 0), valid(nn, 0);
  std::vector<float> med;
  med.reserve(nn);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const std::size_t q = static_cast<std::size_t>(i) * n + j;
      const int u = us[static_cast<std::size_t>(j)], v = vs[static_cast<std::size_t>(i)];
      if (!f.depth.inside(u, v)) continue;
      const float d = f.depth.at(u, v);
      valid[q] = std::isfinite(d) && d >= p.min_depth_m && d <= p.max_depth_m;
      z[q] = valid[q] ? d : 0.0f;
      in_mask[q] = mask.at(u, v) != 0;
      if (in_mask[q] && valid[q]) med.push_back(d);
    }
  }
  if (med.empty()) return c;  // z_med = 0: empty
  const std::size_t mid = (med.size() - 1) / 2;
  std::nth_element(med.begin(), med.begin() + static_cast<std::ptrdiff_t>(mid), med.end());
  c.z_med = med[mid];
  c.x.assign(kCropChannels * nn, 0.0f);
  float* ch[kCropChannels];
  for (int k = 0; k < kCropChannels; ++k) ch[k] = c.x.data() + static_cast<std::size_t>(k) * nn;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const std::size_t q = static_cast<std::size_t>(i) * n + j;
      const int u = us[static_cast<std::size_t>(j)], v = vs[static_cast<std::size_t>(i)];
      if (in_mask[q]) {
        const Rgb8 rgb = f.color.at(u, v);
        ch[0][q] = static_cast<float>(rgb.r) / 255.0f;
        ch[1][q] = static_cast<float>(rgb.g) / 255.0f;
        ch[2][q] = static_cast<float>(rgb.b) / 255.0f;
        ch[5][q] = 1.0f;
        ch[6][q] = ((u + p.lattice_a * v) % p.stride) == 0 ? 1.0f : 0.0f;
      }
      if (valid[q]) {
        ch[3][q] = std::clamp((z[q] - c.z_med) / p.scale_m, -p.clip, p.clip);
      } else {
        ch[4][q] = 1.0f;
      }
    }
  }
  return c;
}

}  // namespace objrecon::vjtr_dnn
