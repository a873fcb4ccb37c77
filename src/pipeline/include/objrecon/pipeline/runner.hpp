// Runs the method over a recording: read -> segment -> VJTR -> BCC-Drop -> write, with the
// reader and the writer on their own threads so that I/O overlaps the computation.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/segmenter.hpp"

namespace objrecon::pipeline {

/// Milliseconds spent per stage on one frame.
struct StageTimes {
  double read = 0, segment = 0, vjtr = 0, bcc_drop = 0, write = 0;
  double fuse = 0;  ///< RunOptions::on_frame (multi-frame fusion); 0 without it.
  [[nodiscard]] double compute() const { return segment + vjtr + bcc_drop + fuse; }
};

struct StageStats {
  double mean = 0, median = 0;
};

struct RunSummary {
  std::size_t frames = 0;
  std::vector<StageTimes> per_frame;
  StageStats read, segment, vjtr, bcc_drop, write, compute, fuse;
  double wall_s = 0;           ///< First read to last write.
  double fps_compute = 0;      ///< 1000 / median(segment + vjtr + bcc_drop).
  double fps_end_to_end = 0;   ///< frames / wall_s.
  std::size_t points = 0, dropped = 0;
  std::size_t objects = 0;     ///< Objects (summed over frames) left with at least one point.
};

/// Per-object export besides the standard outputs.
enum class ExportFormat { None, Ply, Pcd };
[[nodiscard]] ExportFormat parse_export_format(const std::string& s);  ///< "none|ply|pcd"; throws

struct RunOptions {
  std::filesystem::path out_dir;  ///< Created if missing. Empty = write nothing.
  ReconstructParams recon;
  std::string segmenter_name;     ///< Recorded in the per-frame JSON.
  std::size_t max_frames = 0;     ///< 0 = all.
  std::size_t queue_depth = 3;    ///< Frames buffered between the threads.
  /// The reader and writer threads run this many nice steps below the caller, so that the
  /// compute stages get the cores first (0 = same priority).
  int io_nice = 10;
  /// Also write every object of every frame to out_dir/objects/FID-<id>-<class>.<ext>.
  ExportFormat export_format = ExportFormat::None;
  /// Finish an interrupted run in out_dir: frames whose outputs are complete are not redone
  /// (resume.hpp), the rest are. Throws std::invalid_argument when out_dir/run.json records other
  /// options or another input, or out_dir holds files but no run.json.
  bool resume = false;
  /// Identity of the input (pipeline::input_digest of --input), recorded in run.json; empty =
  /// unknown (then only the source description identifies the input).
  std::string input_digest;
  /// Called on the compute thread for every frame, in order, after its reconstruction and
  /// before it is written (multi-frame fusion sets ObjectReconstruction::object_id here).
  std::function<void(const Frame&, FrameReconstruction&)> on_frame;
  /// Called once after the last frame is written and before summary.json (fusion outputs).
  std::function<void()> on_finish;
  /// Segment only the frames whose index is a multiple of this (>= 1); the others take their
  /// instances from carry_masks (fusion: the object models projected into the frame), and
  /// their FID.json says "masks": "carried" ("segmented" on the others). Needs carry_masks when > 1.
  std::size_t segment_every = 1;
  /// Fills the instances of a frame that is not segmented (time counted as its segment stage);
  /// returns false when it cannot (no models yet), and the frame is segmented instead.
  std::function<bool(const Frame&, std::vector<Instance>&)> carry_masks;
  void validate() const;
};

/// Called after each frame is written: (frames done, total or 0 when unknown).
using Progress = std::function<void(std::size_t, std::size_t)>;

/// Runs the whole recording. Throws the first error of any stage (io::IoError names the file).
/// Every output file is written atomically. Order: summary.json of an earlier run is removed
/// (not when resuming), run.json (the manifest), per frame FID.ply, FID-instances.png, the
/// exported objects and FID.json last, and summary.json after the last frame. A process killed at
/// any point leaves complete files only (and hidden temporaries, removed by the next run).
[[nodiscard]] RunSummary run(io::FrameSource& source, const segment::InstanceSegmenter& segmenter,
                             const RunOptions& options, const Progress& progress = {});

/// The per-frame JSON document (instances, stage_ms, parameters), as written to FID.json.
/// `masks_carried`: written as "masks" when options.segment_every > 1.
[[nodiscard]] std::string frame_json(const Frame& frame, const FrameReconstruction& rec,
                                     const StageTimes& t, const RunOptions& options, bool masks_carried = false);

/// The "parameters" object of FID.json and summary.json (segmenter, VJTR, BCC-Drop, threads), as JSON text.
[[nodiscard]] std::string parameters_json(const RunOptions& options);

/// Median of a sample (0 for an empty one).
[[nodiscard]] double median(std::vector<double> v);

}  // namespace objrecon::pipeline
