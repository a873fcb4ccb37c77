// Mask IoU of the geometric segmenter against label.png on the shared YCB-Video scenes.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "objrecon/eval/metrics.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/geometric.hpp"
#include "test_data.hpp"

namespace objrecon::segment {
namespace {

struct SceneScore {
  double mean_iou = 0.0;  ///< Over GT objects and frames; unmatched GT objects count 0.
  std::size_t gt_objects = 0, matched = 0, unmatched_predictions = 0, frames = 0;
};

SceneScore score_scene(const std::string& scene) {
  io::SourceOptions opt;
  opt.path = objrecon::testing::data_dir() / "ycbv" / scene;
  auto src = io::open_source(opt);
  const GeometricSegmenter seg;
  SceneScore s;
  double sum = 0.0;
  while (auto f = src->next()) {
    const auto inst = seg.segment(*f);
    LabelImage pred(f->depth.width, f->depth.height, 0);
    for (std::size_t k = 0; k < inst.size(); ++k) {
      for (std::size_t i = 0; i < pred.size(); ++i) {
        if (inst[k].mask.data[i]) {
          EXPECT_EQ(pred.data[i], 0) << "instances overlap in " << f->source;
          pred.data[i] = static_cast<std::uint16_t>(k + 1);
        }
      }
    }
    std::set<std::uint16_t> ids;
    for (auto x : f->gt_label->data)
      if (x) ids.insert(x);
    const auto m = eval::match_instances(pred, *f->gt_label, {ids.begin(), ids.end()}, 0.5);
    for (const auto& o : m.objects) {
      sum += o.iou;
      s.matched += o.pred_id != 0;
    }
    s.gt_objects += m.objects.size();
    s.unmatched_predictions += m.unmatched_predictions;
    ++s.frames;
  }
  s.mean_iou = s.gt_objects ? sum / static_cast<double>(s.gt_objects) : 0.0;
  return s;
}

// Measured with the default parameters (see the segment report): 0000 0.925, 0001 0.894,
// 0002 0.783. The bounds sit slightly below. Scene 0000 needs the container-inside merge (the
// mug seen over its rim), 0002 the crease and colour cues (banana and gelatin on the block).
void check(const std::string& scene, double min_iou) {
  const SceneScore s = score_scene(scene);
  EXPECT_EQ(s.frames, 20u);
  EXPECT_GE(s.mean_iou, min_iou) << scene << ": matched " << s.matched << "/" << s.gt_objects
                                 << ", unmatched predictions " << s.unmatched_predictions;
  ::testing::Test::RecordProperty("mean_iou", std::to_string(s.mean_iou));
  ::testing::Test::RecordProperty("unmatched_predictions", std::to_string(s.unmatched_predictions));
}

TEST(GeometricSegmenterYcbv, Scene0000MugGelatinBrick) {
  OBJRECON_REQUIRE_DATA("ycbv/0000");
  check("0000", 0.90);
}

TEST(GeometricSegmenterYcbv, Scene0001CanBoxesMustard) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  check("0001", 0.87);
}

TEST(GeometricSegmenterYcbv, Scene0002StackedAndTouching) {
  OBJRECON_REQUIRE_DATA("ycbv/0002");
  check("0002", 0.76);
}

}  // namespace
}  // namespace objrecon::segment
