// Synthetic frame generation: the target is one 640x480 frame in <= 20 ms.
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "objrecon/synth/frame.hpp"
#include "objrecon/synth/generate.hpp"
#include "objrecon/synth/scene.hpp"
#include "objrecon/synth/ycbv_writer.hpp"

namespace {

using namespace objrecon::synth;

const Scene& default_scene() {
  static const Scene scene = [] {
    SceneParams p;
    p.frames = 8;
    p.motion = Motion::Orbit;
    return build_scene(p);
  }();
  return scene;
}

/// One frame in memory: colour, labels, exact depth and the sensor's depth.
void BM_RenderFrame(benchmark::State& state) {
  SensorParams sensor;
  sensor.kind = static_cast<SensorKind>(state.range(0));
  const Scene& scene = default_scene();
  std::size_t i = 0;
  for (auto _ : state) {
    SynthFrame f = render_frame(scene, i++ % scene.T_cam_world.size(), sensor, 7);
    benchmark::DoNotOptimize(f.depth.data.data());
  }
  state.SetLabel(to_string(sensor.kind));
}
BENCHMARK(BM_RenderFrame)
    ->Arg(static_cast<int>(SensorKind::Ideal))
    ->Arg(static_cast<int>(SensorKind::Xtion))
    ->Arg(static_cast<int>(SensorKind::Kinect2))
    ->Unit(benchmark::kMillisecond);

/// Writing one frame: four PNGs and the meta.mat.
void BM_WriteFrame(benchmark::State& state) {
  SensorParams sensor;
  const SynthFrame f = render_frame(default_scene(), 0, sensor, 7);
  const auto dir = std::filesystem::temp_directory_path() / ("objrecon_bench_synth_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (auto _ : state) write_frame(dir, "000000", f);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_WriteFrame)->Unit(benchmark::kMillisecond);

void BM_BuildScene(benchmark::State& state) {
  SceneParams p;
  p.objects = static_cast<int>(state.range(0));
  for (auto _ : state) {
    ++p.seed;
    Scene s = build_scene(p);
    benchmark::DoNotOptimize(s.objects.data());
  }
}
BENCHMARK(BM_BuildScene)->Arg(6)->Arg(20)->Unit(benchmark::kMillisecond);

/// The textured YCB models of ../shared/data, loaded once; empty if missing.
const std::vector<TexturedModel>& textured_models() {
  static const std::vector<TexturedModel> models = [] {
    const std::filesystem::path dir = std::filesystem::path(OBJRECON_DATA_DIR) / "ycbv/models-textured";
    return std::filesystem::exists(dir) ? load_textured_models(dir, 1) : std::vector<TexturedModel>{};
  }();
  return models;
}

/// Loading all textured models: OBJ (UVs), texture PNG, centre of mass, resting poses.
void BM_LoadTexturedModels(benchmark::State& state) {
  const std::filesystem::path dir = std::filesystem::path(OBJRECON_DATA_DIR) / "ycbv/models-textured";
  if (!std::filesystem::exists(dir)) return state.SkipWithError("../shared/data/ycbv/models-textured missing");
  for (auto _ : state) {
    auto m = load_textured_models(dir, static_cast<int>(state.range(0)));
    benchmark::DoNotOptimize(m.data());
  }
}
BENCHMARK(BM_LoadTexturedModels)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

/// One ycb-train frame in memory: a new layout, render, Blinn-Phong textured shading, labels, sensor.
void BM_TrainFrame(benchmark::State& state) {
  if (textured_models().empty()) return state.SkipWithError("../shared/data/ycbv/models-textured missing");
  // The allocator settings of apps/main.cpp: the per-frame image buffers stay in the heap
  // instead of being faulted in again every frame (registered last: no other benchmark sees it).
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  SynthParams p;
  p.layout = Layout::YcbTrain;
  p.train.models_dir = "unused";
  p.train.frames = 1 << 20;
  p.sensor.kind = static_cast<SensorKind>(state.range(0));
  std::size_t i = 0;
  for (auto _ : state) {
    SynthFrame f = render_train_frame(textured_models(), p, i++);
    benchmark::DoNotOptimize(f.color.data.data());
  }
  state.SetLabel(to_string(p.sensor.kind));
}
BENCHMARK(BM_TrainFrame)
    ->Arg(static_cast<int>(SensorKind::Ideal))
    ->Arg(static_cast<int>(SensorKind::Xtion))
    ->Arg(static_cast<int>(SensorKind::Kinect2))
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
