#include "cmd_run.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <memory>
#include <stdexcept>
#include <string>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/repeat_source.hpp"
#include "objrecon/pipeline/resume.hpp"
#include "objrecon/pipeline/fusion_run.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "progress.hpp"
#include "segmenters.hpp"

namespace objrecon::app {

namespace {

void print_table(const pipeline::RunSummary& s) {
  std::printf("\n%-10s %10s %10s\n", "stage", "median ms", "mean ms");
  auto row = [](const char* n, const pipeline::StageStats& st) {
    std::printf("%-10s %10.3f %10.3f\n", n, st.median, st.mean);
  };
  row("read", s.read);
  row("segment", s.segment);
  row("vjtr", s.vjtr);
  row("bcc_drop", s.bcc_drop);
  row("write", s.write);
  if (s.fuse.mean > 0) row("fuse", s.fuse);
  row("compute", s.compute);
  std::printf("\nframes %zu, points %zu (dropped %zu), fps_compute %.1f, fps_end_to_end %.1f\n", s.frames,
              s.points, s.dropped, s.fps_compute, s.fps_end_to_end);
}

}  // namespace

void add_source_options(CLI::App& cmd, RunCliOptions& o) {
  cmd.add_option("--format", o.format, "auto|ycbv|tum|folder")->capture_default_str();
  cmd.add_option("--depth-scale", o.depth_scale, "Plain folder: depth value / scale = metres")->capture_default_str();
  cmd.add_option("--tum-intrinsics", o.tum_intrinsics, "TUM: fr1|fr2|fr3|default or a file");
  cmd.add_option("--max-image-size", o.max_image_size,
                 "Refuse frames larger than WxH pixels (checked in the file header, before decoding)")
      ->capture_default_str();
}

void add_pipeline_options(CLI::App& cmd, RunCliOptions& o) {
  add_segmenter_options(cmd, o.segmenter);
  auto& v = o.recon.vjtr;
  cmd.add_option("--points", o.points, "Point selection: stride (k = w/5)|contour|all")->capture_default_str();
  cmd.add_option("--stride", v.stride, "Stride selection: k = w / stride")->capture_default_str();
  cmd.add_option("--depth", o.depth, "VJTR depth: raw|recover (paper 5x5 mean)|surface|learned (network)|hybrid (network, surface where unsure)")
      ->capture_default_str();
  cmd.add_option("--vjtr-model", o.vjtr_model,
                 std::string("--depth learned/hybrid: model file (default: the shipped models/") + kShippedVjtrModel + ")");
  cmd.add_option("--min-confidence", o.recon.vjtr.min_confidence, "--depth learned: drop points of lower confidence (hybrid: repair them from the surface)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  cmd.add_option("--hybrid-primary", o.hybrid_primary,
                 "--depth hybrid: learned (network where confident, surface for the rest) | surface (surface "
                 "where it resolves a point, network where confident for the rest)")
      ->capture_default_str();
  cmd.add_option("--bcc", o.bcc, "BCC-Drop: paper (Algorithm 1)|cluster|none")->capture_default_str();
  cmd.add_option("--lambda", o.recon.bcc.lambda, "BCC-Drop paper mode: radial factor")->capture_default_str();
  cmd.add_option("--neighbor-fraction", o.recon.bcc.neighbor_fraction, "BCC-Drop: d_c neighbour fraction")
      ->capture_default_str();
  cmd.add_option("--band", v.band_px, "VJTR: contour band checked against the surface, px")->capture_default_str();
  cmd.add_option("--support", v.support_radius, "VJTR: surface fit half-window, px")->capture_default_str();
  cmd.add_option("--tol-abs", v.tol_abs_m, "VJTR: absolute depth tolerance, m")->capture_default_str();
  cmd.add_option("--fill-radius", v.max_fill_radius, "VJTR: furthest fill from the surface, px")->capture_default_str();
  cmd.add_option("--drop-within", v.drop_within_px, "VJTR: drop points this close to the contour, px");
  cmd.add_option("--drop-filled-within", v.drop_filled_within_px,
                 "VJTR: drop filled (not measured) points this close to the contour, px");
  cmd.add_option("--grazing-rms", v.grazing_rms_factor,
                 "VJTR: grazing points are dropped only where depth is noisier than this many sigma(z)")
      ->capture_default_str();
  cmd.add_option("--max-tilt", v.max_tilt_deg, "VJTR: drop contour points on surfaces tilted more, deg")
      ->capture_default_str();
  cmd.add_flag("--quadric-fit", v.quadratic, "VJTR: fit quadrics, not planes, to the surface");
  cmd.add_flag("--normalize", o.recon.normalize, "Write Eq. (12)-(14) normalised coordinates, not metres");
  cmd.add_option("--threads", o.recon.threads, "Worker threads for the per-object stages")->capture_default_str();
  cmd.add_option("--export", o.export_format, "Also write each object to OUT/objects/: none|ply|pcd")
      ->capture_default_str();
  cmd.add_option("--max-frames", o.max_frames, "Stop after N frames (0 = all)")->capture_default_str();
}

void add_fusion_options(CLI::App& cmd, RunCliOptions& o) {
  auto& f = o.fusion;
  cmd.add_flag("--fuse", o.fuse, "Fuse the frames: one TSDF model per object, camera tracking, stable object ids");
  cmd.add_option("--poses", o.poses, "--fuse: known camera poses (TUM trajectory file) instead of ICP tracking");
  cmd.add_option("--track", o.track, "--fuse: ICP on static surfaces only (objects masked) | all (objects too)")
      ->capture_default_str()
      ->check(CLI::IsMember({"static", "all"}));
  cmd.add_option("--segment-every", o.segment_every,
                 "--fuse: segment every N-th frame; the others carry the masks by projecting the object models")
      ->capture_default_str();
  cmd.add_option("--fuse-voxel", f.tsdf.voxel_size, "--fuse: voxel size, m")->capture_default_str();
  cmd.add_option("--fuse-truncation", f.tsdf.truncation, "--fuse: TSDF truncation, m")->capture_default_str();
  cmd.add_option("--fuse-min-weight", f.min_weight, "--fuse: output only voxels fused from this many views")
      ->capture_default_str();
}

io::SourceOptions source_options(const RunCliOptions& o) {
  io::SourceOptions so;
  so.path = o.input;
  so.format = io::parse_format(o.format);
  so.depth_scale = o.depth_scale;
  so.tum_intrinsics = o.tum_intrinsics;
  so.read_labels = o.segmenter.name == "ground-truth";  // nothing else in run reads them
  const std::string& m = o.max_image_size;
  const auto x = m.find('x');
  std::size_t used_w = 0, used_h = 0;
  try {
    if (x == std::string::npos) throw std::invalid_argument(m);
    so.limits.max_image_width = std::stoi(m.substr(0, x), &used_w);
    so.limits.max_image_height = std::stoi(m.substr(x + 1), &used_h);
  } catch (const std::logic_error&) {
    used_w = 0;
  }
  if (used_w == 0 || used_w != x || used_h == 0 || used_h != m.size() - x - 1 ||
      so.limits.max_image_width < 1 || so.limits.max_image_height < 1)
    throw std::invalid_argument("--max-image-size '" + m + "': expected WxH, e.g. 4096x4096");
  return so;
}

pipeline::RunOptions pipeline_options(const RunCliOptions& o) {
  pipeline::RunOptions ro;
  ro.out_dir = o.out;
  ro.recon = o.recon;
  ro.recon.vjtr.selection = parse_point_selection(o.points);
  ro.recon.vjtr.depth = parse_depth_mode(o.depth);
  ro.recon.vjtr.hybrid_primary = parse_hybrid_primary(o.hybrid_primary);
  ro.recon.bcc.mode = parse_bcc_mode(o.bcc);
  ro.max_frames = o.max_frames;
  ro.export_format = pipeline::parse_export_format(o.export_format);
  attach_learned_vjtr(ro.recon, o.vjtr_model, o.recon.threads);
  ro.validate();
  return ro;
}

int run_command(const RunCliOptions& o) {
  try {
    auto ro = pipeline_options(o);
    ro.resume = o.resume;
    if (o.resume && o.repeat > 1)
      throw std::invalid_argument("--resume and --repeat: a repeated recording overwrites its outputs, it cannot be resumed");
    if (o.resume && o.fuse)
      throw std::invalid_argument("--resume and --fuse: the fused models are not saved between runs, so a fused run cannot be resumed; rerun it without --resume");
    if (o.segment_every == 0) throw std::invalid_argument("--segment-every must be >= 1");
    auto source = io::open_source(source_options(o));
    if (o.repeat > 1) source = io::repeat_source(std::move(source), o.repeat);
    ro.input_digest = pipeline::input_digest(o.input);
    auto seg = make_segmenter(o.segmenter, *source, o.recon.threads);
    ro.segmenter_name = seg->name();
    std::unique_ptr<pipeline::FusionRun> fusion;
    if (o.fuse) {
      auto fp = o.fusion;
      fp.track_static_only = o.track == "static";
      fusion = std::make_unique<pipeline::FusionRun>(
          fp, o.poses.empty() ? std::vector<pipeline::StampedPose>{} : pipeline::read_tum_trajectory(o.poses));
      fusion->attach(ro);
      ro.segment_every = o.segment_every;
    } else if (!o.poses.empty()) {
      throw std::invalid_argument("--poses needs --fuse");
    } else if (o.segment_every > 1) {
      throw std::invalid_argument("--segment-every needs --fuse (the masks are carried by the fused models)");
    }
    std::fprintf(stderr, "objrecon run: %s -> %s\n", source->description().c_str(), o.out.c_str());
    ProgressBar bar("frames");
    const auto summary = pipeline::run(*source, *seg, ro, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
    bar.finish();
    if (summary.frames == 0) {
      std::fprintf(stderr, "error: %s: no frames were read\n", o.input.c_str());
      return 1;
    }
    print_table(summary);
    if (fusion) std::printf("fused objects %zu\n", fusion->fuser().objects().size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nerror: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app
