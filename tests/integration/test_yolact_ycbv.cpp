// The shipped YOLACT++ model (models/yolact-ycbv-r18l.yolact) on the held-out real YCB-Video
// scene 0002, which training never saw: the whole pipeline with `--segmenter yolact`, evaluated
// against label.png and the posed meshes. The bounds guard the figures measured when the model
// was shipped (README, "Instance segmentation"); they are below the goals (IoU 0.8, class
// accuracy and precision 90 %), which the shipped model does not reach yet.
#include <gtest/gtest.h>

#include <filesystem>

#include "objrecon/eval/evaluate.hpp"
#include "objrecon/pipeline/runner.hpp"
#include "objrecon/segment_dnn/yolact.hpp"
#include "test_data.hpp"

namespace objrecon {
namespace {

namespace fs = std::filesystem;

// Measured with the shipped model (scripts/measure-segmenters, README): mean IoU over all GT
// objects 0.065, class accuracy 100 % (11 matched), precision 36.7 %; the bounds leave a margin
// for floating-point differences between CPUs.
constexpr double kMinMeanIouAll = 0.04;
constexpr double kMinClassAccuracy = 0.8;
constexpr double kMinPrecision = 0.25;

TEST(ShippedYolact, HeldOutScene0002) {
  OBJRECON_REQUIRE_DATA("ycbv/0002");
  const fs::path model = fs::path(OBJRECON_SOURCE_DIR) / "models" / "yolact-ycbv-r18l.yolact";
  ASSERT_TRUE(fs::exists(model)) << model << " is not in the repository";
  io::SourceOptions so;
  so.path = testing::data_dir() / "ycbv" / "0002";
  auto src = io::open_source(so);
  segment_dnn::YolactParams yp;
  yp.model = model;
  yp.threads = 2;
  yp.expected_classes = static_cast<int>(src->class_names().size()) - 1;
  const segment_dnn::YolactSegmenter seg(yp);
  ASSERT_EQ(seg.metadata().class_names.size(), 21u);

  pipeline::RunOptions o;
  o.out_dir = fs::temp_directory_path() / "objrecon_it_0002_yolact";
  fs::remove_all(o.out_dir);
  o.segmenter_name = seg.name();
  const auto sum = pipeline::run(*src, seg, o);
  ASSERT_EQ(sum.frames, 20u);
  const auto r = eval::evaluate(so, o.out_dir, eval::EvalParams{});
  const auto& t = r.segmentation.totals;
  EXPECT_EQ(t.gt_objects, 120u);  // 6 objects in each of 20 frames
  EXPECT_GE(t.mean_iou_all(), kMinMeanIouAll);
  EXPECT_GE(t.class_accuracy(), kMinClassAccuracy);
  EXPECT_GE(t.precision(), kMinPrecision);
  // Names come from the model: every matched instance carries a YCB-Video class id (1..21).
  EXPECT_GT(t.class_correct, 0u);
  fs::remove_all(o.out_dir);
}

}  // namespace
}  // namespace objrecon
