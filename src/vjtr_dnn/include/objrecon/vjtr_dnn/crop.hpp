// The per-object input crop of learned VJTR; the Python twin is training/objrecon_vjtr/crops.py
// and both give the same numbers (tests/vjtr_dnn parity).
//
// Around the mask's tight box [u0, u1) x [v0, v1) with m = max(width, height):
//   pad = max(2, m / 8), S = m + 2 pad, cu0 = floor((u0 + u1 - S) / 2), cv0 likewise;
// cell (i, j) of the N x N crop samples pixel (cu0 + ((2j + 1) S) / (2N), cv0 + ((2i + 1) S) /
// (2N)) (integer division; nearest). Outside the image: no mask, colour or depth. Channels:
//   0-2 RGB' / 255 inside the mask, 3 D = clip((z - z_med) / scale, +-clip) where depth is valid,
//   4 hole (1 = invalid depth), 5 instance mask, 6 2DM ((u + a v) mod stride == 0 in the mask).
// z_med = lower median of the valid depth of the mask cells.
#pragma once

#include <vector>

#include "objrecon/core/types.hpp"

namespace objrecon::vjtr_dnn {

struct CropParams {
  int size = 64;             ///< N, cells (>= 2).
  float scale_m = 0.05f;     ///< Metres per unit of D (> 0).
  float clip = 4.0f;         ///< |D| limit (> 0).
  int stride = 5;            ///< 2DM lattice stride (>= 1).
  int lattice_a = 2;         ///< 2DM lattice offset (>= 0).
  float min_depth_m = 0.1f;  ///< Valid depth range, metres.
  float max_depth_m = 10.0f;
};

inline constexpr int kCropChannels = 7;

struct Crop {
  int u0 = 0, v0 = 0, side = 0, n = 0;  ///< The sampled square and its cells.
  float z_med = 0;                      ///< Metres; 0 = no valid depth (no crop).
  std::vector<float> x;                 ///< kCropChannels * n * n, channel-major.
  [[nodiscard]] bool empty() const { return z_med <= 0; }
};

/// Builds the crop of `mask` (tight box `box`, non-empty). Empty crop when no mask cell has
/// valid depth. Preconditions: colour, depth and mask of one size (throws std::invalid_argument).
[[nodiscard]] Crop build_crop(const Frame& frame, const MaskImage& mask, const BBox& box,
                              const CropParams& p);

}  // namespace objrecon::vjtr_dnn
