// Learned VJTR per frame on the held-out YCB-Video scene 0002 (frame 000001, its six objects,
// ground-truth masks, 640x480): the estimator alone (crops + one batched forward pass) and the
// whole reconstruction (estimator + fusion + BCC-Drop), beside geometric VJTR. The model is the
// shipped one, or $OBJRECON_VJTR_MODEL (scripts/measure-vjtr times every ablation model so).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/vjtr_dnn/learned_depth.hpp"
#include "ycbv_gt_frame.hpp"

namespace {

/// Loads the frame once; nullptr when the shared data is missing.
const objrecon::bench::GtFrame* scene() {
  static const auto s = objrecon::bench::load_ycbv_gt_frame("0002");
  return s.get();
}

std::filesystem::path model_path() {
  const char* env = std::getenv("OBJRECON_VJTR_MODEL");
  return env != nullptr && *env
             ? std::filesystem::path(env)
             : std::filesystem::path(OBJRECON_SOURCE_DIR) / "models" / "vjtr-ycbv-r18.vjtr";
}

std::shared_ptr<const objrecon::vjtr_dnn::LearnedDepth> estimator(int threads) {
  objrecon::vjtr_dnn::LearnedDepthParams p;
  p.model = model_path();
  p.threads = threads;
  return std::make_shared<objrecon::vjtr_dnn::LearnedDepth>(p);
}

void BM_LearnedEstimate(benchmark::State& st) {
  const objrecon::bench::GtFrame* s = scene();
  if (!s || !std::filesystem::exists(model_path())) {
    st.SkipWithError("shared data ../shared/data/ycbv/0002 or the model is missing");
    return;
  }
  const auto est = estimator(static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(est->estimate(s->frame, s->instances));
  st.counters["objects"] = static_cast<double>(s->instances.size());
}

void BM_ReconstructFrame(benchmark::State& st, objrecon::DepthMode mode) {
  const objrecon::bench::GtFrame* s = scene();
  if (!s || !std::filesystem::exists(model_path())) {
    st.SkipWithError("shared data ../shared/data/ycbv/0002 or the model is missing");
    return;
  }
  objrecon::ReconstructParams p;
  p.vjtr.depth = mode;
  p.threads = static_cast<int>(st.range(0));
  if (mode == objrecon::DepthMode::Learned) p.estimator = estimator(p.threads);
  std::size_t points = 0;
  for (auto _ : st) points += objrecon::reconstruct(s->frame, s->instances, p).objects.size();
  benchmark::DoNotOptimize(points);
}

}  // namespace

BENCHMARK(BM_LearnedEstimate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ReconstructFrame, learned, objrecon::DepthMode::Learned)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ReconstructFrame, surface, objrecon::DepthMode::Surface)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_MAIN();
