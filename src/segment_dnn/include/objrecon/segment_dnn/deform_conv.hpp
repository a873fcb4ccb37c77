// Modulated deformable convolution (DCNv2), as torchvision.ops.deform_conv2d with one offset
// group and one weight group: im2col with bilinear sampling (zeros outside the image), then a
// GEMM (Eigen). Pure function over raw float buffers; no OpenCV.
#pragma once

#include <vector>

namespace objrecon::segment_dnn {

struct DeformConvShape {
  int in_channels = 0, height = 0, width = 0;  ///< Input, one image (> 0).
  int out_channels = 0;                        ///< > 0.
  int kernel_h = 3, kernel_w = 3;              ///< > 0.
  int stride = 1, padding = 0, dilation = 1;   ///< stride, dilation >= 1; padding >= 0.
  /// Throws std::invalid_argument naming the field (also when the output would be empty).
  void validate() const;
  [[nodiscard]] int out_height() const { return (height + 2 * padding - dilation * (kernel_h - 1) - 1) / stride + 1; }
  [[nodiscard]] int out_width() const { return (width + 2 * padding - dilation * (kernel_w - 1) - 1) / stride + 1; }
  [[nodiscard]] int taps() const { return kernel_h * kernel_w; }
};

/// One image: x [Cin, H, W]; offset_mask [3K, Ho, Wo] raw (channel 2k = dy, 2k + 1 = dx of tap
/// k = ky * kw + kx, channel 2K + k = mask logit, mask = sigmoid); weight [Cout, Cin, kh, kw];
/// bias [Cout] or nullptr; out [Cout, Ho, Wo]. Computes only output positions (row-major index)
/// in [first, last): callers split the work across threads by position ranges. `scratch` is
/// reused between calls (grown as needed).
void deform_conv2d(const DeformConvShape& shape, const float* x, const float* offset_mask, const float* weight,
                   const float* bias, float* out, int first, int last, std::vector<float>& scratch);

/// The whole image in one call.
void deform_conv2d(const DeformConvShape& shape, const float* x, const float* offset_mask, const float* weight,
                   const float* bias, float* out);

}  // namespace objrecon::segment_dnn
