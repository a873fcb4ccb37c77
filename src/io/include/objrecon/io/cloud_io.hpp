// Object point clouds as binary PLY. The layout is fixed, other tools read it:
//
//   ply
//   format binary_little_endian 1.0
//   element vertex N
//   property float x            (metres, camera frame)
//   property float y
//   property float z
//   property uchar red
//   property uchar green
//   property uchar blue
//   property ushort u           (source pixel)
//   property ushort v
//   property ushort instance    (1-based)
//   property ushort class_id    (0 = unknown)
//   end_header
//
// followed by N packed 23-byte little-endian records.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "objrecon/core/types.hpp"
#include "objrecon/io/input_limits.hpp"

namespace objrecon::io {

/// Bytes per vertex record in the PLY layout above.
inline constexpr std::size_t kPlyRecordBytes = 23;

/// Writes `points` in the layout above, atomically. Throws IoError naming `path`.
void write_ply(const std::filesystem::path& path, const std::vector<ObjectPoint>& points);
/// write_ply with `buffer` for the file's bytes, whose capacity is reused from call to call.
void write_ply(const std::filesystem::path& path, const std::vector<ObjectPoint>& points, std::string& buffer);

/// Writes `points` as a binary PCD v0.7 file (PCL's format), atomically: fields x y z (F4),
/// rgb (packed F4, as PCL writes it), u v instance class_id (U2). Throws IoError naming `path`.
void write_pcd(const std::filesystem::path& path, const std::vector<ObjectPoint>& points);

/// Reads a file in exactly the layout above (comment / obj_info header lines are allowed, and the
/// type names float32 / uint8 / uint16 are accepted as synonyms). Any other layout, a truncated
/// file or trailing bytes throw IoError naming the file and the problem, as do a file larger than
/// limits.max_mesh_bytes and a header declaring more than limits.max_cloud_points vertices.
[[nodiscard]] std::vector<ObjectPoint> read_ply(const std::filesystem::path& path,
                                                const InputLimits& limits = {});

/// What read_ply refuses from the file size and the header alone, without reading the vertex
/// data: a file over limits.max_mesh_bytes, another layout, a declared count over
/// limits.max_cloud_points, and a count the file's size does not match. Reads at most the first
/// 4 KiB; a header longer than that is left to read_ply. Returns the declared vertex count.
/// Lets a command refuse a bad PLY before it does any other work. Throws IoError as read_ply.
std::size_t check_ply(const std::filesystem::path& path, const InputLimits& limits = {});

}  // namespace objrecon::io
