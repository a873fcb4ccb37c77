// Camera intrinsics files: Open3D PinholeCameraIntrinsic JSON and "fx fy cx cy" text.
#pragma once

#include <filesystem>
#include <optional>

#include "objrecon/core/types.hpp"
#include "objrecon/io/input_limits.hpp"

namespace objrecon::io {

/// Intrinsics with the image size they were calibrated for (0 x 0 when the file has none).
struct CameraFile {
  Intrinsics intrinsics;
  int width = 0;
  int height = 0;
};

/// Reads Open3D PinholeCameraIntrinsic JSON: {"width": W, "height": H, "intrinsic_matrix": [9]},
/// the matrix COLUMN-major as Open3D writes it: [fx, 0, 0, skew, fy, 0, cx, cy, 1]. Throws IoError
/// naming the file for bad JSON, a missing field, a matrix that is not of that form (e.g. written
/// row-major), for intrinsics that fail Intrinsics::validate and for a file larger than
/// limits.max_text_bytes.
[[nodiscard]] CameraFile read_intrinsics_json(const std::filesystem::path& path,
                                              const InputLimits& limits = {});

/// Writes the Open3D layout above, atomically.
void write_intrinsics_json(const std::filesystem::path& path, const CameraFile& camera);

/// Reads either layout: JSON when the file starts with '{', else text with the four numbers
/// "fx fy cx cy" (an optional fifth is the skew). Validated like read_intrinsics_json.
[[nodiscard]] CameraFile read_intrinsics_file(const std::filesystem::path& path,
                                              const InputLimits& limits = {});

}  // namespace objrecon::io
