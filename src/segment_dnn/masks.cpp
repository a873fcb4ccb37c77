#include "objrecon/segment_dnn/masks.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace objrecon::segment_dnn {

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// Crop bounds along one axis in mask pixels (float, as the official sanitize_coordinates with cast=False).
void crop_bounds(float a, float b, int size, int padding, float& lo, float& hi) {
  const float s = static_cast<float>(size);
  const float x1 = std::min(a * s, b * s);
  const float x2 = std::max(a * s, b * s);
  lo = std::max(x1 - static_cast<float>(padding), 0.0f);
  hi = std::min(x2 + static_cast<float>(padding), s);
}

/// Integer index range [first, last) of mask pixels kept by the crop bounds.
void kept_range(float lo, float hi, int size, int& first, int& last) {
  first = std::clamp(static_cast<int>(std::ceil(lo)), 0, size);
  last = std::clamp(static_cast<int>(std::ceil(hi)), 0, size);  // c < hi  <=>  c <= ceil(hi) - 1
  if (last < first) last = first;
}

/// Output range [first, last) whose taps touch source pixels [src_first, src_last).
void output_range(const ResampleTaps& taps, int src_first, int src_last, int& first, int& last) {
  const int n = static_cast<int>(taps.i0.size());
  first = 0;
  while (first < n && taps.i1[static_cast<std::size_t>(first)] < src_first) ++first;
  last = n;
  while (last > first && taps.i0[static_cast<std::size_t>(last - 1)] >= src_last) --last;
}

}  // namespace

std::vector<ProtoMask> assemble_masks(const MatrixView& proto, int proto_w, int proto_h, const MatrixView& coeffs) {
  if (proto_w <= 0 || proto_h <= 0 || proto.rows != proto_w * proto_h)
    throw std::invalid_argument("assemble_masks: proto must be (proto_h * proto_w) x K");
  if (coeffs.cols != proto.cols) throw std::invalid_argument("assemble_masks: coeffs must have K columns");
  std::vector<ProtoMask> out;
  if (coeffs.rows == 0) return out;
  const Eigen::Map<const RowMatrix> P(proto.data, proto.rows, proto.cols);
  const Eigen::Map<const RowMatrix> C(coeffs.data, coeffs.rows, coeffs.cols);
  const RowMatrix M = C * P.transpose();  // D x (Hp * Wp)
  out.resize(static_cast<std::size_t>(coeffs.rows));
  for (int d = 0; d < coeffs.rows; ++d) {
    auto& m = out[static_cast<std::size_t>(d)];
    m.width = proto_w;
    m.height = proto_h;
    m.data.resize(static_cast<std::size_t>(proto.rows));
    const float* src = M.data() + static_cast<long>(d) * proto.rows;
    for (int i = 0; i < proto.rows; ++i) m.data[static_cast<std::size_t>(i)] = 1.0f / (1.0f + std::exp(-src[i]));
  }
  return out;
}

void crop_mask(ProtoMask& mask, const Box& box, int padding) {
  float xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  crop_bounds(box.x1, box.x2, mask.width, padding, xlo, xhi);
  crop_bounds(box.y1, box.y2, mask.height, padding, ylo, yhi);
  for (int y = 0; y < mask.height; ++y) {
    const bool row_in = static_cast<float>(y) >= ylo && static_cast<float>(y) < yhi;
    float* row = mask.data.data() + static_cast<std::size_t>(y) * mask.width;
    for (int x = 0; x < mask.width; ++x) {
      if (!row_in || !(static_cast<float>(x) >= xlo && static_cast<float>(x) < xhi)) row[x] = 0.0f;
    }
  }
}

ResampleTaps resample_taps(int in_size, int out_size) {
  if (in_size <= 0 || out_size <= 0) throw std::invalid_argument("resample_taps: sizes must be > 0");
  ResampleTaps t;
  t.i0.resize(static_cast<std::size_t>(out_size));
  t.i1.resize(static_cast<std::size_t>(out_size));
  t.t.resize(static_cast<std::size_t>(out_size));
  const float scale = static_cast<float>(in_size) / static_cast<float>(out_size);
  for (int o = 0; o < out_size; ++o) {
    const float s = std::max(scale * (static_cast<float>(o) + 0.5f) - 0.5f, 0.0f);
    const int i0 = std::min(static_cast<int>(s), in_size - 1);
    const auto k = static_cast<std::size_t>(o);
    t.i0[k] = i0;
    t.i1[k] = i0 < in_size - 1 ? i0 + 1 : i0;
    t.t[k] = s - static_cast<float>(i0);
  }
  return t;
}

