#include "objrecon/io/input_limits.hpp"

#include <stdexcept>
#include <system_error>

#include "objrecon/io/frame_source.hpp"

namespace objrecon::io {

void InputLimits::validate() const {
  if (max_image_width < 1 || max_image_height < 1)
    throw std::invalid_argument("InputLimits: max_image_width and max_image_height must be >= 1");
  const std::uint64_t bounds[] = {max_image_bytes,   max_cloud_points, max_mesh_bytes,
                                  max_mesh_vertices, max_mesh_faces,   max_mat_bytes,
                                  max_mat_elements,  max_text_bytes};
  for (const std::uint64_t b : bounds) {
    if (b == 0) throw std::invalid_argument("InputLimits: every size bound must be >= 1");
  }
}

void check_file_size(const std::filesystem::path& path, std::uint64_t max_bytes,
                     const std::string& what, const char* field) {
  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::is_regular_file(st)) return;  // the reader reports it
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec || size <= max_bytes) return;
  throw IoError(path.string() + ": " + what + " is " + std::to_string(size) +
                " bytes, over the limit of " + std::to_string(max_bytes) +
                " bytes (InputLimits::" + field + ")");
}

}  // namespace objrecon::io
