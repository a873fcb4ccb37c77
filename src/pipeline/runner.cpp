#include "objrecon/pipeline/runner.hpp"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <memory>
#include <thread>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/pipeline/resume.hpp"

namespace objrecon::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
using nlohmann::json;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// A bounded blocking queue; close() wakes every waiter.
template <typename T>
class Channel {
 public:
  explicit Channel(std::size_t cap) : cap_(std::max<std::size_t>(1, cap)) {}
  bool push(T v) {
    std::unique_lock<std::mutex> lk(m_);
    not_full_.wait(lk, [&] { return q_.size() < cap_ || closed_; });
    if (closed_) return false;
    q_.push_back(std::move(v));
    not_empty_.notify_one();
    return true;
  }
  std::optional<T> pop() {
    std::unique_lock<std::mutex> lk(m_);
    not_empty_.wait(lk, [&] { return !q_.empty() || closed_; });
    if (q_.empty()) return std::nullopt;
    T v = std::move(q_.front());
    q_.pop_front();
    not_full_.notify_one();
    return v;
  }
  /// The front item when there is one; never waits.
  std::optional<T> try_pop() {
    std::lock_guard<std::mutex> lk(m_);
    if (q_.empty()) return std::nullopt;
    T v = std::move(q_.front());
    q_.pop_front();
    not_full_.notify_one();
    return v;
  }
  /// push() when there is room and the channel is open; never waits (false: `v` is dropped).
  bool try_push(T v) {
    std::lock_guard<std::mutex> lk(m_);
    if (closed_ || q_.size() >= cap_) return false;
    q_.push_back(std::move(v));
    not_empty_.notify_one();
    return true;
  }
  void close() {
    std::lock_guard<std::mutex> lk(m_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

 private:
  std::size_t cap_;
  std::deque<T> q_;
  bool closed_ = false;
  std::mutex m_;
  std::condition_variable not_empty_, not_full_;
};

struct ReadItem {
  Frame frame;
  StageTimes t;
  std::optional<FrameRecord> done;  ///< Resuming: the frame's outputs are complete already.
};

/// What the writer needs of a frame: its images are released before the frame is queued for
/// writing, so that the frames waiting there hold only their results (bounded, smaller peak heap).
struct FrameHeader {
  std::string id;
  std::size_t index = 0;
  int width = 0, height = 0;
  Intrinsics intrinsics;

  static FrameHeader of(const Frame& f) { return {f.id, f.index, f.depth.width, f.depth.height, f.intrinsics}; }
};

struct WriteItem {
  FrameHeader frame;
  FrameReconstruction rec;
  StageTimes t;
  std::optional<FrameRecord> done;
  bool masks_carried = false;
};

/// Records the first error raised on any thread.
class ErrorSlot {
 public:
  void set(std::exception_ptr e) {
    std::lock_guard<std::mutex> lk(m_);
    if (!e_) e_ = e;
  }
  void rethrow() {
    std::lock_guard<std::mutex> lk(m_);
    if (e_) std::rethrow_exception(e_);
  }

 private:
  std::mutex m_;
  std::exception_ptr e_;
};

StageStats stats(const std::vector<StageTimes>& v, double (*get)(const StageTimes&)) {
  std::vector<double> x;
  x.reserve(v.size());
  double sum = 0;
  for (const auto& t : v) {
    x.push_back(get(t));
    sum += x.back();
  }
  return {v.empty() ? 0.0 : sum / static_cast<double>(v.size()), median(x)};
}

json params_json(const RunOptions& o) {
  const auto& v = o.recon.vjtr;
  const auto& b = o.recon.bcc;
  return json{
      {"segmenter", o.segmenter_name},
      {"points", to_string(v.selection)},
      {"stride", v.stride},
      {"depth", to_string(v.depth)},
      {"recovery_radius_px", v.recovery_radius},
      {"band_px", v.band_px},
      {"support_radius_px", v.support_radius},
      {"tol_abs_m", v.tol_abs_m},
      {"tol_sigma", v.tol_sigma},
      {"noise_coeff_per_m", v.noise_coeff},
      {"min_confidence", v.min_confidence},
      {"hybrid_primary", to_string(v.hybrid_primary)},
      {"bcc", to_string(b.mode)},
      {"bcc_neighbor_fraction", b.neighbor_fraction},
      {"bcc_lambda", b.lambda},
      {"bcc_gap_min_m", b.gap_min_m},
      {"bcc_gap_dc_factor", b.gap_dc_factor},
      {"normalize", o.recon.normalize},
      {"threads", o.recon.threads},
  };
}

json times_json(const StageTimes& t) {
  json j{{"read", t.read}, {"segment", t.segment}, {"vjtr", t.vjtr}, {"bcc_drop", t.bcc_drop}, {"write", t.write}};
  if (t.fuse > 0) j["fuse"] = t.fuse;
  return j;
}


/// Lowers the calling thread's scheduling priority by `nice` steps (Linux: per thread), so
/// that file I/O yields the cores to the compute stages. Best effort: failure is harmless.
void lower_priority(int nice) {
  if (nice <= 0) return;
  const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
  (void)::setpriority(PRIO_PROCESS, tid, ::getpriority(PRIO_PROCESS, tid) + nice);
}

/// Prepares out_dir before the first frame: removes the temporaries of an interrupted run, and
/// either checks the manifest (resume) or removes an old summary.json and writes run.json.
void prepare_out_dir(const RunOptions& o, const std::string& manifest) {
  namespace fs = std::filesystem;
  remove_temp_files(o.out_dir);
  remove_temp_files(o.out_dir / "objects");
  const fs::path run_json = o.out_dir / "run.json";
  std::error_code ec;
  if (o.resume && fs::exists(run_json, ec)) {
    check_manifest(run_json, io::read_file_bytes(run_json), manifest);
    return;
  }
  if (o.resume && !folder_empty(o.out_dir)) {
    throw std::invalid_argument(o.out_dir.string() +
                                ": has files but no run.json, so it was not made by objrecon run (or by an older "
                                "version); cannot resume it: run without --resume or choose another --out");
  }
  fs::create_directories(o.out_dir);
  fs::remove(o.out_dir / "summary.json", ec);  // a folder without summary.json is unfinished
  io::write_text_atomic(run_json, manifest);
}

}  // namespace

ExportFormat parse_export_format(const std::string& s) {
  if (s == "none" || s.empty()) return ExportFormat::None;
  if (s == "ply") return ExportFormat::Ply;
  if (s == "pcd") return ExportFormat::Pcd;
  throw std::invalid_argument("unknown export format '" + s + "' (expected ply or pcd)");
}

std::string parameters_json(const RunOptions& options) { return params_json(options).dump(); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t h = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h), v.end());
  if (v.size() % 2 == 1) return v[h];
  const double hi = v[h];
  return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(h)));
}

