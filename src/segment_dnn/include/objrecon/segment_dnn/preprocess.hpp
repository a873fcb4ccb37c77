// Network input of a frame (docs/yolact.md, post-processing step 1).
#pragma once

#include <array>
#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::segment_dnn {

struct PreprocessParams {
  int width = 550, height = 550;  ///< Network input size, pixels (> 0).
  std::array<float, 3> mean_bgr{103.94f, 116.78f, 123.68f};
  std::array<float, 3> std_bgr{57.38f, 57.12f, 58.40f};  ///< > 0.
  bool rgb = false;  ///< Planes in RGB order (after the BGR normalisation) instead of BGR.
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// [1, 3, height, width] float32, planar: the 8-bit image converted to float, resized with
/// bilinear interpolation and half-pixel centres (cv::resize INTER_LINEAR on float, as
/// cv2.resize on the float32 image), then (v - mean) / std per BGR channel.
/// Throws std::invalid_argument for an empty image or bad parameters.
[[nodiscard]] std::vector<float> make_input_blob(const ColorImage& rgb, const PreprocessParams& params);

}  // namespace objrecon::segment_dnn
