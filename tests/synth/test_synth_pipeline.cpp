// The synthetic ground truth is exact: ideal sensor + ground-truth masks through the whole
// pipeline and the evaluation give (almost) zero error.
#include <gtest/gtest.h>

#include <cmath>

#include "objrecon/eval/evaluate.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "objrecon/synth/generate.hpp"
#include "synth/synth_fixtures.hpp"

using namespace objrecon;
using objrecon::testing::TempDir;

namespace {

eval::EvalReport run_and_evaluate(const io::SourceOptions& so, const std::filesystem::path& out,
                                  const ReconstructParams& recon) {
  auto source = io::open_source(so);
  segment::GroundTruthParams gp;
  gp.class_names = source->class_names();
  const segment::GroundTruthSegmenter seg(gp);
  pipeline::RunOptions ro;
  ro.out_dir = out;
  ro.segmenter_name = seg.name();
  ro.recon = recon;
  const pipeline::RunSummary run = pipeline::run(*source, seg, ro);
  EXPECT_EQ(run.frames, source->size().value_or(0));
  return eval::evaluate(so, ro.out_dir, eval::EvalParams{});
}

}  // namespace

TEST(SynthPipeline, IdealSensorWithGroundTruthMasksIsExact) {
  TempDir tmp;
  synth::SynthParams p;
  p.out_dir = tmp.path() / "scene";
  p.scene.objects = 6;
  p.scene.frames = 3;
  p.scene.seed = 11;
  p.scene.motion = synth::Motion::Orbit;
  p.sensor.kind = synth::SensorKind::Ideal;
  (void)synth::generate(p);
  io::SourceOptions so;
  so.path = p.out_dir;

  // Raw depth, nothing dropped: what is left is the 0.1 mm depth-PNG quantisation.
  ReconstructParams raw;
  raw.vjtr.depth = DepthMode::Raw;
  raw.bcc.mode = BccMode::None;
  const eval::EvalReport exact = run_and_evaluate(so, tmp.path() / "raw", raw);
  EXPECT_EQ(exact.frames_evaluated, 3u);
  ASSERT_EQ(exact.objects.size(), 6u);
  for (const auto& o : exact.objects) {
    EXPECT_EQ(o.matched, o.frames) << o.name;
    EXPECT_GT(o.pairs, 0u) << o.name;
    EXPECT_LT(o.seg_rel_pct, 0.1) << o.name << ": segment-length error, %";
    EXPECT_LT(o.p2s_mean_mm, 0.1) << o.name << ": point-to-surface error, mm";
    EXPECT_LT(o.p2s_p95_mm, 0.1) << o.name;
  }

  // The default pipeline (the criterion, mean over the objects).
  const eval::EvalReport def = run_and_evaluate(so, tmp.path() / "default", ReconstructParams{});
  ASSERT_EQ(def.objects.size(), 6u);
  EXPECT_LT(def.mean.seg_rel_pct, 0.5);
  EXPECT_LT(def.mean.p2s_mean_mm, 0.5);
}
