#include "cmd_run.hpp"

#include <unistd.h>

#include <cstdio>
#include <exception>
#include <memory>

#include "objrecon/io/frame_source.hpp"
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
  row("compute", s.compute);
  std::printf("\nframes %zu, points %zu (dropped %zu), fps_compute %.1f, fps_end_to_end %.1f\n", s.frames,
              s.points, s.dropped, s.fps_compute, s.fps_end_to_end);
}

}  // namespace

int run_command(const RunCliOptions& o) {
  try {
    io::SourceOptions so;
    so.path = o.input;
    so.format = io::parse_format(o.format);
    so.depth_scale = o.depth_scale;
    so.tum_intrinsics = o.tum_intrinsics;
    auto source = io::open_source(so);
    auto seg = make_segmenter(o.segmenter, *source, o.recon.threads);
    pipeline::RunOptions ro;
    ro.out_dir = o.out;
    ro.recon = o.recon;
    attach_learned_vjtr(ro.recon, o.vjtr_model, o.recon.threads);
    ro.segmenter_name = seg->name();
    ro.max_frames = o.max_frames;
    ro.export_format = pipeline::parse_export_format(o.export_format);
    ro.validate();
    std::fprintf(stderr, "objrecon run: %s -> %s\n", source->description().c_str(), o.out.c_str());
    ProgressBar bar("frames");
    const auto summary = pipeline::run(*source, *seg, ro, [&](std::size_t d, std::size_t t) { bar.update(d, t); });
    bar.finish();
    if (summary.frames == 0) {
      std::fprintf(stderr, "error: %s: no frames were read\n", o.input.c_str());
      return 1;
    }
    print_table(summary);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "\nerror: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app
