#include "objrecon/pipeline/batch.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <exception>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <system_error>

#include "batch_json.hpp"
#include "objrecon/io/atomic_file.hpp"

namespace objrecon::pipeline {

namespace {

using nlohmann::json;

constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;
constexpr std::uint64_t kFnvPrime = 1099511628211ull;

std::uint64_t fnv1a(std::uint64_t h, const std::string& bytes) {
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= kFnvPrime;
  }
  return h;
}

double cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// The parameters that decide the results: everything but the thread count.
json result_parameters(const json& parameters) {
  json p = parameters;
  if (p.is_object()) p.erase("threads");
  return p;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

/// Adds the batch block to the summary.json that pipeline::run wrote last, atomically.
void finish_summary(const std::filesystem::path& dir, const Sequence& seq, const RunOptions& run,
                    double cpu_s) {
  const auto path = dir / "summary.json";
  json j = json::parse(io::read_file_bytes(path));
  j["batch"] = {{"name", seq.name},
                {"spec", seq.spec},
                {"max_frames", run.max_frames},
                {"cpu_s", cpu_s},
                {"digest", detail::hex64(result_digest(dir))}};
  io::write_text_atomic(path, j.dump(2) + "\n");
}

void write_manifest(const std::vector<Sequence>& list, const BatchOptions& o,
                    const std::vector<SequenceOutcome>& outcomes, double wall_s) {
  json names = json::array();
  for (const auto& s : list) names.push_back(s.name);
  json seqs = json::array();
  for (const auto& r : outcomes) {
    seqs.push_back({{"name", r.name},
                    {"position", r.position},
                    {"status", to_string(r.status)},
                    {"frames", r.frames},
                    {"objects", r.objects},
                    {"points", r.points},
                    {"wall_s", r.wall_s},
                    {"cpu_s", r.cpu_s},
                    {"error", r.error}});
  }
  const json m{{"shard", o.shard.index},
               {"count", o.shard.count},
               {"list_size", list.size()},
               {"list_digest", detail::hex64(list_digest(list))},
               {"list", names},
               {"threads", o.run.recon.threads},
               {"wall_s", wall_s},
               {"sequences", seqs}};
  const auto path = manifest_path(o.root, o.shard);
  std::filesystem::create_directories(path.parent_path());
  io::write_text_atomic(path, m.dump(2) + "\n");
}

SequenceOutcome run_one(const Sequence& seq, std::size_t position, const BatchOptions& o,
                        const SegmenterFactory& make_segmenter, const Progress& frames) {
  SequenceOutcome r;
  r.name = seq.name;
  r.position = position;
  const auto dir = o.root / seq.name;
  if (is_complete(dir, seq, o.run)) {
    const json j = json::parse(io::read_file_bytes(dir / "summary.json"));
    r.status = SequenceStatus::Skipped;
    r.frames = j.at("frames").get<std::size_t>();
    r.objects = j.value("objects", std::size_t{0});
    r.points = j.at("points").get<std::size_t>();
    return r;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = cpu_seconds();
  try {
    std::filesystem::remove_all(dir);  // a half-done or stale folder is redone from scratch
    auto source = io::open_source(seq.source);
    const auto seg = make_segmenter(*source);
    RunOptions ro = o.run;
    ro.out_dir = dir;
    if (seg->name() != ro.segmenter_name) {
      throw std::invalid_argument("batch: the segmenter is '" + seg->name() +
                                  "', the options say '" + ro.segmenter_name + "'");
    }
    const RunSummary s = run(*source, *seg, ro, frames);
    if (s.frames == 0) throw io::IoError(seq.source.path.string() + ": no frames were read");
    r.cpu_s = cpu_seconds() - c0;
    finish_summary(dir, seq, ro, r.cpu_s);
    r.status = SequenceStatus::Done;
    r.frames = s.frames;
    r.objects = s.objects;
    r.points = s.points;
  } catch (const std::exception& e) {
    r.status = SequenceStatus::Failed;
    r.error = e.what();
    r.cpu_s = cpu_seconds() - c0;
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace

void Shard::validate() const {
  if (count == 0) throw std::invalid_argument("shard: the shard count must be >= 1");
  if (index >= count) {
    throw std::invalid_argument("shard: index " + std::to_string(index) +
                                " is not below the count " + std::to_string(count) +
                                " (shards are 0-based)");
  }
}

std::vector<std::size_t> shard_positions(std::size_t total, const Shard& shard) {
  shard.validate();
  std::vector<std::size_t> out;
  for (std::size_t p = shard.index; p < total; p += shard.count) out.push_back(p);
  return out;
}

std::uint64_t list_digest(const std::vector<Sequence>& list) {
  std::uint64_t h = kFnvOffset;
  for (const auto& s : list) h = fnv1a(fnv1a(h, s.name + '\n'), s.spec + '\n');
  return h;
}

void check_sequence_list(const std::vector<Sequence>& list, const std::string& origin) {
  if (list.empty()) throw std::invalid_argument(origin + ": the list has no sequences");
  std::set<std::string> seen;
  for (const auto& s : list) {
    if (s.name.empty() || s.name.find('/') != std::string::npos || s.name.front() == '.') {
      throw std::invalid_argument(origin + ": '" + s.spec + "': bad sequence name '" + s.name +
                                  "' (a folder name: not empty, no '/', not starting with '.')");
    }
    if (!seen.insert(s.name).second) {
      throw std::invalid_argument(origin + ": two sequences are named '" + s.name +
                                  "' (give one another name with --name NAME on its line)");
    }
  }
}

void BatchOptions::validate() const {
  if (root.empty()) throw std::invalid_argument("batch: the output root is empty");
  if (run.segmenter_name.empty()) throw std::invalid_argument("batch: run.segmenter_name is empty");
  shard.validate();
  run.validate();
}

std::string to_string(SequenceStatus s) {
  switch (s) {
    case SequenceStatus::Done:
      return "done";
    case SequenceStatus::Skipped:
      return "skipped";
    case SequenceStatus::Failed:
      return "failed";
  }
  return "failed";
}

std::filesystem::path manifest_path(const std::filesystem::path& root, const Shard& shard) {
  return root / "shards" /
         ("shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".json");
}

std::uint64_t result_digest(const std::filesystem::path& dir) {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (e.is_regular_file() && (ends_with(n, ".ply") || ends_with(n, "-instances.png")))
      files.push_back(n);
  }
  std::sort(files.begin(), files.end());
  std::uint64_t h = kFnvOffset;
  for (const auto& n : files) h = fnv1a(fnv1a(h, n + '\n'), io::read_file_bytes(dir / n));
  return h;
}

bool is_complete(const std::filesystem::path& dir, const Sequence& seq, const RunOptions& run) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(dir / "summary.json", ec)) return false;
  try {
    const json j = json::parse(io::read_file_bytes(dir / "summary.json"));
    const json& b = j.at("batch");
    return b.at("name").get<std::string>() == seq.name &&
           b.at("spec").get<std::string>() == seq.spec &&
           b.at("max_frames").get<std::size_t>() == run.max_frames && b.at("digest").is_string() &&
           j.at("frames").get<std::size_t>() > 0 &&
           result_parameters(j.at("parameters")) ==
               result_parameters(json::parse(parameters_json(run)));
  } catch (const std::exception&) {
    return false;  // unreadable or from another run: not complete
  }
}

std::vector<SequenceOutcome> run_batch(const std::vector<Sequence>& list,
                                       const BatchOptions& options,
                                       const SegmenterFactory& make_segmenter,
                                       const BatchProgress& progress) {
  options.validate();
  check_sequence_list(list, options.root.string());
  std::filesystem::create_directories(options.root);
  const auto t0 = std::chrono::steady_clock::now();
  const auto mine = shard_positions(list.size(), options.shard);
  std::vector<SequenceOutcome> outcomes;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const Sequence& seq = list[mine[k]];
    if (progress.sequence) progress.sequence(k, mine.size(), seq, nullptr);
    outcomes.push_back(run_one(seq, mine[k], options, make_segmenter, progress.frames));
    if (progress.sequence) progress.sequence(k, mine.size(), seq, &outcomes.back());
  }
  write_manifest(list, options, outcomes,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return outcomes;
}

}  // namespace objrecon::pipeline
