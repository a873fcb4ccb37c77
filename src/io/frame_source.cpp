#include "objrecon/io/frame_source.hpp"

#include <algorithm>
#include <cmath>
#include <system_error>

#include "sources.hpp"

namespace objrecon::io {

namespace detail {

void require_directory(const fs::path& dir) {
  std::error_code ec;
  const auto st = fs::status(dir, ec);
  if (!fs::exists(st)) throw IoError(dir.string() + ": folder does not exist");
  if (!fs::is_directory(st)) throw IoError(dir.string() + ": not a folder");
}

void require_file(const fs::path& file, const std::string& what) {
  std::error_code ec;
  const auto st = fs::status(file, ec);
  if (!fs::exists(st)) throw IoError(file.string() + ": " + what + " does not exist");
  if (!fs::is_regular_file(st))
    throw IoError(file.string() + ": " + what + " is not a regular file");
}

std::vector<fs::path> list_files(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code ec2;
    if (it->is_regular_file(ec2)) out.push_back(it->path());
  }
  if (ec) throw IoError(dir.string() + ": cannot list folder (" + ec.message() + ")");
  std::sort(out.begin(), out.end());
  return out;
}

Frame read_rgbd(const std::string& id, const fs::path& color, const fs::path& depth,
                const Intrinsics& K, double depth_scale, DepthEncoding accepted,
                const InputLimits& limits) {
  ImageReadBuffers buffers;
  Frame frame;
  read_rgbd(id, color, depth, K, depth_scale, accepted, limits, buffers, frame);
  return frame;
}

void read_rgbd(const std::string& id, const fs::path& color, const fs::path& depth, const Intrinsics& K,
               double depth_scale, DepthEncoding accepted, const InputLimits& limits, ImageReadBuffers& buffers,
               Frame& frame) {
  frame.index = 0;
  frame.id = id;
  frame.source = color.native();
  frame.intrinsics = K;
  frame.gt_label.reset();
  frame.gt_poses.clear();
  frame.gravity.reset();
  read_color_into(color, limits, buffers, frame.color);
  read_depth_into(depth, depth_scale, accepted, limits, buffers, frame.depth);
  if (frame.depth.same_size(frame.color)) return;
  throw IoError(depth.string() + ": depth is " + std::to_string(frame.depth.width) + "x" +
                std::to_string(frame.depth.height) + " but colour " + frame.source + " is " +
                std::to_string(frame.color.width) + "x" + std::to_string(frame.color.height));
}

void require_valid(const Intrinsics& K, const fs::path& origin) {
  try {
    K.validate();
  } catch (const std::invalid_argument& e) {
    throw IoError(origin.string() + ": " + e.what());
  }
}

std::optional<Frame> IndexedSource::next() {
  if (pos_ >= count_) return std::nullopt;
  const std::size_t i = pos_++;
  Frame f = read(i);
  f.index = i;
  return f;
}

bool IndexedSource::next_into(Frame& frame) {
  if (pos_ >= count_) return false;
  const std::size_t i = pos_++;
  read_into(i, frame);
  frame.index = i;
  return true;
}

void IndexedSource::seek(std::size_t index) {
  if (index > count_) {
    throw std::out_of_range("seek(" + std::to_string(index) + ") beyond the " +
                            std::to_string(count_) + " frames");
  }
  pos_ = index;
}

}  // namespace detail

namespace fs = std::filesystem;

Format parse_format(const std::string& s) {
  if (s == "auto") return Format::Auto;
  if (s == "ycbv") return Format::Ycbv;
  if (s == "tum") return Format::Tum;
  if (s == "folder") return Format::Folder;
  throw std::invalid_argument("unknown source format '" + s +
                              "' (expected auto, ycbv, tum or folder)");
}

std::string to_string(Format f) {
  switch (f) {
    case Format::Auto:
      return "auto";
    case Format::Ycbv:
      return "ycbv";
    case Format::Tum:
      return "tum";
    case Format::Folder:
      return "folder";
  }
  return "unknown";
}

void SourceOptions::validate() const {
  if (!(std::isfinite(depth_scale) && depth_scale > 0)) {
    throw std::invalid_argument("SourceOptions: depth_scale must be finite and > 0");
  }
  if (!(std::isfinite(tum_max_dt) && tum_max_dt >= 0)) {
    throw std::invalid_argument("SourceOptions: tum_max_dt must be finite and >= 0 (seconds)");
  }
  limits.validate();
}

Format detect_format(const fs::path& path) {
  detail::require_directory(path);
  std::error_code ec;
  if (fs::is_regular_file(path / "rgb.txt", ec) && fs::is_regular_file(path / "depth.txt", ec))
    return Format::Tum;
  if (fs::is_directory(path / "color", ec) && fs::is_directory(path / "depth", ec))
    return Format::Folder;
  bool color = false, meta = false;
  for (const fs::path& f : detail::list_files(path)) {
    const std::string name = f.filename().string();
    auto ends_with = [&](const std::string& suffix) {
      return name.size() > suffix.size() &&
             name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0;
    };
    color = color || ends_with("-color.png");
    meta = meta || ends_with("-meta.mat");
    if (color && meta) return Format::Ycbv;
  }
  throw IoError(path.string() +
                ": no known source format (expected rgb.txt + depth.txt, color/ + depth/, or "
                "NNNNNN-color.png + NNNNNN-meta.mat files)");
}

std::unique_ptr<FrameSource> open_source(const SourceOptions& options) {
  options.validate();
  if (options.path.empty()) throw IoError("open_source: empty source path");
  const Format f = options.format == Format::Auto ? detect_format(options.path) : options.format;
  detail::require_directory(options.path);
  switch (f) {
    case Format::Ycbv:
      return detail::open_ycbv(options);
    case Format::Tum:
      return detail::open_tum(options);
    case Format::Folder:
      return detail::open_folder(options);
    case Format::Auto:
      break;
  }
  throw std::logic_error("open_source: unhandled format");
}

}  // namespace objrecon::io