void RunOptions::validate() const {
  recon.validate();
  if (queue_depth == 0) throw std::invalid_argument("run: queue_depth must be >= 1");
  if (segment_every == 0) throw std::invalid_argument("run: segment_every must be >= 1");
  if (segment_every > 1 && !carry_masks)
    throw std::invalid_argument("run: segment_every > 1 needs masks to carry between segmentations (fusion)");
}

std::string frame_json(const FrameHeader& frame, const FrameReconstruction& rec, const StageTimes& t,
                       const RunOptions& options, bool masks_carried) {
  json inst = json::array();
  for (const auto& o : rec.objects) {
    inst.push_back({{"id", o.id},
                    {"class_id", o.class_id},
                    {"class_name", o.class_name},
                    {"score", o.score},
                    {"bbox", {o.box.u0, o.box.v0, o.box.u1, o.box.v1}},
                    {"w", o.w},
                    {"k", o.k},
                    {"kept", o.points.size()},
                    {"dropped", o.dropped.size()},
                    {"recovered", o.recovered},
                    {"repaired", o.repaired},
                    {"unresolved", o.unresolved},
                    {"edge_dropped", o.edge_dropped},
                    {"low_confidence", o.low_confidence},
                    {"surface_fallback", o.surface_fallback},
                    {"bcc_dc_m", o.dc},
                    {"bcc_radius_m", o.radius}});
    if (o.object_id > 0) inst.back()["object_id"] = o.object_id;
  }
  json j{{"frame", frame.id},
         {"index", frame.index},
         {"width", frame.width},
         {"height", frame.height},
         {"intrinsics",
          {{"fx", frame.intrinsics.fx}, {"fy", frame.intrinsics.fy}, {"cx", frame.intrinsics.cx},
           {"cy", frame.intrinsics.cy}, {"skew", frame.intrinsics.skew}}},
         {"units", options.recon.normalize ? "normalized" : "metres"},
         {"instances", inst},
         {"stage_ms", times_json(t)},
         {"parameters", params_json(options)}};
  if (options.segment_every > 1) j["masks"] = masks_carried ? "carried" : "segmented";
  return j.dump(2) + "\n";
}

