#include "objrecon/pipeline/batch_merge.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <stdexcept>
#include <system_error>

#include "objrecon/io/atomic_file.hpp"

namespace objrecon::pipeline {

namespace {

using nlohmann::json;

struct Manifest {
  std::filesystem::path path;
  json doc;
};

/// ROOT/shards/shard-<i>-of-<n>.json, parsed; unreadable ones become problems.
std::vector<Manifest> read_manifests(const std::filesystem::path& root,
                                     std::vector<std::string>& problems) {
  std::vector<Manifest> out;
  const auto dir = root / "shards";
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return out;
  const std::regex name_re("shard-[0-9]+-of-[0-9]+\\.json");
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (!std::regex_match(e.path().filename().string(), name_re)) continue;
    try {
      out.push_back({e.path(), json::parse(io::read_file_bytes(e.path()))});
    } catch (const std::exception& ex) {
      problems.push_back(e.path().string() + ": unreadable manifest (" + ex.what() + ")");
    }
  }
  std::sort(out.begin(), out.end(),
            [](const Manifest& a, const Manifest& b) { return a.path < b.path; });
  return out;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// The sequence's summary, or a problem.
std::optional<MergedSequence> read_sequence(const std::filesystem::path& root,
                                            const std::string& name, std::size_t shard,
                                            std::vector<std::string>& problems) {
  const auto path = root / name / "summary.json";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    problems.push_back(path.string() + ": missing (sequence '" + name + "' is not complete)");
    return std::nullopt;
  }
  try {
    const json j = json::parse(io::read_file_bytes(path));
    const json& b = j.at("batch");
    if (b.at("name").get<std::string>() != name) {
      problems.push_back(path.string() + ": written for sequence '" +
                         b.at("name").get<std::string>() + "'");
      return std::nullopt;
    }
    MergedSequence s;
    s.name = name;
    s.spec = b.at("spec").get<std::string>();
    s.digest = b.at("digest").get<std::string>();
    s.cpu_s = b.at("cpu_s").get<double>();
    s.source = j.value("source", std::string());
    s.shard = shard;
    s.frames = j.at("frames").get<std::size_t>();
    s.objects = j.value("objects", std::size_t{0});
    s.points = j.at("points").get<std::size_t>();
    s.dropped = j.at("dropped").get<std::size_t>();
    s.wall_s = j.at("wall_s").get<double>();
    s.fps_end_to_end = j.at("fps_end_to_end").get<double>();
    s.compute_median_ms = j.at("stage_ms").at("compute").at("median").get<double>();
    return s;
  } catch (const std::exception& ex) {
    problems.push_back(path.string() + ": not a complete batch summary (" + ex.what() + ")");
    return std::nullopt;
  }
}

std::runtime_error merge_error(const std::filesystem::path& root,
                               const std::vector<std::string>& problems) {
  std::string msg = root.string() + ": cannot merge, " + std::to_string(problems.size()) +
                    " problem" + (problems.size() == 1 ? "" : "s") + ":";
  for (const auto& p : problems) msg += "\n  " + p;
  return std::runtime_error(msg);
}

}  // namespace

double BatchReport::frames_per_core_second() const {
  return cpu_s > 0 ? static_cast<double>(frames) / cpu_s : 0.0;
}

