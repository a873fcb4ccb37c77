// objrecon: RGB-D recordings -> clean, metric, labelled point clouds per object.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <thread>

#include "cmd_batch.hpp"
#include "cmd_eval.hpp"
#include "cmd_gt_depth.hpp"
#include "cmd_record.hpp"
#include "cmd_render.hpp"
#include "cmd_run.hpp"
#include "cmd_synth.hpp"
#include "cmd_view.hpp"

int main(int argc, char** argv) {
  using namespace objrecon;
  // Every frame allocates and frees the same large image buffers; keep them in the heap
  // instead of returning them to the kernel, which would fault them in again each frame.
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  // One heap arena for all threads: the reader, compute, writer and worker threads otherwise each
  // grow an arena of their own that keeps its high-water mark (scripts/soak, 1,000 frames: 6 MiB
  // less RSS and +0.59 % instead of +0.83 % after warm-up; README "Reliability").
  mallopt(M_ARENA_MAX, 1);
  CLI::App app{"objrecon: clean, labelled, metric 3D point clouds of the objects an RGB-D camera sees"};
  app.require_subcommand(1);

  app::RunCliOptions run;
  run.recon.threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u));
  auto* r = app.add_subcommand("run", "Reconstruct every object of every frame of a recording");
  r->add_option("--input", run.input, "YCB-Video scene, TUM sequence or plain folder")->required();
  app::add_source_options(*r, run);
  app::add_pipeline_options(*r, run);
  app::add_fusion_options(*r, run);
  r->add_option("--out", run.out, "Output folder")->capture_default_str();
  r->add_option("--repeat", run.repeat,
                "Play the recording N times in a row (soak tests; the outputs of a frame overwrite each other)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  r->add_flag("--resume", run.resume,
              "Finish an interrupted run in --out: keep the frames whose outputs are complete, redo the rest "
              "(refused when --out was made with other options or input)");

  app::BatchCliOptions bt;
  bt.run.recon.threads = run.recon.threads;
  auto* b = app.add_subcommand("batch", "Reconstruct one shard of a list of sequences (a stateless cluster worker)");
  b->add_option("--list", bt.list,
                "File, one sequence a line: PATH [--format F] [--depth-scale S] [--tum-intrinsics T] [--name N]; "
                "'#' starts a comment; relative paths are relative to the file")
      ->required();
  b->add_option("--shard", bt.shard, "i/N: this worker takes the list positions p with p % N == i")->capture_default_str();
  b->add_option("--out", bt.out, "ROOT: ROOT/<name>/ per sequence (summary.json last), ROOT/shards/")->required();
  app::add_pipeline_options(*b, bt.run);

  app::EvalCliOptions ev;
  auto* e = app.add_subcommand("eval", "Evaluate a reconstruction against the posed meshes of a scene");
  auto* e_input = e->add_option("--input", ev.input, "YCB-Video-layout scene with poses and models (required unless --merge)");
  e->add_option("--merge", ev.merge, "Merge the shards of `objrecon batch --out ROOT` into ROOT/batch-report.{md,json}")
      ->excludes(e_input);
  auto* e_recon = e->add_option("--recon", ev.recon, "Output folder of `objrecon run` (or --segmenter: reconstruct into --out first)");
  app::add_segmenter_options(*e, ev.segmenter, e_recon);
  e->add_option("--depth", ev.depth, "Without --recon: VJTR depth raw|recover|surface|learned|hybrid")
      ->capture_default_str()
      ->excludes(e_recon);
  e->add_option("--vjtr-model", ev.vjtr_model, "Without --recon, --depth learned|hybrid: model file (default: shipped)")
      ->excludes(e_recon);
  e->add_option("--pairs", ev.pairs, "Segment pairs per object (J >= 12)")->capture_default_str();
  e->add_option("--seed", ev.seed, "Seed for picking the pairs")->capture_default_str();
  e->add_option("--format", ev.format, "auto|ycbv|tum|folder")->capture_default_str();
  e->add_option("--out", ev.out, "Folder for eval.md and eval.json (default: the recon folder)");
  e->add_flag("--fused", ev.fused, "Evaluate `run --fuse` outputs: ATE, model accuracy, completeness, identity (fused-eval.md/.json)");
  e->add_option("--threads", ev.threads, "Threads for the point-to-surface queries")->capture_default_str();
  e->add_option("--compare", ev.compare,
                "NAME=DIR: another reconstruction of the scene, drawn beside it in the plots (repeatable)");

  app::RenderCliOptions rd;
  auto* rn = app.add_subcommand("render", "Headless (OSMesa) picture of one frame of a reconstruction");
  rn->add_option("--input", rd.input, "The recording that was reconstructed")->required();
  auto* rn_recon = rn->add_option("--recon", rd.recon, "Output folder of `objrecon run` (or --segmenter: reconstruct the frame now)");
  app::add_segmenter_options(*rn, rd.segmenter, rn_recon);
  rn->add_option("--out", rd.out, "PNG to write")->required();
  rn->add_option("--view", rd.view, "front|top|orbit")->capture_default_str();
  rn->add_option("--frame", rd.frame, "Frame position in the recording, 0-based")->capture_default_str();
  rn->add_option("--colors", rd.colors, "true|instance")->capture_default_str();
  rn->add_option("--size", rd.size, "WxH of the picture (image left, 3D view right)")->capture_default_str();
  rn->add_option("--bits", rd.bits, "Colour bits per channel in the PNG (5 = small docs images)")->capture_default_str();
  rn->add_option("--format", rd.format, "auto|ycbv|tum|folder")->capture_default_str();
  rn->add_option("--depth-scale", rd.depth_scale, "Plain folder: depth value / scale = metres")->capture_default_str();
  rn->add_option("--fused", rd.fused, "Output folder of `objrecon run --fuse`: the fused models and the camera path "
                                     "(to --frame, else the whole run) in the world frame");

  app::ViewCliOptions vw;
  auto* vi = app.add_subcommand("view", "Interactive viewer; the pipeline runs beside it");
  vi->add_option("--input", vw.input, "Recording, live (Kinect v1) or fake:PATH (30 Hz replay)")->required();
  vi->add_option("--format", vw.format, "auto|ycbv|tum|folder")->capture_default_str();
  app::add_segmenter_options(*vi, vw.segmenter);
  vi->add_option("--view", vw.view, "front|top|orbit")->capture_default_str();
  vi->add_option("--colors", vw.colors, "true|instance")->capture_default_str();
  vi->add_option("--size", vw.size, "Window WxH")->capture_default_str();
  vi->add_option("--screenshot", vw.screenshot, "Write a screenshot of the window here once frames show");
  vi->add_option("--screenshot-bits", vw.screenshot_bits, "Colour bits per channel of the screenshot")
      ->capture_default_str();
  vi->add_option("--export-dir", vw.export_dir, "Key E writes per-object PLY here")->capture_default_str();
  vi->add_option("--seconds", vw.seconds, "Close after this long (0 = when closed)")->capture_default_str();
  vi->add_flag("--loop", vw.loop, "Replay the recording from the start at its end");
  vi->add_flag("--fuse", vw.fuse, "Show the fused models growing in the world frame (first camera), with the camera path");
  vi->add_option("--track", vw.track, "--fuse: ICP on static surfaces only | all")->capture_default_str()
      ->check(CLI::IsMember({"static", "all"}));
  vi->add_option("--threads", vw.recon.threads, "Worker threads for the per-object stages")->capture_default_str();
  vi->add_option("--depth-scale", vw.depth_scale, "Plain folder: depth value / scale = metres")->capture_default_str();

  app::RecordCliOptions rc;
  auto* re = app.add_subcommand("record", "Record a live camera (or any recording) into the plain-folder format");
  re->add_option("--input", rc.input, "live (Kinect v1), fake:PATH or a recording")->required();
  re->add_option("--out", rc.out, "Folder: color/, depth/ (16-bit mm), intrinsics.json")->required();
  re->add_option("--max-frames", rc.max_frames, "Stop after N frames (0 = until the source ends)")->capture_default_str();
  re->add_option("--format", rc.format, "auto|ycbv|tum|folder")->capture_default_str();
  re->add_option("--depth-scale", rc.depth_scale, "Plain folder input: depth value / scale = metres")->capture_default_str();
  re->add_option("--fake-faults", rc.fake_faults,
                 "fake:PATH: inject faults, KEY=N,...: stall_after, stall_s, disconnect_after, mid_frame (0/1), "
                 "garbage_every, drop_every, rate_hz, timeout_s");

  app::SynthCliOptions syn;
  auto* sy = app.add_subcommand("synth", "Write a synthetic tabletop recording (YCB-Video layout) with exact ground truth");
  sy->add_option("--out", syn.out, "Output folder")->required();
  sy->add_option("--objects", syn.objects, "Labelled objects (1..50)")->capture_default_str();
  sy->add_option("--frames", syn.frames, "Frames")->capture_default_str();
  sy->add_option("--seed", syn.seed, "Seed (same seed = same bytes)")->capture_default_str();
  sy->add_option("--sensor", syn.sensor, "kinect2|xtion|ideal")->capture_default_str();
  sy->add_option("--motion", syn.motion, "static|orbit")->capture_default_str();
  sy->add_option("--slide", syn.slide, "Tabletop: one object slides this far along the table, metres (its true pose per frame is in meta.mat)")
      ->capture_default_str();
  sy->add_option("--slide-start", syn.slide_start, "Tabletop: first frame in which the sliding object has moved")->capture_default_str();
  sy->add_option("--models", syn.models, "YCB models folder instead of the built-in shapes");
  sy->add_option("--threads", syn.threads, "Frames rendered at once")->capture_default_str();
  sy->add_option("--layout", syn.layout, "tabletop (one scene, a camera path) | ycb-train (a new scene of textured YCB models per frame) | office (a room: desk, shelf, chair, objects on all of them; one room per seed)")
      ->capture_default_str();
  sy->add_option("--models-textured", syn.models_textured, "ycb-train, office: textured YCB models folder (<class>/textured.obj); tabletop: use --objects of them (textured, YCB-Video class ids) instead of the built-in shapes");
  sy->add_option("--objects-min", syn.objects_min, "ycb-train: fewest YCB objects per scene")->capture_default_str();
  sy->add_option("--objects-max", syn.objects_max, "ycb-train: most YCB objects per scene")->capture_default_str();
  sy->add_option("--distractors-min", syn.distractors_min, "ycb-train: fewest distractor shapes (label 0)")
      ->capture_default_str();
  sy->add_option("--distractors-max", syn.distractors_max, "ycb-train: most distractor shapes")->capture_default_str();
  sy->add_option("--frames-per-layout", syn.frames_per_layout, "ycb-train: camera poses per scene")->capture_default_str();

  app::GtDepthCliOptions gd;
  auto* g = app.add_subcommand("gt-depth", "Ground-truth depth and owner per frame from the posed meshes (eval rasteriser)");
  g->add_option("--input", gd.input, "YCB-Video-layout scene with poses and models")->required();
  g->add_option("--out", gd.out, "Folder for NNNNNN-depth-gt.png and NNNNNN-owner-gt.png")->required();
  g->add_option("--format", gd.format, "auto|ycbv|tum|folder")->capture_default_str();
  g->add_option("--factor-depth", gd.factor_depth, "depth-gt.png value / factor = metres")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& err) {
    return app.exit(err);
  }
  if (r->parsed()) return app::run_command(run);
  if (b->parsed()) return app::run_batch_command(bt);
  if (e->parsed()) return app::run_eval_command(ev);
  if (sy->parsed()) return app::run_synth_command(syn);
  if (g->parsed()) return app::run_gt_depth_command(gd);
  if (rn->parsed()) {
    rd.frame_given = rn->count("--frame") > 0;
    return app::run_render_command(rd);
  }
  if (vi->parsed()) return app::run_view_command(vw);
  if (re->parsed()) return app::run_record_command(rc);
  return 1;
}
