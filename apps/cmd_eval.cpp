#include "cmd_eval.hpp"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <utility>

#include "objrecon/eval/evaluate.hpp"
#include "objrecon/eval/plots.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/eval/fused_eval.hpp"
#include "objrecon/pipeline/batch_merge.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "progress.hpp"

namespace objrecon::app {

namespace {

/// NAME=DIR pairs of --compare, in order; throws std::invalid_argument for a malformed or repeated one.
std::vector<std::pair<std::string, std::string>> parse_compare(const std::vector<std::string>& items,
                                                               const std::string& main_name) {
  std::vector<std::pair<std::string, std::string>> out;
  std::set<std::string> names = {main_name};
  for (const auto& item : items) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      throw std::invalid_argument("--compare '" + item + "': expected NAME=DIR");
    }
    std::string name = item.substr(0, eq);
    if (!names.insert(name).second) {
      throw std::invalid_argument("--compare '" + item + "': series name '" + name + "' is used twice");
    }
    out.emplace_back(std::move(name), item.substr(eq + 1));
  }
  return out;
}

/// Without --recon: runs the default pipeline with the chosen segmenter into `out`; returns it.
std::string reconstruct_first(const EvalCliOptions& options, const io::SourceOptions& src) {
  if (options.out.empty()) throw std::invalid_argument("eval without --recon needs --out (where the reconstruction goes)");
  auto source = io::open_source(src);
  const auto seg = make_segmenter(options.segmenter, *source, options.threads);
  pipeline::RunOptions ro;
  ro.out_dir = options.out;
  ro.segmenter_name = seg->name();
  ro.recon.vjtr.depth = parse_depth_mode(options.depth);
  attach_learned_vjtr(ro.recon, options.vjtr_model, options.threads);
  ProgressBar bar("frames reconstructed (" + seg->name() + ")");
  (void)pipeline::run(*source, *seg, ro, [&](std::size_t done, std::size_t total) { bar.update(done, total); });
  bar.finish();
  return options.out;
}

/// Legend name of the main reconstruction: its folder name.
std::string series_name(const std::string& dir) {
  std::filesystem::path p(dir);
  if (p.filename().empty()) p = p.parent_path();
  const std::string name = p.filename().string();
  return name.empty() ? "recon" : name;
}

int merge_command(const EvalCliOptions& options) {
  try {
    const auto report = pipeline::merge_batch(options.merge);
    const std::filesystem::path out = options.out.empty() ? options.merge : options.out;
    std::filesystem::create_directories(out);
    const std::string md = report.to_markdown();
    io::write_text_atomic(out / "batch-report.json", report.to_json());
    io::write_text_atomic(out / "batch-report.md", md);
    std::fputs(md.c_str(), stdout);
    std::fprintf(stderr, "wrote batch-report.md and batch-report.json in %s\n", out.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int fused_command(const EvalCliOptions& options) {
  try {
    if (options.input.empty() || options.recon.empty()) throw std::invalid_argument("eval --fused needs --input SCENE and --recon DIR");
    io::SourceOptions src;
    src.path = options.input;
    src.format = io::parse_format(options.format);
    eval::FusedEvalParams params;
    params.threads = options.threads;
    const auto report = eval::evaluate_fused(src, options.recon, params);
    const std::filesystem::path out = std::filesystem::path(options.out.empty() ? options.recon : options.out);
    std::filesystem::create_directories(out);
    const std::string md = report.to_markdown();
    io::write_text_atomic(out / "fused-eval.md", md);
    io::write_text_atomic(out / "fused-eval.json", report.to_json());
    io::write_text_atomic(out / "trajectory-gt.txt", report.gt_trajectory_tum);
    std::fputs(md.c_str(), stdout);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

int run_eval_command(const EvalCliOptions& options) {
  if (!options.merge.empty()) return merge_command(options);
  if (options.fused) return fused_command(options);
  ProgressBar bar("frames evaluated");
  try {
    if (options.input.empty()) throw std::invalid_argument("eval needs --input SCENE (or --merge ROOT)");
    io::SourceOptions src;
    src.path = options.input;
    src.format = io::parse_format(options.format);
    eval::EvalParams params;
    params.pairs = options.pairs;
    params.seed = options.seed;
    params.threads = options.threads;
    const std::string recon = options.recon.empty() ? reconstruct_first(options, src) : options.recon;
    const auto compare = parse_compare(options.compare, series_name(recon));
    const auto progress = [&](std::size_t done, std::size_t total) { bar.update(done, total); };
    std::vector<eval::PlotSeries> series;
    series.push_back({series_name(recon), eval::evaluate(src, recon, params, progress)});
    bar.finish();
    for (const auto& [name, dir] : compare) {
      ProgressBar cbar("frames evaluated (" + name + ")");
      series.push_back({name, eval::evaluate(src, dir, params, [&](std::size_t done, std::size_t total) {
                          cbar.update(done, total);
                        })});
      cbar.finish();
    }
    const eval::EvalReport& report = series.front().report;
    const std::filesystem::path out = std::filesystem::path(options.out.empty() ? recon : options.out);
    std::filesystem::create_directories(out);
    const std::string md = report.to_markdown();
    io::write_text_atomic(out / "eval.md", md);
    io::write_text_atomic(out / "eval.json", report.to_json());
    io::write_text_atomic(out / "stage_ms.svg", eval::stage_ms_svg(series));
    io::write_text_atomic(out / "errors.svg", eval::errors_svg(series));
    io::write_text_atomic(out / "coverage.svg", eval::coverage_svg(series));
    std::fputs(md.c_str(), stdout);
    std::fprintf(stderr, "wrote eval.md, eval.json, stage_ms.svg, errors.svg and coverage.svg in %s\n",
                 out.string().c_str());
    return 0;
  } catch (const std::exception& e) {
    bar.finish();
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app