MaskImage upsample_threshold(const ProtoMask& mask, const ResampleTaps& xs, const ResampleTaps& ys, const Box& box,
                             float threshold, int padding) {
  const int W = static_cast<int>(xs.i0.size());
  const int H = static_cast<int>(ys.i0.size());
  MaskImage out(W, H, 0);
  float xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  crop_bounds(box.x1, box.x2, mask.width, padding, xlo, xhi);
  crop_bounds(box.y1, box.y2, mask.height, padding, ylo, yhi);
  int sx0 = 0, sx1 = 0, sy0 = 0, sy1 = 0;
  kept_range(xlo, xhi, mask.width, sx0, sx1);
  kept_range(ylo, yhi, mask.height, sy0, sy1);
  if (sx1 <= sx0 || sy1 <= sy0) return out;
  int ox0 = 0, ox1 = 0, oy0 = 0, oy1 = 0;
  output_range(xs, sx0, sx1, ox0, ox1);
  output_range(ys, sy0, sy1, oy0, oy1);
  // Horizontal pass once per needed source row (torch's order: columns first, then rows), then
  // one vertical lerp and a compare per output pixel.
  const int n = ox1 - ox0;
  const int ry0 = ys.i0[static_cast<std::size_t>(oy0)];
  const int ry1 = ys.i1[static_cast<std::size_t>(oy1 - 1)];
  std::vector<float> rows(static_cast<std::size_t>(ry1 - ry0 + 1) * static_cast<std::size_t>(n));
  for (int y = ry0; y <= ry1; ++y) {
    const float* src = mask.data.data() + static_cast<std::size_t>(y) * mask.width;
    float* h = rows.data() + static_cast<std::size_t>(y - ry0) * n;
    for (int u = ox0; u < ox1; ++u) {
      const auto uk = static_cast<std::size_t>(u);
      const float tx = xs.t[uk];
      h[u - ox0] = (1.0f - tx) * src[xs.i0[uk]] + tx * src[xs.i1[uk]];
    }
  }
  for (int v = oy0; v < oy1; ++v) {
    const auto vk = static_cast<std::size_t>(v);
    const float* h0 = rows.data() + static_cast<std::size_t>(ys.i0[vk] - ry0) * n;
    const float* h1 = rows.data() + static_cast<std::size_t>(ys.i1[vk] - ry0) * n;
    const float ty = ys.t[vk], sy = 1.0f - ty;
    std::uint8_t* dst = out.data.data() + vk * static_cast<std::size_t>(W) + ox0;
    for (int i = 0; i < n; ++i) dst[i] = (sy * h0[i] + ty * h1[i]) > threshold ? 1 : 0;
  }
  return out;
}

Image<float> upsample(const ProtoMask& mask, int width, int height) {
  const ResampleTaps xs = resample_taps(mask.width, width);
  const ResampleTaps ys = resample_taps(mask.height, height);
  Image<float> out(width, height, 0.0f);
  for (int v = 0; v < height; ++v) {
    const auto vk = static_cast<std::size_t>(v);
    for (int u = 0; u < width; ++u) {
      const auto uk = static_cast<std::size_t>(u);
      const float top = (1.0f - xs.t[uk]) * mask.at(xs.i0[uk], ys.i0[vk]) + xs.t[uk] * mask.at(xs.i1[uk], ys.i0[vk]);
      const float bot = (1.0f - xs.t[uk]) * mask.at(xs.i0[uk], ys.i1[vk]) + xs.t[uk] * mask.at(xs.i1[uk], ys.i1[vk]);
      out.at(u, v) = (1.0f - ys.t[vk]) * top + ys.t[vk] * bot;
    }
  }
  return out;
}

}  // namespace objrecon::segment_dnn
