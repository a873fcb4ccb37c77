// YCB-Video per-frame metadata (NNNNNN-meta.mat, MATLAB v5, read with libmatio).
#pragma once

#include <filesystem>
#include <vector>

#include "objrecon/core/types.hpp"
#include "objrecon/io/input_limits.hpp"

namespace objrecon::io {

struct YcbvMeta {
  Intrinsics intrinsics;          ///< From `intrinsic_matrix` (3x3, skew = K(0,1)).
  double factor_depth = 0;        ///< Depth PNG value / factor_depth = metres.
  std::vector<ObjectPose> poses;  ///< `poses` (3x4xN [R|t]) with ids from `cls_indexes` (N).
};

/// Reads `intrinsic_matrix`, `factor_depth`, `cls_indexes` and `poses` (any numeric class).
/// Throws IoError naming the file for an unreadable file, a missing or malformed variable,
/// invalid intrinsics, a non-positive factor_depth, a pose that is not a rotation, or class
/// ids that are not positive integers. Other variables (vertmap, ...) are not read. A file larger
/// than limits.max_mat_bytes, and a variable whose header declares more than
/// limits.max_mat_elements elements, are refused before any data is read.
[[nodiscard]] YcbvMeta read_ycbv_meta(const std::filesystem::path& path,
                                      const InputLimits& limits = {});

}  // namespace objrecon::io
