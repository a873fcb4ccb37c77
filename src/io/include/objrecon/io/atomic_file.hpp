// Whole-file reads and atomic whole-file writes (temp file in the same folder, then rename).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>

namespace objrecon::io {

/// Writes `bytes` to `path` atomically: the data goes to a temporary file in the same folder,
/// which is renamed over `path` only once it is complete. Readers see the old file or the new
/// one, never a half-written one. The parent folder must exist. Throws IoError naming `path`.
void write_bytes_atomic(const std::filesystem::path& path, std::string_view bytes);

/// write_bytes_atomic for text (JSON, Markdown, CSV). Written byte for byte, no newline added.
void write_text_atomic(const std::filesystem::path& path, const std::string& text);

/// The whole content of a file. Throws IoError naming `path` when it is missing or unreadable.
[[nodiscard]] std::string read_file_bytes(const std::filesystem::path& path);
/// The same into `out`, whose capacity is reused (no allocation when the file fits it).
void read_file_bytes(const std::filesystem::path& path, std::string& out);
/// Up to the first `n` bytes of a file into `out` (fewer when it is shorter); false, with `out`
/// empty, when it cannot be opened.
bool read_file_prefix(const std::filesystem::path& path, std::size_t n, std::string& out);

}  // namespace objrecon::io
