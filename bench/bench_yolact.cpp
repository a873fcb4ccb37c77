// YOLACT++ through OpenCV DNN on a 640x480 YCB-Video frame (scene 0001, frame 000001): the whole
// segment(), and its preprocess / network / post-processing parts, for the shipped light model and
// for R-101 at 550; and the deformable-convolution kernel alone.
//
// Models: $OBJRECON_YOLACT_MODEL (default: the shipped models/yolact-ycbv-r18l.yolact) and
// $OBJRECON_YOLACT_R101 (a ResNet-101 550 model with random weights: bench/bench_yolact_torch.py
// export), and the parity fixture ($OBJRECON_PARITY_DIR, default the build's; made by ctest). A missing
// model skips its benchmarks with the reason. Arg = OpenCV threads. CPU = the whole process (all
// threads): on a shared machine, CPU time per iteration estimates the unloaded 1-thread time.
#include <benchmark/benchmark.h>
#include <malloc.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <random>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment_dnn/deform_conv.hpp"
#include "objrecon/segment_dnn/dnn_layers.hpp"
#include "objrecon/segment_dnn/yolact.hpp"

namespace sd = objrecon::segment_dnn;

namespace {

/// The frame, loaded once; a synthetic 640x480 gradient when the shared data is missing.
const objrecon::Frame& frame() {
  static const objrecon::Frame f = [] {
    const std::filesystem::path dir = std::filesystem::path(OBJRECON_DATA_DIR) / "ycbv" / "0001";
    if (std::filesystem::exists(dir)) {
      objrecon::io::SourceOptions so;
      so.path = dir;
      return *objrecon::io::open_source(so)->next();
    }
    objrecon::Frame g;
    g.color = objrecon::ColorImage(640, 480);
    for (int v = 0; v < 480; ++v)
      for (int u = 0; u < 640; ++u)
        g.color.at(u, v) = {static_cast<std::uint8_t>(u / 3), static_cast<std::uint8_t>(v / 2), static_cast<std::uint8_t>((u + v) / 5)};
    return g;
  }();
  return f;
}

std::filesystem::path model_path(const char* env, const std::filesystem::path& fallback) {
  if (const char* p = std::getenv(env)) return p;
  return fallback;
}

/// One segmenter per (model, threads), made on first use; nullptr (and the reason) when it cannot be made.
const sd::YolactSegmenter* segmenter(const std::filesystem::path& model, int threads, std::string& why) {
  static std::map<std::pair<std::string, int>, std::unique_ptr<sd::YolactSegmenter>> cache;
  static std::map<std::pair<std::string, int>, std::string> errors;
  const auto key = std::make_pair(model.string(), threads);
  if (const auto it = cache.find(key); it != cache.end()) return it->second.get();
  if (const auto it = errors.find(key); it != errors.end()) {
    why = it->second;
    return nullptr;
  }
  try {
    sd::YolactParams p;
    p.model = model;
    p.threads = threads;
    p.score_threshold = 0.3f;
    return (cache[key] = std::make_unique<sd::YolactSegmenter>(p)).get();
  } catch (const std::exception& e) {
    why = errors[key] = e.what();
    return nullptr;
  }
}

std::filesystem::path light() {
  return model_path("OBJRECON_YOLACT_MODEL", std::filesystem::path(OBJRECON_SOURCE_DIR) / "models" / "yolact-ycbv-r18l.yolact");
}
std::filesystem::path r101() { return model_path("OBJRECON_YOLACT_R101", "yolact-r101-550-random.yolact"); }

#define OBJRECON_NEED_MODEL(st, path)         \
  std::string why_;                           \
  const auto* seg = segmenter(path, static_cast<int>((st).range(0)), why_); \
  if (!seg) {                                 \
    (st).SkipWithError(why_.c_str());         \
    return;                                   \
  }

void segment(benchmark::State& st, const std::filesystem::path& model) {
  OBJRECON_NEED_MODEL(st, model);
  std::size_t n = 0;
  for (auto _ : st) {
    auto inst = seg->segment(frame());
    n = inst.size();
    benchmark::DoNotOptimize(inst);
  }
  st.counters["instances"] = static_cast<double>(n);
}

void preprocess(benchmark::State& st, const std::filesystem::path& model) {
  OBJRECON_NEED_MODEL(st, model);
  for (auto _ : st) benchmark::DoNotOptimize(seg->preprocess(frame().color));
}

void network(benchmark::State& st, const std::filesystem::path& model) {
  OBJRECON_NEED_MODEL(st, model);
  const auto input = seg->preprocess(frame().color);
  for (auto _ : st) benchmark::DoNotOptimize(seg->forward(input));  // includes copying the outputs out
}

void postprocess(benchmark::State& st, const std::filesystem::path& model) {
  OBJRECON_NEED_MODEL(st, model);
  const auto raw = seg->forward(seg->preprocess(frame().color));
  std::size_t n = 0;
  for (auto _ : st) {
    auto d = seg->postprocess(raw, frame().color.width, frame().color.height, seg->params().score_threshold);
    n = d.size();
    benchmark::DoNotOptimize(d);
  }
  st.counters["detections"] = static_cast<double>(n);
}

void BM_YolactLight_Segment(benchmark::State& st) { segment(st, light()); }
void BM_YolactLight_Preprocess(benchmark::State& st) { preprocess(st, light()); }
void BM_YolactLight_Network(benchmark::State& st) { network(st, light()); }
void BM_YolactLight_Postprocess(benchmark::State& st) { postprocess(st, light()); }
void BM_YolactR101_Segment(benchmark::State& st) { segment(st, r101()); }
void BM_YolactR101_Network(benchmark::State& st) { network(st, r101()); }
void BM_YolactR101_Postprocess(benchmark::State& st) { postprocess(st, r101()); }

/// Worst-case post-processing: the parity fixture's PyTorch outputs (100 detections after Fast NMS,
/// 12276 priors) up-sampled to 640x480; Arg = min mask score x 100 (0: all 100 masks up-sampled,
/// 30: the default score threshold, 101: none: decode + Fast NMS + mask assembly only).
void BM_YolactPostprocess_100Detections(benchmark::State& st) {
  const std::filesystem::path dir = model_path("OBJRECON_PARITY_DIR", OBJRECON_PARITY_DIR);
  OBJRECON_NEED_MODEL(st, dir / "model.yolact");
  const auto& m = seg->metadata();
  auto read = [&](const char* name, std::size_t n) {
    std::vector<float> v(n);
    std::ifstream f(dir / name, std::ios::binary);
    f.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(float)));
    return v;
  };
  sd::RawOutputs raw;
  const std::size_t N = m.num_priors, C = static_cast<std::size_t>(m.num_classes), K = static_cast<std::size_t>(m.mask_dim);
  raw.loc = read("raw_loc.f32", N * 4);
  raw.conf = read("raw_conf.f32", N * C);
  raw.mask = read("raw_mask.f32", N * K);
  raw.proto = read("raw_proto.f32", static_cast<std::size_t>(m.proto_height) * m.proto_width * K);
  std::size_t n = 0;
  for (auto _ : st) {
    auto d = seg->postprocess(raw, 640, 480, static_cast<float>(st.range(0)) / 100.0f);
    n = d.size();
    benchmark::DoNotOptimize(d);
  }
  st.counters["detections"] = static_cast<double>(n);
}

