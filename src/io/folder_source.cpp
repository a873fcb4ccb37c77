// Plain folders: color/ and depth/ images paired by file stem, plus intrinsics.json.
#include <algorithm>
#include <cctype>
#include <map>

#include "objrecon/io/image_io.hpp"
#include "objrecon/io/intrinsics_io.hpp"
#include "sources.hpp"

namespace objrecon::io::detail {
namespace {

bool is_image(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".tif" || ext == ".tiff" ||
         ext == ".bmp" || ext == ".exr" || ext == ".pfm";
}

/// Image files of `dir` by stem; two files with the same stem are an error.
std::map<std::string, fs::path> images_by_stem(const fs::path& dir) {
  require_directory(dir);
  std::map<std::string, fs::path> out;
  for (const fs::path& f : list_files(dir)) {
    if (!is_image(f)) continue;
    const auto [it, fresh] = out.emplace(f.stem().string(), f);
    if (!fresh)
      throw IoError(f.string() + ": same stem as " + it->second.string() +
                    "; cannot pair colour and depth");
  }
  return out;
}

struct Pair {
  std::string id;
  fs::path color, depth;
};

class FolderSource final : public BufferedSource {
 public:
  FolderSource(fs::path dir, std::vector<Pair> pairs, CameraFile cam, fs::path cam_path,
               double depth_scale, InputLimits limits)
      : BufferedSource(pairs.size()),
        dir_(std::move(dir)),
        pairs_(std::move(pairs)),
        cam_(cam),
        cam_path_(std::move(cam_path)),
        depth_scale_(depth_scale),
        limits_(limits) {}

  [[nodiscard]] std::string description() const override {
    return "colour/depth folder " + dir_.string() + " (" + std::to_string(pairs_.size()) +
           " frames)";
  }

 protected:
  void fill(std::size_t index, ImageReadBuffers& buffers, Frame& f) const override {
    const Pair& p = pairs_[index];
    read_rgbd(p.id, p.color, p.depth, cam_.intrinsics, depth_scale_, DepthEncoding::Uint16OrFloat32, limits_,
              buffers, f);
    if (!f.color.same_size(cam_.width, cam_.height)) {
      throw IoError(p.color.string() + ": image is " + std::to_string(f.color.width) + "x" +
                    std::to_string(f.color.height) + " but " + cam_path_.string() + " is for " +
                    std::to_string(cam_.width) + "x" + std::to_string(cam_.height));
    }
  }

 private:
  fs::path dir_;
  std::vector<Pair> pairs_;
  CameraFile cam_;
  fs::path cam_path_;
  double depth_scale_;
  InputLimits limits_;
};

}  // namespace

std::unique_ptr<FrameSource> open_folder(const SourceOptions& options) {
  const fs::path& dir = options.path;
  require_directory(dir);
  const fs::path cam_path = dir / "intrinsics.json";
  require_file(cam_path, "intrinsics file");
  const CameraFile cam = read_intrinsics_json(cam_path, options.limits);
  const auto colors = images_by_stem(dir / "color");
  const auto depths = images_by_stem(dir / "depth");
  if (colors.empty()) throw IoError((dir / "color").string() + ": no colour images, so no frames");
  std::vector<Pair> pairs;
  for (const auto& [stem, color] : colors) {  // std::map: sorted by stem
    const auto d = depths.find(stem);
    if (d == depths.end()) {
      throw IoError(color.string() + ": no depth image with stem '" + stem + "' in " +
                    (dir / "depth").string());
    }
    pairs.push_back({stem, color, d->second});
  }
  return std::make_unique<FolderSource>(dir, std::move(pairs), cam, cam_path, options.depth_scale,
                                        options.limits);
}

}  // namespace objrecon::io::detail
