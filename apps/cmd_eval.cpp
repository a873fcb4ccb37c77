#include "cmd_eval.hpp"

#include <cstdio>
#include <exception>
#include <filesystem>

#include "objrecon/eval/evaluate.hpp"
#include "objrecon/io/atomic_file.hpp"
#include "progress.hpp"

namespace objrecon::app {

int run_eval_command(const EvalCliOptions& options) {
  ProgressBar bar("frames evaluated");
  try {
    io::SourceOptions src;
    src.path = options.input;
    src.format = io::parse_format(options.format);
    eval::EvalParams params;
    params.pairs = options.pairs;
    params.seed = options.seed;
    params.threads = options.threads;
    const eval::EvalReport report = eval::evaluate(src, options.recon, params, [&](std::size_t done, std::size_t total) {
      bar.update(done, total);
    });
    bar.finish();
    const std::filesystem::path out = std::filesystem::path(options.out.empty() ? options.recon : options.out);
    std::filesystem::create_directories(out);
    const std::string md = report.to_markdown();
    io::write_text_atomic(out / "eval.md", md);
    io::write_text_atomic(out / "eval.json", report.to_json());
    std::fputs(md.c_str(), stdout);
    std::fprintf(stderr, "wrote %s and %s\n", (out / "eval.md").string().c_str(), (out / "eval.json").string().c_str());
    return 0;
  } catch (const std::exception& e) {
    bar.finish();
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace objrecon::app
