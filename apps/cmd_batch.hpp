// `objrecon batch`: one shard of a list of sequences, as a stateless worker (pipeline/batch.hpp).
#pragma once

#include <string>

#include "cmd_run.hpp"

namespace objrecon::app {

struct BatchCliOptions {
  std::string list;           ///< One sequence per line: PATH [--format F] [--depth-scale S]
                              ///< [--tum-intrinsics T] [--name N].
  std::string shard = "0/1";  ///< "i/N", 0-based.
  std::string out;            ///< ROOT.
  RunCliOptions run;          ///< Pipeline options for every sequence (input and out unused).
};

/// Runs the shard; progress and one line per sequence on stderr. Returns 0 when every sequence
/// of the shard is complete, 1 after "error: ..." (bad list or shard, or failed sequences).
int run_batch_command(const BatchCliOptions& options);

}  // namespace objrecon::app
