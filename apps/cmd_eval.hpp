// `objrecon eval`: metrics of a reconstruction folder against a scene's posed meshes.
#pragma once

#include <cstdint>
#include <string>

namespace objrecon::app {

struct EvalCliOptions {
  std::string input;          ///< Scene with ground truth (YCB-Video layout: label.png, poses, models).
  std::string recon;          ///< Output folder of `objrecon run`.
  std::string out;            ///< Folder for eval.md / eval.json; empty = the recon folder.
  std::string format = "auto";  ///< Source format of `input` (auto|ycbv|tum|folder).
  int pairs = 24;             ///< J of Eq. (15), >= 12.
  std::uint64_t seed = 1;     ///< Seed for picking the segment pairs.
  int threads = 1;            ///< Threads for the point-to-surface queries.
};

/// Evaluates, prints the Table-4 style Markdown to stdout, writes eval.md and eval.json, shows
/// progress on stderr. Returns the exit code: 0, or 1 after printing "error: <message>".
int run_eval_command(const EvalCliOptions& options);

}  // namespace objrecon::app
