#include "codecs.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "objrecon/io/dynamic_library.hpp"
#include "objrecon/io/frame_source.hpp"

namespace objrecon::io::detail {
namespace {

using AbiFn = int (*)();
using DecodeFn = int (*)(const cv::Mat*, int, cv::Mat*, std::string*);
using EncodeFn = int (*)(const char*, const cv::Mat*, const std::vector<int>*,
                         std::vector<unsigned char>*, std::string*);

struct Codecs {
  DecodeFn decode = nullptr;
  EncodeFn encode = nullptr;
};

constexpr const char* kModule = "libobjrecon_io_codecs.so";

Codecs load() {
  std::vector<std::string> candidates;
  auto add = [&](const std::string& c) {  // in the build tree the first two are the same file
    if (std::find(candidates.begin(), candidates.end(), c) == candidates.end()) candidates.push_back(c);
  };
  const auto here = folder_of_object(reinterpret_cast<const void*>(&load));
  if (!here.empty()) add((here / kModule).string());
#ifdef OBJRECON_IO_CODECS_BUILD_DIR  // a static libobjrecon_io, in the build tree or installed
  add(std::string(OBJRECON_IO_CODECS_BUILD_DIR) + "/" + kModule);
  add(std::string(OBJRECON_IO_CODECS_INSTALL_DIR) + "/" + kModule);
#endif
  add(kModule);
  const auto lib = DynamicLibrary::open(candidates, "objrecon's image codecs (OpenCV imgcodecs)");
  if (lib.function<AbiFn>("objrecon_io_codecs_abi")() != 1)
    throw std::runtime_error(lib.path() + ": image codecs module of another objrecon version");
  return {lib.function<DecodeFn>("objrecon_io_codecs_decode"),
          lib.function<EncodeFn>("objrecon_io_codecs_encode")};
}

/// Loaded once per process, then read-only (a failed load is retried by the next call).
const Codecs& codecs(const std::filesystem::path& path) {
  try {
    static const Codecs c = load();
    return c;
  } catch (const std::runtime_error& e) {
    throw IoError(path.string() + ": " + e.what());
  }
}

}  // namespace

void load_codecs() { (void)codecs("image codecs"); }

cv::Mat imdecode(const std::filesystem::path& path, const cv::Mat& buf, int flags) {
  const auto& c = codecs(path);
  cv::Mat out;
  std::string error;
  if (c.decode(&buf, flags, &out, &error) == 0)
    throw IoError(path.string() + ": cannot decode image: " + error);
  return out;
}

std::vector<unsigned char> encode_png(const std::filesystem::path& path, const cv::Mat& img,
                                      const std::vector<int>& params) {
  const auto& c = codecs(path);
  std::vector<unsigned char> out;
  std::string error;
  if (c.encode(".png", &img, &params, &out, &error) == 0)
    throw IoError(path.string() + ": cannot encode PNG" + (error.empty() ? "" : ": " + error));
  return out;
}

}  // namespace objrecon::io::detail
