// Dataset-scale runs: a stateless worker over a list of sequences, one shard of it at a time.
// Each sequence is reconstructed into ROOT/<name>/; its summary.json, written atomically after
// everything else, marks it complete. ROOT/shards/shard-<i>-of-<n>.json records what a worker did.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "objrecon/segment/segmenter.hpp"

namespace objrecon::pipeline {

/// One entry of a batch list.
struct Sequence {
  std::string name;          ///< Its output folder under the root; unique within a list.
  std::string spec;          ///< The list line as written.
  io::SourceOptions source;  ///< How to open it.
};

/// Shard `index` of `count` (0-based): the list positions p with p % count == index.
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  /// Throws std::invalid_argument unless count >= 1 and index < count.
  void validate() const;
};

/// The list positions (0-based, ascending) that `shard` owns in a list of `total` sequences.
[[nodiscard]] std::vector<std::size_t> shard_positions(std::size_t total, const Shard& shard);

/// 64-bit FNV-1a of the names and specs, in order: identifies a list in the shard manifests.
[[nodiscard]] std::uint64_t list_digest(const std::vector<Sequence>& list);

/// Throws std::invalid_argument naming `origin` when the list is empty, a name is empty, contains
/// '/', starts with '.', or two sequences share a name.
void check_sequence_list(const std::vector<Sequence>& list, const std::string& origin);

struct BatchOptions {
  std::filesystem::path root;  ///< ROOT: one folder per sequence, and shards/.
  Shard shard;
  /// For every sequence; out_dir is set per sequence (ROOT/<name>). segmenter_name must be the
  /// name of what the factory makes: it is part of the parameters a complete result must match.
  RunOptions run;
  /// Throws std::invalid_argument (empty root or segmenter name, bad shard or run options).
  void validate() const;
};

enum class SequenceStatus { Done, Skipped, Failed };
[[nodiscard]] std::string to_string(SequenceStatus s);  ///< "done", "skipped", "failed"

struct SequenceOutcome {
  std::string name;
  std::size_t position = 0;  ///< In the list.
  SequenceStatus status = SequenceStatus::Failed;
  std::size_t frames = 0, objects = 0, points = 0;
  double wall_s = 0;  ///< This worker's time on it (0 when skipped).
  double cpu_s = 0;   ///< Process CPU time on it, all threads (0 when skipped).
  std::string error;  ///< Failed: the message.
};

/// A sequence's result folder is complete when its summary.json parses, records this sequence's
/// spec and frame limit, the same parameters (threads aside) and an output digest.
[[nodiscard]] bool is_complete(const std::filesystem::path& dir, const Sequence& sequence,
                               const RunOptions& run);

/// 64-bit FNV-1a over the per-frame point clouds and instance images of a result folder (file
/// names and bytes, in name order): equal digests = equal results, timings aside.
[[nodiscard]] std::uint64_t result_digest(const std::filesystem::path& dir);

/// Makes the segmenter for one opened source.
using SegmenterFactory =
    std::function<std::unique_ptr<segment::InstanceSegmenter>(const io::FrameSource&)>;

/// Events for a progress display: a sequence starts (`outcome` null) or ends; frames of the
/// running one.
struct BatchProgress {
  std::function<void(std::size_t k, std::size_t of, const Sequence&, const SequenceOutcome*)>
      sequence;
  Progress frames;
};

/// Runs this shard's sequences in list order. A complete one is skipped; any other folder of that
/// name is removed and the sequence redone. One failing sequence does not stop the others: it is
/// reported as Failed (its folder stays incomplete). Ends by writing the shard manifest.
[[nodiscard]] std::vector<SequenceOutcome> run_batch(const std::vector<Sequence>& list,
                                                     const BatchOptions& options,
                                                     const SegmenterFactory& make_segmenter,
                                                     const BatchProgress& progress = {});

/// The manifest file of a shard under `root`.
[[nodiscard]] std::filesystem::path manifest_path(const std::filesystem::path& root,
                                                  const Shard& shard);

}  // namespace objrecon::pipeline
