// YOLACT mask assembly as the official `postprocess` (layers/output_utils.py): linear
// combination of prototypes, sigmoid, crop to the box, bilinear up-sampling, threshold.
// Pure functions over Eigen and the standard library.
#pragma once

#include <vector>

#include "objrecon/core/types.hpp"
#include "objrecon/segment_dnn/boxes.hpp"

namespace objrecon::segment_dnn {

/// A mask at prototype resolution, row-major floats.
struct ProtoMask {
  int width = 0, height = 0;
  std::vector<float> data;
  [[nodiscard]] float at(int x, int y) const { return data[static_cast<std::size_t>(y) * width + x]; }
};

/// sigmoid(P c) for each coefficient row: `proto` is (Hp * Wp) x K (the network's [1, Hp, Wp, K]
/// output), `coeffs` D x K. Returns D masks of proto_w x proto_h.
[[nodiscard]] std::vector<ProtoMask> assemble_masks(const MatrixView& proto, int proto_w, int proto_h,
                                                    const MatrixView& coeffs);

/// The official `crop`: the mask is zero outside the box scaled to the mask size, widened by
/// `padding` pixels (x1 = max(min(bx1, bx2) * w - padding, 0), x2 = min(max(bx1, bx2) * w + padding, w),
/// pixel column c kept when x1 <= c < x2; the same for rows). Float bounds, as with cast=False.
void crop_mask(ProtoMask& mask, const Box& box, int padding = 1);

/// Source sample positions of bilinear resampling with half-pixel centres (torch's
/// interpolate(mode='bilinear', align_corners=False)): for output index o,
/// s = max((o + 0.5) * in / out - 0.5, 0), i0 = floor(s), i1 = min(i0 + 1, in - 1), t = s - i0.
struct ResampleTaps {
  std::vector<int> i0, i1;
  std::vector<float> t;
};
[[nodiscard]] ResampleTaps resample_taps(int in_size, int out_size);

/// Bilinear up-sampling (half-pixel centres) of `mask`, already cropped with crop_mask(mask, box,
/// padding), to width x height, thresholded: 1 where the interpolated value is > `threshold` (>= 0). Only the rows and columns that can reach the crop region
/// `[x1, x2) x [y1, y2)` (prototype pixels, from crop_mask's rule) are evaluated; elsewhere the
/// value is 0. Pass taps made by resample_taps(mask.width, width) and (mask.height, height).
[[nodiscard]] MaskImage upsample_threshold(const ProtoMask& mask, const ResampleTaps& xs, const ResampleTaps& ys,
                                           const Box& box, float threshold = 0.5f, int padding = 1);

/// Bilinear up-sampling without threshold, the whole image (for tests and parity checks).
[[nodiscard]] Image<float> upsample(const ProtoMask& mask, int width, int height);

}  // namespace objrecon::segment_dnn
