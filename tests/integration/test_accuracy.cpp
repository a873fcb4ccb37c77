// End to end on real YCB-Video frames (../shared/data/ycbv): the pipeline with ground-truth
// masks, evaluated against the posed meshes. Guards the measured accuracy of the default
// pipeline against the raw-depth baseline.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "objrecon/eval/evaluate.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "objrecon/segment/geometric.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "test_data.hpp"

namespace objrecon {
namespace {

namespace fs = std::filesystem;

eval::EvalReport run_and_eval(const std::string& scene, const ReconstructParams& recon, const std::string& tag,
                              bool geometric = false) {
  io::SourceOptions so;
  so.path = testing::data_dir() / "ycbv" / scene;
  auto src = io::open_source(so);
  std::unique_ptr<segment::InstanceSegmenter> seg_ptr;
  if (geometric) {
    seg_ptr = std::make_unique<segment::GeometricSegmenter>(segment::GeometricParams{});
  } else {
    seg_ptr = std::make_unique<segment::GroundTruthSegmenter>(segment::GroundTruthParams{src->class_names()});
  }
  const segment::InstanceSegmenter& seg = *seg_ptr;
  pipeline::RunOptions o;
  o.out_dir = fs::temp_directory_path() / ("objrecon_it_" + scene + "_" + tag);
  fs::remove_all(o.out_dir);
  o.recon = recon;
  o.segmenter_name = seg.name();
  const auto sum = pipeline::run(*src, seg, o);
  EXPECT_EQ(sum.frames, 20u);
  return eval::evaluate(so, o.out_dir, eval::EvalParams{});
}

struct Expect {
  const char* scene;
  double seg_pct, seg_mm, coverage_pct, far_pct;  // bounds: measured values plus a margin
};

class Accuracy : public ::testing::TestWithParam<Expect> {};

TEST_P(Accuracy, DefaultPipelineWithGroundTruthMasks) {
  const Expect e = GetParam();
  OBJRECON_REQUIRE_DATA(std::string("ycbv/") + e.scene);
  const auto r = run_and_eval(e.scene, ReconstructParams{}, "default");
  EXPECT_EQ(r.frames_evaluated, 20u);
  EXPECT_LE(r.mean.seg_rel_pct, e.seg_pct);
  EXPECT_LE(r.mean.seg_abs_mm, e.seg_mm);
  EXPECT_GE(r.mean.coverage_pct, e.coverage_pct);
  EXPECT_LE(r.mean.far_pct, e.far_pct);
  EXPECT_DOUBLE_EQ(r.mean.iou, 1.0);
  // The raw-depth baseline is far worse: the oracle can tell them apart.
  ReconstructParams raw;
  raw.vjtr.depth = DepthMode::Raw;
  raw.vjtr.drop_within_px = 0;
  raw.vjtr.max_tilt_deg = 90;
  raw.bcc.mode = BccMode::None;
  const auto b = run_and_eval(e.scene, raw, "raw");
  EXPECT_GT(b.mean.seg_rel_pct, 3 * r.mean.seg_rel_pct);
  // End to end with the geometric segmenter: masks of IoU >= 0.75 against label.png, and a
  // segment-length error within 1.5x of the ground-truth-mask figure (issue 2's goals).
  const auto g = run_and_eval(e.scene, ReconstructParams{}, "geometric", true);
  EXPECT_GE(g.mean.iou, 0.75);
  EXPECT_LE(g.mean.seg_rel_pct, 1.5 * r.mean.seg_rel_pct);
}

// Measured with `objrecon run --segmenter ground-truth` + `objrecon eval` (README table).
INSTANTIATE_TEST_SUITE_P(Ycbv, Accuracy,
                         ::testing::Values(Expect{"0000", 2.0, 1.1, 97.5, 0.8},
                                           Expect{"0001", 3.7, 2.9, 97.0, 0.3},
                                           Expect{"0002", 5.0, 3.1, 93.0, 0.8}),
                         [](const auto& param_info) { return std::string("scene_") + param_info.param.scene; });

}  // namespace
}  // namespace objrecon
