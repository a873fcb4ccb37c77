// objrecon: RGB-D recordings -> clean, metric, labelled point clouds per object.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <thread>

#include "cmd_eval.hpp"
#include "cmd_run.hpp"

int main(int argc, char** argv) {
  using namespace objrecon;
  CLI::App app{"objrecon: clean, labelled, metric 3D point clouds of the objects an RGB-D camera sees"};
  app.require_subcommand(1);

  app::RunCliOptions run;
  std::string points = "stride", bcc = "cluster", depth = "surface";
  auto* r = app.add_subcommand("run", "Reconstruct every object of every frame of a recording");
  r->add_option("--input", run.input, "YCB-Video scene, TUM sequence or plain folder")->required();
  r->add_option("--format", run.format, "auto|ycbv|tum|folder")->capture_default_str();
  r->add_option("--segmenter", run.segmenter, "geometric|ground-truth")->capture_default_str();
  r->add_option("--points", points, "Point selection: stride (k = w/5)|contour|all")->capture_default_str();
  r->add_option("--stride", run.recon.vjtr.stride, "Stride selection: k = w / stride")->capture_default_str();
  r->add_option("--depth", depth, "VJTR depth: raw|recover (paper 5x5 mean)|surface")->capture_default_str();
  r->add_option("--bcc", bcc, "BCC-Drop: paper (Algorithm 1)|cluster|none")->capture_default_str();
  r->add_option("--lambda", run.recon.bcc.lambda, "BCC-Drop paper mode: radial factor")->capture_default_str();
  r->add_option("--neighbor-fraction", run.recon.bcc.neighbor_fraction, "BCC-Drop: d_c neighbour fraction")
      ->capture_default_str();
  r->add_option("--band", run.recon.vjtr.band_px, "VJTR: contour band checked against the surface, px")
      ->capture_default_str();
  r->add_option("--support", run.recon.vjtr.support_radius, "VJTR: surface fit half-window, px")->capture_default_str();
  r->add_option("--tol-abs", run.recon.vjtr.tol_abs_m, "VJTR: absolute depth tolerance, m")->capture_default_str();
  r->add_option("--fill-radius", run.recon.vjtr.max_fill_radius, "VJTR: furthest fill from the surface, px")
      ->capture_default_str();
  r->add_option("--drop-within", run.recon.vjtr.drop_within_px, "VJTR: drop points this close to the contour, px");
  r->add_option("--drop-filled-within", run.recon.vjtr.drop_filled_within_px,
                "VJTR: drop filled (not measured) points this close to the contour, px");
  r->add_option("--max-tilt", run.recon.vjtr.max_tilt_deg, "VJTR: drop contour points on surfaces tilted more, deg")
      ->capture_default_str();
  r->add_flag("--quadric-fit", run.recon.vjtr.quadratic, "VJTR: fit quadrics, not planes, to the surface");
  r->add_flag("--normalize", run.recon.normalize, "Write Eq. (12)-(14) normalised coordinates, not metres");
  r->add_option("--out", run.out, "Output folder")->capture_default_str();
  r->add_option("--threads", run.recon.threads, "Worker threads for the per-object stages")->capture_default_str();
  r->add_option("--export", run.export_format, "Also write each object to OUT/objects/: none|ply|pcd")
      ->capture_default_str();
  r->add_option("--max-frames", run.max_frames, "Stop after N frames (0 = all)")->capture_default_str();
  r->add_option("--depth-scale", run.depth_scale, "Plain folder: depth value / scale = metres")
      ->capture_default_str();
  r->add_option("--tum-intrinsics", run.tum_intrinsics, "TUM: fr1|fr2|fr3|default or a file");

  app::EvalCliOptions ev;
  auto* e = app.add_subcommand("eval", "Evaluate a reconstruction against the posed meshes of a scene");
  e->add_option("--input", ev.input, "YCB-Video-layout scene with poses and models")->required();
  e->add_option("--recon", ev.recon, "Output folder of `objrecon run`")->required();
  e->add_option("--pairs", ev.pairs, "Segment pairs per object (J >= 12)")->capture_default_str();
  e->add_option("--seed", ev.seed, "Seed for picking the pairs")->capture_default_str();
  e->add_option("--format", ev.format, "auto|ycbv|tum|folder")->capture_default_str();
  e->add_option("--out", ev.out, "Folder for eval.md and eval.json (default: the recon folder)");
  e->add_option("--threads", ev.threads, "Threads for the point-to-surface queries")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& err) {
    return app.exit(err);
  }
  if (r->parsed()) {
    try {
      run.recon.vjtr.selection = parse_point_selection(points);
      run.recon.vjtr.depth = parse_depth_mode(depth);
      run.recon.bcc.mode = parse_bcc_mode(bcc);
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "error: %s\n", ex.what());
      return 1;
    }
    return app::run_command(run);
  }
  if (e->parsed()) return app::run_eval_command(ev);
  return 1;
}
