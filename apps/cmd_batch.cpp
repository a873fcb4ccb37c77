#include "cmd_batch.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <sstream>
#include <stdexcept>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/pipeline/batch.hpp"
#include "progress.hpp"

namespace objrecon::app {

namespace {

/// "i/N" -> Shard; throws std::invalid_argument.
pipeline::Shard parse_shard(const std::string& s) {
  const auto slash = s.find('/');
  pipeline::Shard sh;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no '/'");
    std::size_t used = 0;
    const std::string i = s.substr(0, slash), n = s.substr(slash + 1);
    sh.index = std::stoul(i, &used);
    if (used != i.size() || i.empty() || i.front() == '-') throw std::invalid_argument("index");
    sh.count = std::stoul(n, &used);
    if (used != n.size() || n.empty() || n.front() == '-') throw std::invalid_argument("count");
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard '" + s + "': expected i/N with 0 <= i < N, e.g. 0/4");
  }
  sh.validate();
  return sh;
}

/// One list line: a recording as `objrecon run --input` takes it, with run's source options and
/// --name (its output folder; default: the recording's folder name). Relative paths are relative
/// to the list file's folder.
pipeline::Sequence parse_line(const std::string& line, const std::filesystem::path& list_dir) {
  CLI::App p;
  RunCliOptions o;
  std::string path, name;
  p.add_option("path", path)->required();
  add_source_options(p, o);
  p.add_option("--name", name);
  p.parse(line, false);
  std::filesystem::path full(path);
  if (full.is_relative()) full = list_dir / full;
  o.input = full.lexically_normal().string();
  pipeline::Sequence seq;
  seq.spec = line;
  seq.source = source_options(o);
  if (name.empty()) {
    auto p_norm = std::filesystem::path(path).lexically_normal();
    if (p_norm.filename().empty()) p_norm = p_norm.parent_path();
    name = p_norm.filename().string();
  }
  seq.name = name;
  return seq;
}

std::vector<pipeline::Sequence> read_list(const std::string& file) {
  const std::string text = io::read_file_bytes(file);
  const auto dir = std::filesystem::path(file).parent_path();
  std::vector<pipeline::Sequence> out;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    line = line.substr(first, line.find_last_not_of(" \t") - first + 1);
    try {
      out.push_back(parse_line(line, dir));
    } catch (const std::exception& e) {
      throw std::invalid_argument(file + ":" + std::to_string(n) + ": '" + line + "': " + e.what());
    }
  }
  pipeline::check_sequence_list(out, file);
  return out;
}

}  // namespace

int run_batch_command(const BatchCliOptions& o) {
  try {
    pipeline::BatchOptions bo;
    bo.root = o.out;
    bo.shard = parse_shard(o.shard);
    bo.run = pipeline_options(o.run);
    bo.run.segmenter_name = o.run.segmenter.name;
    const auto list = read_list(o.list);
    const auto mine = pipeline::shard_positions(list.size(), bo.shard);
    std::fprintf(stderr, "objrecon batch: shard %zu/%zu: %zu of the %zu sequences of %s -> %s\n",
                 bo.shard.index, bo.shard.count, mine.size(), list.size(), o.list.c_str(),
                 o.out.c_str());
    std::unique_ptr<ProgressBar> bar;
    pipeline::BatchProgress progress;
    progress.sequence = [&](std::size_t k, std::size_t of, const pipeline::Sequence& s,
                            const pipeline::SequenceOutcome* r) {
      if (r == nullptr) {
        bar = std::make_unique<ProgressBar>("frames of " + s.name);
        return;
      }
      bar->finish();
      const std::string tag =
          "[" + std::to_string(k + 1) + "/" + std::to_string(of) + "] " + s.name;
      if (r->status == pipeline::SequenceStatus::Skipped) {
        std::fprintf(stderr, "%s: skipped, complete (%zu frames)\n", tag.c_str(), r->frames);
      } else if (r->status == pipeline::SequenceStatus::Done) {
        std::fprintf(stderr, "%s: done, %zu frames, %zu objects, %zu points, %.1f s (CPU %.1f s)\n",
                     tag.c_str(), r->frames, r->objects, r->points, r->wall_s, r->cpu_s);
      } else {
        std::fprintf(stderr, "%s: FAILED: %s\n", tag.c_str(), r->error.c_str());
      }
    };
    progress.frames = [&](std::size_t d, std::size_t t) {
      if (bar) bar->update(d, t);
    };
    const auto threads = bo.run.recon.threads;
    const auto segmenter = o.run.segmenter;
    const auto outcomes = pipeline::run_batch(
        list, bo,
        [&](const io::FrameSource& src) { return make_segmenter(segmenter, src, threads); },
        progress);
    std::string failed;
    std::size_t n_failed = 0;
    for (const auto& r : outcomes) {
      if (r.status != pipeline::SequenceStatus::Failed) continue;
      failed += (n_failed++ ? ", " : "") + r.name;
    }
    if (n_failed > 0) {
      std::fprintf(
          stderr,
          "error: %zu of the shard's %zu sequences failed (%s); rerun the shard to retry them\n",
          n_failed, outcomes.size(), failed.c_str());
      return 1;
    }
    std::fprintf(stderr, "objrecon batch: shard %zu/%zu complete (%s)\n", bo.shard.index,
                 bo.shard.count, pipeline::manifest_path(bo.root, bo.shard).string().c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app
