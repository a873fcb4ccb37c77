// Frame sources: YCB-Video scene folders, TUM RGB-D sequences and plain colour/depth folders.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "objrecon/core/types.hpp"
#include "objrecon/io/input_limits.hpp"

namespace objrecon::io {

/// Bad or unreadable input. The message always names the file and the problem.
class IoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Format { Auto, Ycbv, Tum, Folder };

[[nodiscard]] Format parse_format(const std::string& s);  ///< "auto|ycbv|tum|folder"; throws.
[[nodiscard]] std::string to_string(Format f);

/// How to open a source. Defaults suit the bundled data.
struct SourceOptions {
  std::filesystem::path path;  ///< Scene / sequence / folder.
  Format format = Format::Auto;
  /// Plain folder: depth value / depth_scale = metres (1000 = millimetre PNGs).
  double depth_scale = 1000.0;
  /// TUM: "fr1", "fr2", "fr3", "default" (525/525/319.5/239.5), or a path to an intrinsics
  /// file (Open3D PinholeCameraIntrinsic JSON, or "fx fy cx cy" text). Empty = look for
  /// intrinsics.json in the sequence folder, then use "default".
  std::string tum_intrinsics;
  /// TUM: the largest |t_rgb - t_depth| accepted when associating, seconds.
  double tum_max_dt = 0.020;
  /// Bounds on every file the source reads (frame size 4096x4096, file sizes, meta.mat arrays);
  /// see input_limits.hpp.
  InputLimits limits;
  /// YCB-Video (and synthetic scenes in its layout): read each frame's label image into
  /// Frame::gt_label. Only the ground-truth segmenter and evaluation use it; without it a frame is
  /// read faster and holds 0.3 MB less (640x480). Poses and intrinsics are read either way.
  bool read_labels = true;

  /// Throws std::invalid_argument unless depth_scale is finite and > 0, tum_max_dt is finite
  /// and >= 0 and limits.validate() passes. open_source calls it.
  void validate() const;
};

/// A recording of frames, read in order. Not thread-safe: use one source per thread.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Number of frames; std::nullopt for a live stream.
  [[nodiscard]] virtual std::optional<std::size_t> size() const = 0;
  /// The next frame, or std::nullopt at the end. Throws IoError on bad input; the read position
  /// still moves past that frame, so a caller may report it and go on.
  [[nodiscard]] virtual std::optional<Frame> next() = 0;
  /// next() into `frame`, whose image buffers a source may reuse (the recordings do: a frame of
  /// the size of the last one then allocates no pixels); false at the end (frame unspecified).
  /// Every field of the frame is set as next() sets it.
  [[nodiscard]] virtual bool next_into(Frame& frame) {
    std::optional<Frame> f = next();
    if (!f) return false;
    frame = std::move(*f);
    return true;
  }
  /// Moves the read position of a recording (index == size() means "at the end"); throws
  /// std::out_of_range beyond that and std::logic_error on a live source.
  virtual void seek(std::size_t index) = 0;
  /// Human-readable description, e.g. "YCB-Video scene ../shared/data/ycbv/0001 (20 frames)".
  [[nodiscard]] virtual std::string description() const = 0;
  /// Class names by 1-based id (entry 0 is ""), when the source knows them; else empty.
  [[nodiscard]] virtual std::vector<std::string> class_names() const { return {}; }
  /// Folder of object meshes (<class>/textured_simple.obj), when the source has one.
  [[nodiscard]] virtual std::optional<std::filesystem::path> models_dir() const { return {}; }
};

/// Detects the format of `path` (TUM: rgb.txt and depth.txt; folder: color/ and depth/;
/// YCB-Video: *-color.png with *-meta.mat). Throws IoError naming the path when it is not a
/// folder or none fits.
///
/// YCB-Video scene: frames NNNNNN-{color,depth,meta}.{png,png,mat}, optional NNNNNN-label.png
/// (class id per pixel, 8 or 16 bit -> Frame::gt_label). Intrinsics, depth factor and poses come
/// from meta.mat (see ycbv_meta.hpp). Class names are the sorted sub-folders of <scene>/models,
/// else <scene>/../models. Frame id = NNNNNN.
/// TUM RGB-D: "timestamp path" lines in rgb.txt / depth.txt ('#' = comment); each rgb frame takes
/// the nearest depth frame within tum_max_dt, unmatched rgb frames are skipped. Depth / 5000.
/// Frame id = the rgb timestamp as written.
/// Folder: color/ and depth/ images paired by file stem (sorted by stem; a colour image without
/// depth is an error, extra depth images are ignored), intrinsics.json (Open3D layout, see
/// intrinsics_io.hpp) required. Depth: 16-bit / depth_scale or 32-bit float metres.
[[nodiscard]] Format detect_format(const std::filesystem::path& path);

/// Opens a source. Throws IoError (missing folder, no frames, bad intrinsics, ...).
[[nodiscard]] std::unique_ptr<FrameSource> open_source(const SourceOptions& options);

}  // namespace objrecon::io
