// Multi-frame fusion (issue 9) on a real sequence: YCB-Video scene 0001, the first kFrames
// frames with ground-truth masks, reconstructed once (VJTR + BCC-Drop) before timing, so that
// only fusion is measured.
//   BM_FuserSequence/<track all>: Fuser::process over the whole sequence (ICP tracking, association,
//     TSDF integration), time per sequence (divide by the `frames` counter); arg 1 = --track all, 0 = --track static.
//   BM_IcpTrack: make_pyramid of frame 1 + align against frame 0 (every pixel, from identity).
//   BM_TsdfIntegrate: every object of every frame integrated into fresh volumes at the poses
//     of one ICP-tracked pass (--track all), time per sequence.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <vector>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/fusion/fuser.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/ground_truth.hpp"

namespace {

constexpr std::size_t kFrames = 10;

struct Sequence {
  std::vector<objrecon::Frame> frames;
  std::vector<objrecon::FrameReconstruction> recs;
  std::vector<Eigen::Isometry3d> poses;  ///< From one tracked pass (--track all).
};

const Sequence* sequence() {
  static const std::unique_ptr<Sequence> s = [] {
    const std::filesystem::path dir = std::filesystem::path(OBJRECON_DATA_DIR) / "ycbv" / "0001";
    if (!std::filesystem::exists(dir)) return std::unique_ptr<Sequence>();
    objrecon::io::SourceOptions so;
    so.path = dir;
    auto src = objrecon::io::open_source(so);
    objrecon::segment::GroundTruthSegmenter seg({src->class_names()});
    auto out = std::make_unique<Sequence>();
    objrecon::ReconstructParams rp;
    for (std::size_t i = 0; i < kFrames; ++i) {
      auto f = src->next();
      if (!f) break;
      out->recs.push_back(objrecon::reconstruct(*f, seg.segment(*f), rp));
      out->frames.push_back(std::move(*f));
    }
    objrecon::fusion::FusionParams fp;
    fp.track_static_only = false;
    objrecon::fusion::Fuser fuser(fp);
    for (std::size_t i = 0; i < out->frames.size(); ++i) out->poses.push_back(fuser.process(out->frames[i], out->recs[i]).T_world_cam);
    return out;
  }();
  return s.get();
}

#define NEED_SEQUENCE(s)                                              \
  const Sequence* s = sequence();                                     \
  if (!s) {                                                           \
    st.SkipWithError("shared data missing: ../shared/data/ycbv/0001"); \
    return;                                                           \
  }

void BM_FuserSequence(benchmark::State& st) {
  NEED_SEQUENCE(s);
  objrecon::fusion::FusionParams fp;
  fp.track_static_only = st.range(0) == 0;
  std::size_t objects = 0;
  for (auto _ : st) {
    objrecon::fusion::Fuser fuser(fp);
    for (std::size_t i = 0; i < s->frames.size(); ++i) benchmark::DoNotOptimize(fuser.process(s->frames[i], s->recs[i]));
    objects = fuser.objects().size();
  }
  st.counters["objects"] = static_cast<double>(objects);
  st.counters["frames"] = static_cast<double>(s->frames.size());
}

void BM_IcpTrack(benchmark::State& st) {
  NEED_SEQUENCE(s);
  objrecon::fusion::IcpParams ip;
  const auto ref = objrecon::fusion::make_pyramid(s->frames[0].depth, s->frames[0].intrinsics, nullptr, ip);
  double rmse = 0, t_mm = 0;
  for (auto _ : st) {
    const auto cur = objrecon::fusion::make_pyramid(s->frames[1].depth, s->frames[1].intrinsics, nullptr, ip);
    const auto r = objrecon::fusion::align(ref, cur, Eigen::Isometry3d::Identity(), ip);
    rmse = r.rmse;
    t_mm = r.T_ref_cur.translation().norm() * 1e3;
    benchmark::DoNotOptimize(r);
  }
  st.counters["rmse_mm"] = rmse * 1e3;
  st.counters["motion_mm"] = t_mm;
}

void BM_TsdfIntegrate(benchmark::State& st) {
  NEED_SEQUENCE(s);
  const objrecon::fusion::TsdfParams tp;
  std::size_t voxels = 0;
  for (auto _ : st) {
    std::vector<objrecon::fusion::TsdfVolume> vols;
    voxels = 0;
    for (std::size_t f = 0; f < s->frames.size(); ++f) {
      const auto& objs = s->recs[f].objects;
      if (vols.size() < objs.size()) vols.resize(objs.size(), objrecon::fusion::TsdfVolume(tp));
      for (std::size_t o = 0; o < objs.size(); ++o)
        if (!objs[o].points.empty()) voxels += vols[o].integrate(objs[o].points, s->frames[f].intrinsics, s->poses[f]);
    }
    benchmark::DoNotOptimize(vols);
  }
  st.counters["voxels_per_frame"] = static_cast<double>(voxels) / static_cast<double>(s->frames.size());
  st.counters["frames"] = static_cast<double>(s->frames.size());
}

}  // namespace

BENCHMARK(BM_FuserSequence)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_IcpTrack)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TsdfIntegrate)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
