// Crash-safe output folders of `objrecon run`: the run manifest (run.json), the input digest, and
// what makes a frame's outputs complete, so that a killed run can be finished by a resumed one.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "objrecon/pipeline/runner.hpp"

namespace objrecon::pipeline {

/// Digest of an input recording: FNV-1a (64 bit) over every regular file under `path`
/// (recursively, symbolic links followed, sorted by relative path), each contributing its
/// relative path, its size and its bytes. A single file is hashed alone. Reads everything once.
/// Throws io::IoError naming an unreadable file or a missing path.
[[nodiscard]] std::string input_digest(const std::filesystem::path& path);

/// The run manifest written to OUT/run.json before any frame: the source description, the input
/// digest (RunOptions::input_digest), the frame limit, the export format and parameters_json.
/// No timings: a resumed run writes the same bytes.
[[nodiscard]] std::string run_manifest_json(const RunOptions& options,
                                            const std::string& source_description);

/// Throws std::invalid_argument naming OUT/run.json and the first differing field when the
/// manifest `on_disk` (run.json's text) is not `expected`, or does not parse.
void check_manifest(const std::filesystem::path& run_json, const std::string& on_disk,
                    const std::string& expected);

/// Removes the temporary files an interrupted atomic write leaves behind (".NAME.tmp.XXXXXX")
/// directly inside `dir`; returns how many. A missing folder has none.
std::size_t remove_temp_files(const std::filesystem::path& dir);

/// True when `dir` is missing or holds nothing (after remove_temp_files).
[[nodiscard]] bool folder_empty(const std::filesystem::path& dir);

/// What a finished frame contributes to summary.json, read back from its outputs.
struct FrameRecord {
  StageTimes t;
  std::size_t points = 0, dropped = 0, objects = 0;
};

/// The record of frame `id` when its outputs in `out_dir` are complete: FID.json parses (it is
/// written last, after FID.ply, FID-instances.png and the exported objects) and every other
/// file of the frame exists. std::nullopt otherwise (the frame is to be redone).
[[nodiscard]] std::optional<FrameRecord> completed_frame(const std::filesystem::path& out_dir,
                                                         const std::string& id,
                                                         ExportFormat export_format);

}  // namespace objrecon::pipeline
