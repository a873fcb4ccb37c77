// BCC-Drop: the O(m log m) form against the O(m^2) definitions (Eq. 10-11, Algorithm 1).
#include <benchmark/benchmark.h>

#include <random>

#include "objrecon/core/bcc_drop.hpp"

namespace {

using objrecon::BccDropParams;
using objrecon::BccMode;

/// An object-like cloud: a 10 x 15 x 5 cm box surface sample with 2 % far outliers.
std::vector<Eigen::Vector3f> cloud(std::size_t m) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  std::vector<Eigen::Vector3f> pts(m);
  for (std::size_t i = 0; i < m; ++i) {
    pts[i] = Eigen::Vector3f(0.10f * u(rng), 0.15f * u(rng), 0.9f + 0.05f * u(rng));
    if (i % 50 == 0) pts[i].z() += 0.3f;
  }
  return pts;
}

void BM_BccDrop(benchmark::State& st, BccMode mode) {
  const auto pts = cloud(static_cast<std::size_t>(st.range(0)));
  BccDropParams p;
  p.mode = mode;
  for (auto _ : st) benchmark::DoNotOptimize(objrecon::bcc_drop(pts, p));
  st.SetComplexityN(st.range(0));
}

void BM_DensityPeaksFast(benchmark::State& st) {
  const auto n = objrecon::centroid_distances(cloud(static_cast<std::size_t>(st.range(0))));
  for (auto _ : st) {
    const float dc = objrecon::cutoff_distance(n, 0.02);
    benchmark::DoNotOptimize(objrecon::density_peaks(n, dc));
  }
  st.SetComplexityN(st.range(0));
}

void BM_DensityPeaksNaive(benchmark::State& st) {
  const auto n = objrecon::centroid_distances(cloud(static_cast<std::size_t>(st.range(0))));
  for (auto _ : st) {
    const float dc = objrecon::cutoff_distance_naive(n, 0.02);
    benchmark::DoNotOptimize(objrecon::density_peaks_naive(n, dc));
  }
  st.SetComplexityN(st.range(0));
}

}  // namespace

// 2680 points: the paper's brown box (Table 4, w = 2680).
BENCHMARK_CAPTURE(BM_BccDrop, paper, BccMode::Paper)->Arg(2680)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_BccDrop, cluster, BccMode::Cluster)->Arg(2680)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DensityPeaksFast)->RangeMultiplier(4)->Range(256, 1 << 20)->Complexity()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_DensityPeaksNaive)->RangeMultiplier(4)->Range(256, 1 << 14)->Complexity()->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
