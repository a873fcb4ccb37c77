// Instance segmenters on a real YCB-Video frame (scene 0001, frame 000001, 640x480): the whole
// geometric segmenter (1 and 2 threads), its organised-cloud and support-plane stages, and the
// ground-truth segmenter for reference.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment/ground_truth.hpp"

namespace {

struct Data {
  objrecon::Frame frame;
  std::vector<std::string> class_names;
};

/// Loads the frame once; nullptr when the shared data is missing.
const Data* data() {
  static const std::unique_ptr<Data> d = [] {
    const std::filesystem::path dir = std::filesystem::path(OBJRECON_DATA_DIR) / "ycbv" / "0001";
    if (!std::filesystem::exists(dir)) return std::unique_ptr<Data>();
    objrecon::io::SourceOptions so;
    so.path = dir;
    auto src = objrecon::io::open_source(so);
    auto out = std::make_unique<Data>();
    out->frame = *src->next();
    out->class_names = src->class_names();
    return out;
  }();
  return d.get();
}

#define OBJRECON_NEED_DATA(st)                                              \
  const Data* d = data();                                                   \
  if (!d) {                                                                 \
    (st).SkipWithError("shared data missing: ../shared/data/ycbv/0001");   \
    return;                                                                 \
  }

void BM_GeometricSegmenter(benchmark::State& st) {
  OBJRECON_NEED_DATA(st);
  objrecon::segment::GeometricParams p;
  p.threads = static_cast<int>(st.range(0));
  const objrecon::segment::GeometricSegmenter seg(p);
  std::size_t n = 0;
  for (auto _ : st) {
    auto inst = seg.segment(d->frame);
    n += inst.size();
    benchmark::DoNotOptimize(inst);
  }
  st.counters["instances"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_GeometricSegmenter)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same with a workspace and result vector reused from frame to frame (as `objrecon run` does).
void BM_GeometricSegmenterReuse(benchmark::State& st) {
  OBJRECON_NEED_DATA(st);
  objrecon::segment::GeometricParams p;
  p.threads = static_cast<int>(st.range(0));
  const objrecon::segment::GeometricSegmenter seg(p);
  const auto ws = seg.make_workspace();
  std::vector<objrecon::Instance> inst;
  std::size_t n = 0;
  for (auto _ : st) {
    seg.segment_into(d->frame, ws.get(), inst);
    n += inst.size();
    benchmark::DoNotOptimize(inst);
  }
  st.counters["instances"] = benchmark::Counter(static_cast<double>(n), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_GeometricSegmenterReuse)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_OrganizedCloud(benchmark::State& st) {
  OBJRECON_NEED_DATA(st);
  const objrecon::segment::CloudParams p;
  for (auto _ : st) {
    auto c = objrecon::segment::make_organized_cloud(d->frame, p);
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_OrganizedCloud)->Unit(benchmark::kMillisecond);

void BM_SupportPlane(benchmark::State& st) {
  OBJRECON_NEED_DATA(st);
  const auto cloud = objrecon::segment::make_organized_cloud(d->frame, objrecon::segment::CloudParams{});
  const objrecon::segment::PlaneParams p;
  for (auto _ : st) {
    auto fit = objrecon::segment::fit_support_plane(cloud, p);
    benchmark::DoNotOptimize(fit);
  }
}
BENCHMARK(BM_SupportPlane)->Unit(benchmark::kMillisecond);

void BM_GroundTruthSegmenter(benchmark::State& st) {
  OBJRECON_NEED_DATA(st);
  objrecon::segment::GroundTruthParams p;
  p.class_names = d->class_names;
  const objrecon::segment::GroundTruthSegmenter seg(p);
  for (auto _ : st) {
    auto inst = seg.segment(d->frame);
    benchmark::DoNotOptimize(inst);
  }
}
BENCHMARK(BM_GroundTruthSegmenter)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
