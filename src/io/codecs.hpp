// OpenCV's imdecode/imencode, from libobjrecon_io_codecs.so (codecs_module.cpp), which is
// loaded on first use: next to libobjrecon_io, then in the build and install folders, then on
// the loader's search path. Failures throw IoError naming `path` (the file being read or written).
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <vector>

namespace objrecon::io::detail {

/// Loads the module now (once per process); throws IoError when it cannot.
void load_codecs();

/// cv::imdecode(buf, flags); an empty Mat when the bytes are not an image OpenCV can decode.
[[nodiscard]] cv::Mat imdecode(const std::filesystem::path& path, const cv::Mat& buf, int flags);

/// cv::imencode(".png", img, out, params).
[[nodiscard]] std::vector<unsigned char> encode_png(const std::filesystem::path& path,
                                                    const cv::Mat& img,
                                                    const std::vector<int>& params);

}  // namespace objrecon::io::detail
