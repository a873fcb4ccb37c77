// TUM RGB-D sequences: rgb.txt + depth.txt, associated by nearest timestamp.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <system_error>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/intrinsics_io.hpp"
#include "sources.hpp"

namespace objrecon::io::detail {
namespace {

constexpr double kTumDepthScale = 5000.0;  // 16-bit value / 5000 = metres
/// Rounding slack when comparing |t_rgb - t_depth| with tum_max_dt: epoch stamps near 1e9 s hold
/// only ~1e-7 s of precision in a double.
constexpr double kStampTolerance = 1e-6;

struct Entry {
  double t = 0;
  std::string stamp;  ///< As written, for the frame id.
  fs::path file;
};

/// Parses "timestamp path" lines; '#' starts a comment line.
std::vector<Entry> read_list(const fs::path& seq, const fs::path& list, const InputLimits& limits) {
  check_file_size(list, limits.max_text_bytes, "TUM list", "max_text_bytes");
  const std::string text = read_file_bytes(list);
  std::vector<Entry> out;
  std::istringstream in(text);
  std::string line;
  for (std::size_t line_no = 1; std::getline(in, line); ++line_no) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    Entry e;
    std::string file;
    if (!(ls >> e.stamp >> file)) {
      throw IoError(list.string() + ":" + std::to_string(line_no) +
                    ": expected \"timestamp path\", got '" + line + "'");
    }
    const auto r = std::from_chars(e.stamp.data(), e.stamp.data() + e.stamp.size(), e.t);
    if (r.ec != std::errc() || r.ptr != e.stamp.data() + e.stamp.size() || !std::isfinite(e.t)) {
      throw IoError(list.string() + ":" + std::to_string(line_no) + ": bad timestamp '" + e.stamp +
                    "'");
    }
    e.file = seq / file;
    out.push_back(std::move(e));
  }
  if (out.empty()) throw IoError(list.string() + ": no entries");
  return out;
}

// Published calibration of the TUM RGB-D benchmark ("File Formats" page, Intrinsic Camera
// Calibration of the Kinect): https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats
Intrinsics tum_intrinsics(const SourceOptions& o) {
  const std::string& s = o.tum_intrinsics;
  if (s == "fr1") return {517.3, 516.5, 318.6, 255.3, 0};
  if (s == "fr2") return {520.9, 521.0, 325.1, 249.7, 0};
  if (s == "fr3") return {535.4, 539.2, 320.1, 247.6, 0};
  if (s == "default") return {525.0, 525.0, 319.5, 239.5, 0};
  if (s.empty()) {
    std::error_code ec;
    const fs::path json = o.path / "intrinsics.json";
    if (fs::exists(json, ec)) return read_intrinsics_json(json, o.limits).intrinsics;
    return {525.0, 525.0, 319.5, 239.5, 0};
  }
  const fs::path file(s);
  std::error_code ec;
  if (!fs::exists(file, ec)) {
    throw IoError(file.string() +
                  ": TUM intrinsics is neither fr1/fr2/fr3/default nor an existing file");
  }
  return read_intrinsics_file(file, o.limits).intrinsics;
}

struct Pair {
  std::string id;
  fs::path color, depth;
};

class TumSource final : public IndexedSource {
 public:
  TumSource(fs::path seq, std::vector<Pair> pairs, Intrinsics K, std::size_t n_rgb,
            InputLimits limits)
      : IndexedSource(pairs.size()),
        seq_(std::move(seq)),
        pairs_(std::move(pairs)),
        K_(K),
        n_rgb_(n_rgb),
        limits_(limits) {}

  [[nodiscard]] std::string description() const override {
    return "TUM RGB-D sequence " + seq_.string() + " (" + std::to_string(pairs_.size()) +
           " frames of " + std::to_string(n_rgb_) + " rgb images associated)";
  }

 protected:
  [[nodiscard]] Frame read(std::size_t index) const override {
    const Pair& p = pairs_[index];
    return read_rgbd(p.id, p.color, p.depth, K_, kTumDepthScale, DepthEncoding::Uint16, limits_);
  }

 private:
  fs::path seq_;
  std::vector<Pair> pairs_;
  Intrinsics K_;
  std::size_t n_rgb_;
  InputLimits limits_;
};

}  // namespace

std::unique_ptr<FrameSource> open_tum(const SourceOptions& options) {
  const fs::path& seq = options.path;
  require_directory(seq);
  const fs::path rgb_list = seq / "rgb.txt", depth_list = seq / "depth.txt";
  require_file(rgb_list, "TUM rgb.txt");
  require_file(depth_list, "TUM depth.txt");
  const Intrinsics K = tum_intrinsics(options);
  require_valid(K, options.tum_intrinsics.empty() ? seq : fs::path(options.tum_intrinsics));

  const std::vector<Entry> rgb = read_list(seq, rgb_list, options.limits);
  std::vector<Entry> depth = read_list(seq, depth_list, options.limits);
  std::sort(depth.begin(), depth.end(), [](const Entry& a, const Entry& b) { return a.t < b.t; });

  std::vector<Pair> pairs;
  for (const Entry& c : rgb) {
    // Nearest depth stamp: the first one >= c.t or the one before it.
    const auto it = std::lower_bound(depth.begin(), depth.end(), c.t,
                                     [](const Entry& e, double t) { return e.t < t; });
    const Entry* best = nullptr;
    if (it != depth.end()) best = &*it;
    if (it != depth.begin() && (best == nullptr || c.t - std::prev(it)->t < best->t - c.t))
      best = &*std::prev(it);
    if (best != nullptr && std::abs(best->t - c.t) <= options.tum_max_dt + kStampTolerance)
      pairs.push_back({c.stamp, c.file, best->file});
  }
  if (pairs.empty()) {
    throw IoError(rgb_list.string() + ": no rgb frame has a depth frame in " + depth_list.string() +
                  " within " + std::to_string(options.tum_max_dt) + " s");
  }
  return std::make_unique<TumSource>(seq, std::move(pairs), K, rgb.size(), options.limits);
}

}  // namespace objrecon::io::detail
