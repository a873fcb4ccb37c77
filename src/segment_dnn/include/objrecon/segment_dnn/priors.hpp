// YOLACT++ prior (anchor) boxes, in the order of the network outputs (docs/yolact.md).
// Pure functions over the standard library.
#pragma once

#include <cstddef>
#include <vector>

namespace objrecon::segment_dnn {

/// A prior box, centre-size form, normalised to the network input (0..1).
struct Prior {
  float cx = 0, cy = 0, w = 0, h = 0;
};

/// One FPN level: its feature map size and anchor scales.
struct PriorLevel {
  int conv_h = 0, conv_w = 0;  ///< Feature map rows and columns (> 0).
  std::vector<double> scales;  ///< Anchor scales in pixels of a max_size input (> 0, non-empty).
};

struct PriorParams {
  std::vector<PriorLevel> levels;                 ///< P3..P7, in output order (non-empty).
  std::vector<double> aspect_ratios{1.0, 0.5, 2.0};  ///< w/h ratios (> 0, non-empty).
  double max_size = 550.0;                        ///< Pixels the scales refer to (> 0).
  /// Throws std::invalid_argument naming the field.
  void validate() const;
  /// Number of priors these parameters make: sum over levels of h * w * |scales| * |aspect_ratios|.
  [[nodiscard]] std::size_t count() const;
};

/// The priors: levels in order; per level rows j then columns i; per location for each scale,
/// for each aspect ratio ar: x = (i + 0.5) / conv_w, y = (j + 0.5) / conv_h,
/// w = scale * sqrt(ar) / max_size, h = scale / sqrt(ar) / max_size (computed in double,
/// stored as float like the official float32 tensor). Validates the parameters.
[[nodiscard]] std::vector<Prior> make_priors(const PriorParams& params);

}  // namespace objrecon::segment_dnn
