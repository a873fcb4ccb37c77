// Learned VJTR per frame on the held-out YCB-Video scene 0002 (frame 000001, its six objects,
// ground-truth masks, 640x480): the estimator alone (crops + one batched forward pass) and the
// whole reconstruction (estimator + fusion + BCC-Drop), beside geometric VJTR and the hybrid.
// The estimator's parts are timed alone too: the crops, and the forward pass of their batch.
// The model is the shipped one, or $OBJRECON_VJTR_MODEL (scripts/measure-vjtr times every
// ablation model so).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/vjtr_dnn/crop.hpp"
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

objrecon::BBox box_of(const objrecon::Instance& inst) {
  return inst.box.empty() ? objrecon::mask_bbox(inst.mask) : inst.box;
}

/// The estimator's first part: the crops of the frame's objects.
void BM_LearnedCrops(benchmark::State& st) {
  const objrecon::bench::GtFrame* s = scene();
  if (!s || !std::filesystem::exists(model_path())) {
    st.SkipWithError("shared data ../shared/data/ycbv/0002 or the model is missing");
    return;
  }
  const objrecon::vjtr_dnn::CropParams cp = estimator(1)->crop_params();
  for (auto _ : st)
    for (const auto& inst : s->instances)
      benchmark::DoNotOptimize(objrecon::vjtr_dnn::build_crop(s->frame, inst.mask, box_of(inst), cp));
}

/// The estimator's second part: one batched forward pass of the frame's crops.
void BM_LearnedForward(benchmark::State& st) {
  const objrecon::bench::GtFrame* s = scene();
  if (!s || !std::filesystem::exists(model_path())) {
    st.SkipWithError("shared data ../shared/data/ycbv/0002 or the model is missing");
    return;
  }
  const auto est = estimator(static_cast<int>(st.range(0)));
  const objrecon::vjtr_dnn::CropParams cp = est->crop_params();
  const auto& chans = est->meta().channels;
  const std::size_t nn = static_cast<std::size_t>(cp.size) * cp.size;
  std::vector<float> input;
  int batch = 0;
  for (const auto& inst : s->instances) {
    const auto c = objrecon::vjtr_dnn::build_crop(s->frame, inst.mask, box_of(inst), cp);
    if (c.empty()) continue;
    for (int k : chans) input.insert(input.end(), c.x.begin() + k * nn, c.x.begin() + (k + 1) * nn);
    ++batch;
  }
  for (auto _ : st) benchmark::DoNotOptimize(est->forward(input, batch));
}

void BM_ReconstructFrame(benchmark::State& st, objrecon::DepthMode mode,
                         objrecon::HybridPrimary primary = objrecon::HybridPrimary::Learned) {
  const objrecon::bench::GtFrame* s = scene();
  if (!s || !std::filesystem::exists(model_path())) {
    st.SkipWithError("shared data ../shared/data/ycbv/0002 or the model is missing");
    return;
  }
  objrecon::ReconstructParams p;
  p.vjtr.depth = mode;
  p.vjtr.hybrid_primary = primary;
  p.threads = static_cast<int>(st.range(0));
  if (objrecon::uses_estimate(mode)) p.estimator = estimator(p.threads);
  std::size_t points = 0;
  for (auto _ : st) points += objrecon::reconstruct(s->frame, s->instances, p).objects.size();
  benchmark::DoNotOptimize(points);
}

}  // namespace

BENCHMARK(BM_LearnedEstimate)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LearnedCrops)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_LearnedForward)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_ReconstructFrame, learned, objrecon::DepthMode::Learned)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ReconstructFrame, hybrid, objrecon::DepthMode::Hybrid)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_ReconstructFrame, hybrid_surface_first, objrecon::DepthMode::Hybrid,
                  objrecon::HybridPrimary::Surface)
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
