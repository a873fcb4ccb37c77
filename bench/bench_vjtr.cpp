// VJTR and the whole per-frame reconstruction (VJTR + BCC-Drop) on a real YCB-Video frame
// (scene 0001, frame 000001, ground-truth masks), 640x480.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>

#include "objrecon/core/reconstruct.hpp"
#include "ycbv_gt_frame.hpp"

namespace {

/// Loads the frame once; nullptr when the shared data is missing.
const objrecon::bench::GtFrame* scene() {
  static const auto s = objrecon::bench::load_ycbv_gt_frame("0001");
  return s.get();
}

void BM_Vjtr(benchmark::State& st, objrecon::DepthMode mode) {
  const objrecon::bench::GtFrame* s = scene();
  if (!s) {
    st.SkipWithError("shared data missing: ../shared/data/ycbv/0001");
    return;
  }
  objrecon::VjtrParams p;
  p.depth = mode;
  std::size_t points = 0;
  for (auto _ : st) {
    for (std::size_t i = 0; i < s->instances.size(); ++i) {
      const auto r = objrecon::vjtr(s->frame, s->instances[i], static_cast<std::uint16_t>(i + 1), p);
      points += r.points.size();
    }
  }
  st.counters["points"] = benchmark::Counter(static_cast<double>(points) / static_cast<double>(st.iterations()));
}

void BM_ReconstructFrame(benchmark::State& st) {
  const objrecon::bench::GtFrame* s = scene();
  if (!s) {
    st.SkipWithError("shared data missing: ../shared/data/ycbv/0001");
    return;
  }
  objrecon::ReconstructParams p;
  p.threads = static_cast<int>(st.range(0));
  for (auto _ : st) benchmark::DoNotOptimize(objrecon::reconstruct(s->frame, s->instances, p));
}

}  // namespace

BENCHMARK_CAPTURE(BM_Vjtr, raw, objrecon::DepthMode::Raw)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Vjtr, recover, objrecon::DepthMode::Recover)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Vjtr, surface, objrecon::DepthMode::Surface)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReconstructFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
