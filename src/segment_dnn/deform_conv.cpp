#include "objrecon/segment_dnn/deform_conv.hpp"

#include "gemm.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace objrecon::segment_dnn {

void DeformConvShape::validate() const {
  if (in_channels <= 0 || height <= 0 || width <= 0)
    throw std::invalid_argument("DeformConvShape.in_channels/height/width: must be > 0");
  if (out_channels <= 0) throw std::invalid_argument("DeformConvShape.out_channels: must be > 0");
  if (kernel_h <= 0 || kernel_w <= 0) throw std::invalid_argument("DeformConvShape.kernel_h/kernel_w: must be > 0");
  if (stride < 1) throw std::invalid_argument("DeformConvShape.stride: must be >= 1");
  if (padding < 0) throw std::invalid_argument("DeformConvShape.padding: must be >= 0");
  if (dilation < 1) throw std::invalid_argument("DeformConvShape.dilation: must be >= 1");
  if (out_height() <= 0 || out_width() <= 0) throw std::invalid_argument("DeformConvShape: empty output");
}

namespace {

/// Bilinear sample points of one tap at one output position: four flat indices and their
/// weights, the modulation mask folded in. A corner outside the image has index 0 and weight 0
/// (branch-free gathering; finite inputs assumed, as everywhere in the network).
struct Taps {
  int idx[4];
  float w[4];
};

/// torchvision's bilinear_interpolate: zero when (y, x) is at or beyond one pixel outside the image.
Taps sample_taps(float y, float x, int H, int W, float m) {
  Taps t{{0, 0, 0, 0}, {0, 0, 0, 0}};
  if (y <= -1.0f || y >= static_cast<float>(H) || x <= -1.0f || x >= static_cast<float>(W)) return t;
  const int y0 = static_cast<int>(std::floor(y));
  const int x0 = static_cast<int>(std::floor(x));
  const int y1 = y0 + 1, x1 = x0 + 1;
  const float ly = y - static_cast<float>(y0), lx = x - static_cast<float>(x0);
  const float hy = 1.0f - ly, hx = 1.0f - lx;
  const bool iy0 = y0 >= 0, iy1 = y1 <= H - 1, ix0 = x0 >= 0, ix1 = x1 <= W - 1;
  if (iy0 && ix0) { t.idx[0] = y0 * W + x0; t.w[0] = m * hy * hx; }
  if (iy0 && ix1) { t.idx[1] = y0 * W + x1; t.w[1] = m * hy * lx; }
  if (iy1 && ix0) { t.idx[2] = y1 * W + x0; t.w[2] = m * ly * hx; }
  if (iy1 && ix1) { t.idx[3] = y1 * W + x1; t.w[3] = m * ly * lx; }
  return t;
}

}  // namespace

void deform_conv2d(const DeformConvShape& s, const float* x, const float* om, const float* weight, const float* bias,
                   float* out, int first, int last, std::vector<float>& scratch) {
  const int Ho = s.out_height(), Wo = s.out_width();
  const int L = Ho * Wo, K = s.taps();
  first = std::max(first, 0);
  last = std::min(last, L);
  const int n = last - first;
  if (n <= 0) return;
  const std::size_t plane = static_cast<std::size_t>(s.height) * static_cast<std::size_t>(s.width);
  // Sample points of every (tap, position) once, shared by all input channels.
  std::vector<Taps> taps(static_cast<std::size_t>(K) * static_cast<std::size_t>(n));
  for (int k = 0; k < K; ++k) {
    const int ky = k / s.kernel_w, kx = k % s.kernel_w;
    const float* dy = om + static_cast<std::size_t>(2 * k) * L;
    const float* dx = om + static_cast<std::size_t>(2 * k + 1) * L;
    const float* ml = om + static_cast<std::size_t>(2 * K + k) * L;
    for (int l = first; l < last; ++l) {
      const int oy = l / Wo, ox = l % Wo;
      const float py = static_cast<float>(oy * s.stride - s.padding + ky * s.dilation) + dy[l];
      const float px = static_cast<float>(ox * s.stride - s.padding + kx * s.dilation) + dx[l];
      const float m = 1.0f / (1.0f + std::exp(-ml[l]));
      taps[static_cast<std::size_t>(k) * n + static_cast<std::size_t>(l - first)] = sample_taps(py, px, s.height, s.width, m);
    }
  }
  // Columns: (Cin * K) x n, row c * K + k (the weight layout [Cout, Cin, kh, kw]).
  const std::size_t rows = static_cast<std::size_t>(s.in_channels) * static_cast<std::size_t>(K);
  scratch.resize(rows * static_cast<std::size_t>(n));
  for (int c = 0; c < s.in_channels; ++c) {
    const float* xp = x + static_cast<std::size_t>(c) * plane;
    for (int k = 0; k < K; ++k) {
      float* col = scratch.data() + (static_cast<std::size_t>(c) * K + k) * n;
      const Taps* tk = taps.data() + static_cast<std::size_t>(k) * n;
      for (int i = 0; i < n; ++i) {
        const Taps& t = tk[i];
        col[i] = t.w[0] * xp[t.idx[0]] + t.w[1] * xp[t.idx[1]] + t.w[2] * xp[t.idx[2]] + t.w[3] * xp[t.idx[3]];
      }
    }
  }
  detail::gemm(weight, scratch.data(), out + first, s.out_channels, static_cast<int>(rows), n, L);
  if (bias != nullptr) {
    for (int o = 0; o < s.out_channels; ++o) {
      float* row = out + static_cast<std::size_t>(o) * L + first;
      for (int i = 0; i < n; ++i) row[i] += bias[o];
    }
  }
}

void deform_conv2d(const DeformConvShape& shape, const float* x, const float* offset_mask, const float* weight,
                   const float* bias, float* out) {
  shape.validate();
  std::vector<float> scratch;
  deform_conv2d(shape, x, offset_mask, weight, bias, out, 0, shape.out_height() * shape.out_width(), scratch);
}

}  // namespace objrecon::segment_dnn
