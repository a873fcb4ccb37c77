// Internal: the concrete frame sources and what they share. Not installed, not public.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"

namespace objrecon::io::detail {

namespace fs = std::filesystem;

[[nodiscard]] std::unique_ptr<FrameSource> open_ycbv(const SourceOptions& options);
[[nodiscard]] std::unique_ptr<FrameSource> open_tum(const SourceOptions& options);
[[nodiscard]] std::unique_ptr<FrameSource> open_folder(const SourceOptions& options);

/// Throws IoError unless `dir` is an existing folder.
void require_directory(const fs::path& dir);
/// Throws IoError unless `file` is an existing regular file; `what` names its role.
void require_file(const fs::path& file, const std::string& what);
/// Regular files directly inside `dir`, sorted by name.
[[nodiscard]] std::vector<fs::path> list_files(const fs::path& dir);
/// Reads one colour/depth pair into a frame (id, source, intrinsics, colour, depth in metres =
/// value / depth_scale). Throws IoError naming the file: unreadable images, a depth pixel type
/// `accepted` does not allow, colour and depth of different sizes, or either over `limits`.
[[nodiscard]] Frame read_rgbd(const std::string& id, const fs::path& color, const fs::path& depth,
                              const Intrinsics& K, double depth_scale, DepthEncoding accepted,
                              const InputLimits& limits);
/// read_rgbd into `frame` (every field reset; the image buffers and `buffers` reused).
void read_rgbd(const std::string& id, const fs::path& color, const fs::path& depth, const Intrinsics& K,
               double depth_scale, DepthEncoding accepted, const InputLimits& limits, ImageReadBuffers& buffers,
               Frame& frame);
/// Throws IoError naming the file when frame.intrinsics fail Intrinsics::validate.
void require_valid(const Intrinsics& K, const fs::path& origin);

/// A recording of `count` frames read by index; handles position, seek and the frame index.
class IndexedSource : public FrameSource {
 public:
  explicit IndexedSource(std::size_t count) : count_(count) {}
  [[nodiscard]] std::optional<std::size_t> size() const final { return count_; }
  [[nodiscard]] std::optional<Frame> next() final;
  [[nodiscard]] bool next_into(Frame& frame) final;
  void seek(std::size_t index) final;

 protected:
  /// Reads frame `index` < size(); need not set Frame::index.
  [[nodiscard]] virtual Frame read(std::size_t index) const = 0;
  /// read() into `frame`, reusing its buffers where the source can (default: read()).
  virtual void read_into(std::size_t index, Frame& frame) { frame = read(index); }

 private:
  std::size_t count_;
  std::size_t pos_ = 0;
};

/// An IndexedSource whose frames are decoded by fill(): read() into fresh buffers, read_into()
/// into the source's own, which are kept from frame to frame.
class BufferedSource : public IndexedSource {
 public:
  using IndexedSource::IndexedSource;

 protected:
  /// Reads frame `index` < size() into `frame`, decoding through `buffers`.
  virtual void fill(std::size_t index, ImageReadBuffers& buffers, Frame& frame) const = 0;
  [[nodiscard]] Frame read(std::size_t index) const final {
    ImageReadBuffers buffers;
    Frame f;
    fill(index, buffers, f);
    return f;
  }
  void read_into(std::size_t index, Frame& frame) final { fill(index, buffers_, frame); }

 private:
  ImageReadBuffers buffers_;
};

}  // namespace objrecon::io::detail
