// Merging the shards of a batch (see batch.hpp) into one report.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace objrecon::pipeline {

/// One sequence as its summary.json records it.
struct MergedSequence {
  std::string name, spec, digest, source;
  std::size_t shard = 0;  ///< The shard whose manifest lists it.
  std::size_t frames = 0, objects = 0, points = 0, dropped = 0;
  double wall_s = 0;  ///< Pipeline wall time (first read to last write), s.
  double cpu_s = 0;   ///< Process CPU time of the run that wrote it, all threads, s.
  double compute_median_ms = 0;
  double fps_end_to_end = 0;
};

/// What one worker reported in its manifest.
struct MergedShard {
  std::size_t index = 0;
  std::size_t done = 0, skipped = 0;
  int threads = 0;
  double wall_s = 0;  ///< The worker's whole run, s.
};

struct BatchReport {
  std::filesystem::path root;
  std::size_t shard_count = 0;
  std::vector<MergedSequence> sequences;  ///< In list order.
  std::vector<MergedShard> shards;        ///< By index.
  std::size_t frames = 0, objects = 0, points = 0;
  double cpu_s = 0;   ///< Sum over the sequences.
  double wall_s = 0;  ///< Sum of the pipeline wall times.

  /// frames / cpu_s: frames per second per core.
  [[nodiscard]] double frames_per_core_second() const;
  [[nodiscard]] std::string to_json() const;
  [[nodiscard]] std::string to_markdown() const;
};

/// Reads ROOT/shards/shard-*-of-N.json and every listed ROOT/<name>/summary.json. Throws
/// std::runtime_error naming ROOT and every problem: no manifests, manifests of different shard
/// counts or lists, a shard missing, a sequence listed by two shards (done twice) or by none
/// (missed), a failed or incomplete sequence.
[[nodiscard]] BatchReport merge_batch(const std::filesystem::path& root);

}  // namespace objrecon::pipeline