/// One DCN layer: Arg(0) channels in = out, Arg(1) square input size, stride 1, padding 1.
void BM_DeformConv(benchmark::State& st) {
  sd::DeformConvShape s;
  s.in_channels = s.out_channels = static_cast<int>(st.range(0));
  s.height = s.width = static_cast<int>(st.range(1));
  s.padding = 1;
  std::mt19937 rng(1);
  std::normal_distribution<float> n(0.0f, 1.0f);
  const auto L = static_cast<std::size_t>(s.out_height() * s.out_width());
  std::vector<float> x(static_cast<std::size_t>(s.in_channels) * s.height * s.width), om(27 * L),
      w(static_cast<std::size_t>(s.out_channels) * s.in_channels * 9), b(static_cast<std::size_t>(s.out_channels)),
      y(static_cast<std::size_t>(s.out_channels) * L);
  for (auto* v : {&x, &om, &w, &b})
    for (auto& e : *v) e = n(rng);
  for (auto _ : st) {
    sd::deform_conv2d(s, x.data(), om.data(), w.data(), b.data(), y.data());
    benchmark::DoNotOptimize(y.data());
  }
  st.counters["GFLOP/s"] = benchmark::Counter(2.0 * static_cast<double>(w.size()) * static_cast<double>(L) * 1e-9,
                                              benchmark::Counter::kIsIterationInvariantRate);
}

}  // namespace

BENCHMARK(BM_YolactLight_Segment)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_YolactLight_Preprocess)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_YolactLight_Network)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_YolactLight_Postprocess)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_YolactPostprocess_100Detections)->Arg(0)->Arg(30)->Arg(101)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_YolactR101_Segment)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_YolactR101_Network)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
BENCHMARK(BM_YolactR101_Postprocess)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();
// Light model DCN (C3: 64 channels at 40x40 for a 320 input) and R-101 C3 (128 at 69x69).
BENCHMARK(BM_DeformConv)->Args({64, 40})->Args({128, 69})->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

// As apps/main.cpp: keep freed heap memory instead of returning it to the kernel, so the
// full-resolution masks of each frame do not page-fault again (on this VM a fresh 307 KB mask
// costs ~1 ms in page faults, 10x its computation).
int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