BatchReport merge_batch(const std::filesystem::path& root) {
  std::vector<std::string> problems;
  const auto manifests = read_manifests(root, problems);
  if (manifests.empty()) {
    problems.push_back((root / "shards").string() +
                       ": no shard manifests (has `objrecon batch` run into this root?)");
    throw merge_error(root, problems);
  }
  BatchReport r;
  r.root = root;
  // The shard count most manifests agree on (the first of them in name order on a tie); the
  // others are left over from another run.
  std::map<std::size_t, std::size_t> votes;
  for (const auto& m : manifests) ++votes[m.doc.at("count").get<std::size_t>()];
  const Manifest* ref = nullptr;
  for (const auto& m : manifests) {
    const auto c = m.doc.at("count").get<std::size_t>();
    if (ref == nullptr || votes[c] > votes[r.shard_count]) {
      ref = &m;
      r.shard_count = c;
    }
  }
  const json& first = ref->doc;
  const auto digest = first.at("list_digest").get<std::string>();
  const auto list = first.at("list").get<std::vector<std::string>>();
  std::map<std::size_t, const Manifest*> by_index;
  std::map<std::string, std::size_t> assigned;  // name -> shard
  for (const auto& m : manifests) {
    const auto count = m.doc.at("count").get<std::size_t>();
    const auto index = m.doc.at("shard").get<std::size_t>();
    if (count != r.shard_count) {
      problems.push_back(m.path.string() + ": a shard of " + std::to_string(count) +
                         ", the others are of " + std::to_string(r.shard_count) +
                         " (remove the manifests of the old run)");
      continue;
    }
    if (m.doc.at("list_digest").get<std::string>() != digest) {
      problems.push_back(m.path.string() + ": ran over another list than " + ref->path.string());
      continue;
    }
    by_index[index] = &m;
    MergedShard sh;
    sh.index = index;
    sh.threads = m.doc.value("threads", 0);
    sh.wall_s = m.doc.value("wall_s", 0.0);
    for (const auto& s : m.doc.at("sequences")) {
      const auto name = s.at("name").get<std::string>();
      const auto status = s.at("status").get<std::string>();
      if (const auto it = assigned.find(name); it != assigned.end()) {
        problems.push_back("sequence '" + name + "' done twice: by shard " +
                           std::to_string(it->second) + " and shard " + std::to_string(index));
        continue;
      }
      assigned[name] = index;
      if (s.at("position").get<std::size_t>() % count != index) {
        problems.push_back("sequence '" + name + "' run by shard " + std::to_string(index) +
                           ", which does not own it");
      }
      if (status == "failed") {
        problems.push_back("sequence '" + name + "' failed in shard " + std::to_string(index) +
                           ": " + s.value("error", std::string()));
      }
      if (status == "done") ++sh.done;
      if (status == "skipped") ++sh.skipped;
    }
    r.shards.push_back(sh);
  }
  for (std::size_t i = 0; i < r.shard_count; ++i) {
    if (by_index.count(i) == 0) {
      problems.push_back(
          "shard " + std::to_string(i) + " of " + std::to_string(r.shard_count) +
          " has not finished (no " +
          ("shard-" + std::to_string(i) + "-of-" + std::to_string(r.shard_count) + ".json") + ")");
    }
  }
  for (const auto& name : list) {
    const auto it = assigned.find(name);
    if (it == assigned.end()) {
      if (by_index.size() == r.shard_count)
        problems.push_back("sequence '" + name + "' missed by every shard");
      continue;
    }
    if (auto s = read_sequence(root, name, it->second, problems))
      r.sequences.push_back(std::move(*s));
  }
  for (const auto& [name, shard] : assigned) {
    if (std::find(list.begin(), list.end(), name) == list.end()) {
      problems.push_back("sequence '" + name + "' of shard " + std::to_string(shard) +
                         " is not in the list");
    }
  }
  if (!problems.empty()) throw merge_error(root, problems);
  std::sort(r.shards.begin(), r.shards.end(),
            [](const auto& a, const auto& b) { return a.index < b.index; });
  for (const auto& s : r.sequences) {
    r.frames += s.frames;
    r.objects += s.objects;
    r.points += s.points;
    r.cpu_s += s.cpu_s;
    r.wall_s += s.wall_s;
  }
  return r;
}

std::string BatchReport::to_json() const {
  json seqs = json::array();
  for (const auto& s : sequences) {
    seqs.push_back({{"name", s.name},
                    {"spec", s.spec},
                    {"source", s.source},
                    {"shard", s.shard},
                    {"frames", s.frames},
                    {"objects", s.objects},
                    {"points", s.points},
                    {"dropped", s.dropped},
                    {"wall_s", s.wall_s},
                    {"cpu_s", s.cpu_s},
                    {"compute_median_ms", s.compute_median_ms},
                    {"fps_end_to_end", s.fps_end_to_end},
                    {"digest", s.digest}});
  }
  json shs = json::array();
  for (const auto& s : shards) {
    shs.push_back({{"index", s.index},
                   {"done", s.done},
                   {"skipped", s.skipped},
                   {"threads", s.threads},
                   {"wall_s", s.wall_s}});
  }
  const json j{{"root", root.string()},
               {"shard_count", shard_count},
               {"sequences_total", sequences.size()},
               {"frames", frames},
               {"objects", objects},
               {"points", points},
               {"cpu_s", cpu_s},
               {"wall_s", wall_s},
               {"frames_per_core_second", frames_per_core_second()},
               {"shards", shs},
               {"sequences", seqs}};
  return j.dump(2) + "\n";
}

std::string BatchReport::to_markdown() const {
  std::string md = "# objrecon batch: " + root.string() + "\n\n";
  md += std::to_string(sequences.size()) + " sequences in " + std::to_string(shard_count) +
        " shard" + (shard_count == 1 ? "" : "s") +
        ", none missed or done twice: " + std::to_string(frames) + " frames, " +
        std::to_string(objects) + " objects, " + std::to_string(points) + " points; CPU " +
        fmt("%.1f", cpu_s) + " s = **" + fmt("%.2f", frames_per_core_second()) +
        " frames/s per core**.\n\n";
  md += "| shard | done | skipped | threads | worker wall (s) |\n|---:|---:|---:|---:|---:|\n";
  for (const auto& s : shards) {
    md += "| " + std::to_string(s.index) + " | " + std::to_string(s.done) + " | " +
          std::to_string(s.skipped) + " | " + std::to_string(s.threads) + " | " +
          fmt("%.1f", s.wall_s) + " |\n";
  }
  md +=
      "\n| sequence | shard | frames | objects | points | compute median (ms) | wall (s) | CPU (s) "
      "| frames/s "
      "per core |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& s : sequences) {
    md += "| " + s.name + " | " + std::to_string(s.shard) + " | " + std::to_string(s.frames) +
          " | " + std::to_string(s.objects) + " | " + std::to_string(s.points) + " | " +
          fmt("%.2f", s.compute_median_ms) + " | " + fmt("%.2f", s.wall_s) + " | " +
          fmt("%.2f", s.cpu_s) + " | " +
          fmt("%.2f", s.cpu_s > 0 ? static_cast<double>(s.frames) / s.cpu_s : 0.0) + " |\n";
  }
  return md;
}

}  // namespace objrecon::pipeline
