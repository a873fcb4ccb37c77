// Bounds on what the readers accept, so that memory stays bounded whatever the input. Every bound
// is checked from a header or the file size before the content is decoded or allocated.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

namespace objrecon::io {

struct InputLimits {
  /// Image width and height, pixels. PNG, JPEG, BMP, TIFF and PNM/PFM files are refused from
  /// their header, before decoding; other formats right after decoding.
  int max_image_width = 4096;
  int max_image_height = 4096;
  /// Size of one image file, bytes (checked before it is read).
  std::uint64_t max_image_bytes = 256ull << 20;
  /// Vertices declared by a point-cloud PLY header (2^24: every pixel of a 4096x4096 frame).
  std::uint64_t max_cloud_points = 1ull << 24;
  /// Size of a PLY or OBJ file, bytes.
  std::uint64_t max_mesh_bytes = 256ull << 20;
  /// OBJ: `v` lines and triangles (after fan triangulation) of one mesh.
  std::uint64_t max_mesh_vertices = 1ull << 24;
  std::uint64_t max_mesh_faces = 1ull << 25;
  /// Size of a YCB-Video meta.mat file, bytes.
  std::uint64_t max_mat_bytes = 64ull << 20;
  /// Elements of one variable read from a meta.mat (its dimensions' product, from the variable's
  /// header, before its data is read). YCB-Video's `poses` of 21 objects are 252.
  std::uint64_t max_mat_elements = 1ull << 20;
  /// Size of a text file (intrinsics JSON or text, TUM rgb.txt / depth.txt), bytes.
  std::uint64_t max_text_bytes = 64ull << 20;

  /// Throws std::invalid_argument unless every bound is positive.
  void validate() const;
};

/// Throws IoError "<path>: <what> is N bytes, over the limit of M bytes (InputLimits::<field>)"
/// when the file is larger than `max_bytes`; a missing file is left to the reader.
void check_file_size(const std::filesystem::path& path, std::uint64_t max_bytes,
                     const std::string& what, const char* field);

}  // namespace objrecon::io
