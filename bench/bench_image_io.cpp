// Cost of reading one YCB-Video frame (scene 0001, 640x480) by part: the colour PNG (8-bit RGB),
// the depth PNG (16-bit grey), the label PNG (8-bit grey), meta.mat, the whole frame through the
// source, and writing a 16-bit instance PNG as `objrecon run` does. CPU time is the figure to
// compare (the machine is shared); quote medians of --benchmark_repetitions.
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/ycbv_meta.hpp"

namespace {

namespace fs = std::filesystem;
using namespace objrecon;

const fs::path kScene = fs::path(OBJRECON_DATA_DIR) / "ycbv" / "0001";

bool have_data(benchmark::State& state) {
  if (fs::exists(kScene / "000001-color.png")) return true;
  state.SkipWithError(("no YCB-Video scene at " + kScene.string()).c_str());
  return false;
}

void BM_ReadColor(benchmark::State& state) {
  if (!have_data(state)) return;
  for (auto _ : state) benchmark::DoNotOptimize(io::read_color(kScene / "000001-color.png"));
}
BENCHMARK(BM_ReadColor)->Unit(benchmark::kMillisecond);

void BM_ReadDepth(benchmark::State& state) {
  if (!have_data(state)) return;
  for (auto _ : state)
    benchmark::DoNotOptimize(io::read_depth(kScene / "000001-depth.png", 10000.0));
}
BENCHMARK(BM_ReadDepth)->Unit(benchmark::kMillisecond);

void BM_ReadLabel(benchmark::State& state) {
  if (!have_data(state)) return;
  for (auto _ : state) benchmark::DoNotOptimize(io::read_label_png(kScene / "000001-label.png"));
}
BENCHMARK(BM_ReadLabel)->Unit(benchmark::kMillisecond);

void BM_ReadMeta(benchmark::State& state) {
  if (!have_data(state)) return;
  for (auto _ : state) benchmark::DoNotOptimize(io::read_ycbv_meta(kScene / "000001-meta.mat"));
}
BENCHMARK(BM_ReadMeta)->Unit(benchmark::kMillisecond);

/// One frame through the YCB-Video source (colour, depth, label, meta.mat and the checks).
void BM_ReadFrame(benchmark::State& state) {
  if (!have_data(state)) return;
  io::SourceOptions o;
  o.path = kScene;
  auto src = io::open_source(o);
  for (auto _ : state) {
    auto f = src->next();
    if (!f) {
      state.PauseTiming();
      src = io::open_source(o);
      f = src->next();
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(f);
  }
}
BENCHMARK(BM_ReadFrame)->Unit(benchmark::kMillisecond);

/// The instance PNG of a frame (its ground-truth labels stand in for instance ids).
void BM_WriteLabelPng16(benchmark::State& state) {
  if (!have_data(state)) return;
  const LabelImage labels = io::read_label_png(kScene / "000001-label.png");
  const fs::path out = fs::temp_directory_path() /
                       ("objrecon-bench-image-io-" + std::to_string(::getpid()) + ".png");
  for (auto _ : state) io::write_label_png16(out, labels);
  state.counters["bytes"] = static_cast<double>(fs::file_size(out));
  fs::remove(out);
}
BENCHMARK(BM_WriteLabelPng16)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  // As apps/main.cpp sets them, so that large buffers are reused and not faulted in afresh.
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
