// YCB-Video scene folders: NNNNNN-{color,depth,label}.png + NNNNNN-meta.mat.
#include <algorithm>
#include <system_error>

#include "objrecon/io/image_io.hpp"
#include "objrecon/io/matio_library.hpp"
#include "objrecon/io/ycbv_meta.hpp"
#include "sources.hpp"

namespace objrecon::io::detail {
namespace {

constexpr const char* kColorSuffix = "-color.png";

std::optional<fs::path> find_models_dir(const fs::path& scene) {
  std::error_code ec;
  fs::path dir = fs::absolute(scene, ec).lexically_normal();
  if (ec) dir = scene;
  if (!dir.has_filename()) dir = dir.parent_path();  // "scene/" -> "scene"
  for (const fs::path& d : {dir / "models", dir.parent_path() / "models"}) {
    if (fs::is_directory(d, ec)) return d;
  }
  return std::nullopt;
}

std::vector<std::string> read_class_names(const fs::path& models) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(models, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code ec2;
    if (it->is_directory(ec2)) names.push_back(it->path().filename().string());
  }
  if (ec) throw IoError(models.string() + ": cannot list models folder (" + ec.message() + ")");
  std::sort(names.begin(), names.end());
  names.insert(names.begin(), std::string());  // id 0 = none
  return names;
}

class YcbvSource final : public BufferedSource {
 public:
  YcbvSource(fs::path scene, std::vector<std::string> stems, InputLimits limits, bool read_labels)
      : BufferedSource(stems.size()),
        scene_(std::move(scene)),
        stems_(std::move(stems)),
        limits_(limits),
        read_labels_(read_labels) {
    models_ = find_models_dir(scene_);
    if (models_) names_ = read_class_names(*models_);
    // Every frame reads a meta.mat: libmatio is loaded when the scene is opened, so that a missing
    // library is reported before a command writes anything, not in the middle of its first frame.
    (void)matio();
  }

  [[nodiscard]] std::string description() const override {
    return "YCB-Video scene " + scene_.string() + " (" + std::to_string(stems_.size()) + " frames)";
  }
  [[nodiscard]] std::vector<std::string> class_names() const override { return names_; }
  [[nodiscard]] std::optional<fs::path> models_dir() const override { return models_; }

 protected:
  void fill(std::size_t index, ImageReadBuffers& buffers, Frame& f) const override {
    const std::string& stem = stems_[index];
    const fs::path color = scene_ / (stem + kColorSuffix);
    const fs::path depth = scene_ / (stem + "-depth.png");
    const fs::path label = scene_ / (stem + "-label.png");
    const fs::path meta_path = scene_ / (stem + "-meta.mat");
    require_file(depth, "depth image");
    require_file(meta_path, "meta file");

    const YcbvMeta meta = read_ycbv_meta(meta_path, limits_);
    read_rgbd(stem, color, depth, meta.intrinsics, meta.factor_depth, DepthEncoding::Uint16, limits_, buffers, f);
    std::error_code ec;
    if (read_labels_ && fs::exists(label, ec)) {
      f.gt_label = read_label_png(label, limits_);
      if (!f.gt_label->same_size(f.color)) {
        throw IoError(label.string() + ": label is " + std::to_string(f.gt_label->width) + "x" +
                      std::to_string(f.gt_label->height) + " but colour " + f.source + " is " +
                      std::to_string(f.color.width) + "x" + std::to_string(f.color.height));
      }
    }
    const auto n_classes = names_.empty() ? 0 : static_cast<int>(names_.size()) - 1;
    for (const ObjectPose& p : meta.poses) {
      if (n_classes > 0 && p.class_id > n_classes) {
        throw IoError(meta_path.string() + ": class id " + std::to_string(p.class_id) + " but " +
                      models_->string() + " has only " + std::to_string(n_classes) + " classes");
      }
    }
    f.gt_poses = meta.poses;
  }

 private:
  fs::path scene_;
  std::vector<std::string> stems_;
  InputLimits limits_;
  bool read_labels_;
  std::optional<fs::path> models_;
  std::vector<std::string> names_;
};

}  // namespace

std::unique_ptr<FrameSource> open_ycbv(const SourceOptions& options) {
  const fs::path& scene = options.path;
  require_directory(scene);
  std::vector<std::string> stems;
  const std::string suffix = kColorSuffix;
  for (const fs::path& f : list_files(scene)) {
    const std::string name = f.filename().string();
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      stems.push_back(name.substr(0, name.size() - suffix.size()));
    }
  }
  if (stems.empty())
    throw IoError(scene.string() + ": YCB-Video scene has no frames (no *" + suffix + " files)");
  std::sort(stems.begin(), stems.end());
  for (const std::string& s : stems) {
    require_file(scene / (s + "-depth.png"), "depth image of frame " + s);
    require_file(scene / (s + "-meta.mat"), "meta file of frame " + s);
  }
  return std::make_unique<YcbvSource>(scene, std::move(stems), options.limits, options.read_labels);
}

}  // namespace objrecon::io::detail