RunSummary run(io::FrameSource& source, const segment::InstanceSegmenter& segmenter,
               const RunOptions& options, const Progress& progress) {
  options.validate();
  const bool write = !options.out_dir.empty();
  const std::size_t total = std::min(source.size().value_or(0),
                                     options.max_frames ? options.max_frames : SIZE_MAX);
  Channel<ReadItem> to_compute(options.queue_depth);
  Channel<WriteItem> to_write(options.queue_depth);
  // Frames go round: the reader fills one from `spare`, the compute stage gives it back once the
  // frame is reconstructed, so that a recording's frames reuse the same few image buffers (the
  // heap's high-water mark is reached in the first frames). As many as can be in flight: one
  // being read, queue_depth queued, one being computed.
  const std::size_t n_frames = options.queue_depth + 2;
  Channel<Frame> spare(n_frames);
  for (std::size_t k = 0; k < n_frames; ++k) (void)spare.push(Frame{});
  // The same for the reconstructions: the writer gives them back once written. At most
  // queue_depth wait for the writer and one is being written, so one of the n_frames is always
  // spare when compute needs it, whatever the threads' timing (a new one is made only if not).
  Channel<FrameReconstruction> spare_recs(n_frames);
  for (std::size_t k = 0; k < n_frames; ++k) (void)spare_recs.push(FrameReconstruction{});
  ErrorSlot error;
  RunSummary sum;
  std::mutex sum_m;

  // The per-frame stage times that the medians need (48 bytes a frame) are sized before the first
  // frame for a recording (up to 1M frames), so that they do not grow the heap in steps later.
  std::size_t n_done = 0;  // entries of sum.per_frame in use (under sum_m)
  sum.per_frame.resize(std::min<std::size_t>(total, std::size_t{1} << 20));
  auto record = [&](const StageTimes& t) {
    if (n_done < sum.per_frame.size()) sum.per_frame[n_done] = t;
    else sum.per_frame.push_back(t);
    return ++n_done;
  };
  if (write) prepare_out_dir(options, run_manifest_json(options, source.description()));
  const auto t_start = Clock::now();
  std::thread reader([&] {
    lower_priority(options.io_nice);
    try {
      for (std::size_t n = 0; options.max_frames == 0 || n < options.max_frames; ++n) {
        std::optional<Frame> f = spare.pop();
        if (!f) break;
        const auto t0 = Clock::now();
        if (!source.next_into(*f)) break;
        ReadItem item{std::move(*f), {}, {}};
        item.t.read = ms_since(t0);
        if (write && options.resume) item.done = completed_frame(options.out_dir, item.frame.id, options.export_format);
        if (!to_compute.push(std::move(item))) break;
      }
    } catch (...) {
      error.set(std::current_exception());
    }
    to_compute.close();
    spare.close();
  });
  std::thread writer([&] {
    lower_priority(options.io_nice);
    try {
      // Reused from frame to frame: the frame's points, the PLY's bytes, the PNG encoder's buffers.
      std::vector<ObjectPoint> pts;
      std::string ply_bytes;
      io::ImageWriteBuffers png;
      while (auto item = to_write.pop()) {
        const auto t0 = Clock::now();
        if (item->done) {
          std::size_t done = 0;
          {
            std::lock_guard<std::mutex> lk(sum_m);
            done = record(item->done->t);
            sum.points += item->done->points;
            sum.dropped += item->done->dropped;
            sum.objects += item->done->objects;
          }
          if (progress) progress(done, total);
          continue;
        }
        if (write) {
          std::filesystem::create_directories(options.out_dir);  // once there is something to write
          pts.clear();
          for (const auto& o : item->rec.objects) pts.insert(pts.end(), o.points.begin(), o.points.end());
          const std::string& id = item->frame.id;
          io::write_ply(options.out_dir / (id + ".ply"), pts, ply_bytes);
          io::write_label_png16(options.out_dir / (id + "-instances.png"), item->rec.instances, png);
          if (options.export_format != ExportFormat::None) {
            const auto dir = options.out_dir / "objects";
            std::filesystem::create_directories(dir);
            for (const auto& o : item->rec.objects) {
              const std::string name = id + "-" + std::to_string(o.id) + "-" +
                                       (o.class_name.empty() ? "object" : o.class_name);
              if (options.export_format == ExportFormat::Ply) io::write_ply(dir / (name + ".ply"), o.points);
              else io::write_pcd(dir / (name + ".pcd"), o.points);
            }
          }
          item->t.write = ms_since(t0);
          io::write_text_atomic(options.out_dir / (id + ".json"),
                                frame_json(item->frame, item->rec, item->t, options, item->masks_carried));
        }
        item->t.write = ms_since(t0);
        std::size_t done = 0;
        {
          std::lock_guard<std::mutex> lk(sum_m);
          done = record(item->t);
          for (const auto& o : item->rec.objects) {
            sum.points += o.points.size();
            sum.dropped += o.dropped.size();
            if (!o.points.empty()) ++sum.objects;
          }
        }
        (void)spare_recs.try_push(std::move(item->rec));
        if (progress) progress(done, total);
      }
    } catch (...) {
      error.set(std::current_exception());
      to_write.close();
      to_compute.close();
    }
  });

  try {
    // Reused from frame to frame: the segmenter's buffers and the instances' masks.
    const std::unique_ptr<segment::SegmenterWorkspace> workspace = segmenter.make_workspace();
    std::vector<Instance> inst;
    ReconstructWorkspace recon_ws;
    while (auto item = to_compute.pop()) {
      if (item->done) {
        WriteItem out{FrameHeader::of(item->frame), {}, item->t, item->done};
        (void)spare.push(std::move(item->frame));
        if (!to_write.push(std::move(out))) break;
        continue;
      }
      auto t0 = Clock::now();
      bool carried = false;
      if (options.segment_every > 1 && item->frame.index % options.segment_every != 0)
        carried = options.carry_masks(item->frame, inst);
      if (!carried) segmenter.segment_into(item->frame, workspace.get(), inst);
      item->t.segment = ms_since(t0);
      FrameReconstruction rec = spare_recs.try_pop().value_or(FrameReconstruction{});
      reconstruct(item->frame, inst, options.recon, rec, recon_ws);
      item->t.vjtr = rec.vjtr_ms;
      item->t.bcc_drop = rec.bcc_ms;
      if (options.on_frame) {
        t0 = Clock::now();
        options.on_frame(item->frame, rec);
        item->t.fuse = ms_since(t0);
      }
      WriteItem out{FrameHeader::of(item->frame), std::move(rec), item->t, {}, carried};
      (void)spare.push(std::move(item->frame));  // back to the reader now, not after the write
      if (!to_write.push(std::move(out))) break;
    }
  } catch (...) {
    error.set(std::current_exception());
    to_compute.close();
  }
  spare.close();
  to_write.close();
  reader.join();
  writer.join();
  error.rethrow();

  sum.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  sum.per_frame.resize(n_done);  // the frames done (fewer than sized after an error or max_frames)
  sum.frames = sum.per_frame.size();
  sum.read = stats(sum.per_frame, [](const StageTimes& t) { return t.read; });
  sum.segment = stats(sum.per_frame, [](const StageTimes& t) { return t.segment; });
  sum.vjtr = stats(sum.per_frame, [](const StageTimes& t) { return t.vjtr; });
  sum.bcc_drop = stats(sum.per_frame, [](const StageTimes& t) { return t.bcc_drop; });
  sum.write = stats(sum.per_frame, [](const StageTimes& t) { return t.write; });
  sum.compute = stats(sum.per_frame, [](const StageTimes& t) { return t.compute(); });
  sum.fuse = stats(sum.per_frame, [](const StageTimes& t) { return t.fuse; });
  if (options.on_finish && sum.frames > 0) options.on_finish();
  sum.fps_compute = sum.compute.median > 0 ? 1000.0 / sum.compute.median : 0.0;
  sum.fps_end_to_end = sum.wall_s > 0 ? static_cast<double>(sum.frames) / sum.wall_s : 0.0;
  if (write && sum.frames > 0) {
    auto st = [](const StageStats& s) { return json{{"mean", s.mean}, {"median", s.median}}; };
    json j{{"frames", sum.frames},
           {"source", source.description()},
           {"stage_ms",
            {{"read", st(sum.read)}, {"segment", st(sum.segment)}, {"vjtr", st(sum.vjtr)},
             {"bcc_drop", st(sum.bcc_drop)}, {"write", st(sum.write)}, {"compute", st(sum.compute)}}},
           {"fps_compute", sum.fps_compute},
           {"fps_end_to_end", sum.fps_end_to_end},
           {"wall_s", sum.wall_s},
           {"points", sum.points},
           {"dropped", sum.dropped},
           {"objects", sum.objects},
           {"parameters", params_json(options)}};
    if (sum.fuse.mean > 0) j["stage_ms"]["fuse"] = st(sum.fuse);
    io::write_text_atomic(options.out_dir / "summary.json", j.dump(2) + "\n");
  }
  return sum;
}

}  // namespace objrecon::pipeline
