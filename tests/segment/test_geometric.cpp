#include <gtest/gtest.h>

#include <stdexcept>

#include "objrecon/segment/geometric.hpp"
#include "segment/synthetic_scene.hpp"

namespace objrecon::segment {
namespace {

using objrecon::testing::iou;
using objrecon::testing::render;
using objrecon::testing::SynthBox;
using objrecon::testing::SynthScene;

// For each box, the best IoU of any instance; every instance must match some box.
std::vector<double> box_ious(const std::vector<Instance>& inst, const std::vector<int>& ids, int nboxes) {
  std::vector<double> best(static_cast<std::size_t>(nboxes), 0.0);
  for (int k = 1; k <= nboxes; ++k) {
    for (const auto& i : inst) {
      double& b = best[static_cast<std::size_t>(k - 1)];
      b = std::max(b, iou(i.mask, ids, k));
    }
  }
  return best;
}

void expect_well_formed(const std::vector<Instance>& inst, int w, int h) {
  for (std::size_t k = 0; k < inst.size(); ++k) {
    const Instance& i = inst[k];
    EXPECT_EQ(i.mask.width, w);
    EXPECT_EQ(i.mask.height, h);
    EXPECT_EQ(i.class_id, 0);
    EXPECT_EQ(i.class_name, "object");
    EXPECT_GE(i.score, 0.0f);
    EXPECT_LE(i.score, 1.0f);
    if (k > 0) {
      EXPECT_LE(i.score, inst[k - 1].score);
    }
    const BBox b = mask_bbox(i.mask);
    EXPECT_EQ(b.u0, i.box.u0);
    EXPECT_EQ(b.v0, i.box.v0);
    EXPECT_EQ(b.u1, i.box.u1);
    EXPECT_EQ(b.v1, i.box.v1);
  }
}

TEST(GeometricSegmenter, TwoTouchingBoxesOfOneColourComeApart) {
  // Same colour, touching side faces; the right box is lower and set back by 3 cm.
  SynthScene s;
  s.boxes.push_back({{-0.12, -0.05, 0.0}, {0.0, 0.07, 0.12}, {180, 150, 60}});
  s.boxes.push_back({{0.0, -0.02, 0.0}, {0.12, 0.10, 0.06}, {180, 150, 60}});
  std::vector<int> ids;
  const Frame f = render(s, &ids);
  const auto inst = GeometricSegmenter().segment(f);
  ASSERT_EQ(inst.size(), 2u);
  expect_well_formed(inst, f.depth.width, f.depth.height);
  for (double x : box_ious(inst, ids, 2)) EXPECT_GT(x, 0.85);
  // Control: without the crease and depth-jump cues the two boxes are one blob.
  GeometricParams blind;
  blind.crease_deg = 179.0;
  blind.cloud.depth_jump_at_1m = 1.0f;
  blind.colour_weight = 0.0;
  EXPECT_EQ(GeometricSegmenter(blind).segment(f).size(), 1u);
}

TEST(GeometricSegmenter, BoxStackedOnABoxOfAnotherColourComesApart) {
  SynthScene s;
  s.boxes.push_back({{-0.10, -0.06, 0.0}, {0.10, 0.08, 0.07}, {170, 120, 70}});
  s.boxes.push_back({{-0.05, -0.02, 0.07}, {0.05, 0.05, 0.13}, {40, 60, 200}});
  std::vector<int> ids;
  const Frame f = render(s, &ids);
  const auto inst = GeometricSegmenter().segment(f);
  ASSERT_EQ(inst.size(), 2u);
  expect_well_formed(inst, f.depth.width, f.depth.height);
  for (double x : box_ious(inst, ids, 2)) EXPECT_GT(x, 0.85);
  // Control: without crease and colour evidence the stack is one blob.
  GeometricParams blind;
  blind.crease_deg = 179.0;
  blind.colour_weight = 0.0;
  EXPECT_EQ(GeometricSegmenter(blind).segment(f).size(), 1u);
}

TEST(GeometricSegmenter, DropsTheTableTheFloorAndSmallClutter) {
  SynthScene s;
  s.boxes.push_back({{-0.05, -0.05, 0.0}, {0.05, 0.05, 0.08}, {200, 200, 40}});
  s.boxes.push_back({{0.20, 0.20, 0.0}, {0.21, 0.21, 0.01}, {20, 200, 40}});   // 1 cm crumb
  s.boxes.push_back({{0.8, -0.2, -0.7}, {1.0, 0.0, -0.4}, {20, 200, 40}});    // on the floor, off the table
  std::vector<int> ids;
  const Frame f = render(s, &ids);
  const auto inst = GeometricSegmenter().segment(f);
  ASSERT_EQ(inst.size(), 1u);
  EXPECT_GT(iou(inst[0].mask, ids, 1), 0.9);
}

TEST(GeometricSegmenter, ThreadsDoNotChangeTheResult) {
  SynthScene s;
  s.boxes.push_back({{-0.10, -0.06, 0.0}, {0.10, 0.08, 0.07}, {170, 120, 70}});
  s.boxes.push_back({{-0.05, -0.02, 0.07}, {0.05, 0.05, 0.13}, {40, 60, 200}});
  const Frame f = render(s);
  GeometricParams p;
  const auto a = GeometricSegmenter(p).segment(f);
  p.threads = 3;
  const auto b = GeometricSegmenter(p).segment(f);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].mask.data, b[k].mask.data);
    EXPECT_EQ(a[k].score, b[k].score);
  }
}

TEST(GeometricSegmenter, NoDepthGivesNothingAndBadInputThrows) {
  Frame f;
  f.source = "empty.png";
  f.intrinsics = {500.0, 500.0, 80.0, 60.0, 0.0};
  f.color = ColorImage(160, 120);
  f.depth = DepthImage(160, 120, 0.0f);
  EXPECT_TRUE(GeometricSegmenter().segment(f).empty());
  f.depth = DepthImage();
  EXPECT_THROW((void)GeometricSegmenter().segment(f), std::invalid_argument);
}

TEST(GeometricParams, ValidateNamesTheBadField) {
  GeometricParams p;
  EXPECT_NO_THROW(p.validate());
  p.threads = 0;
  try {
    p.validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("threads"), std::string::npos);
  }
  p = GeometricParams{};
  p.merge_level = 0.1;  // below seed_level
  EXPECT_THROW(GeometricSegmenter{p}, std::invalid_argument);
  p = GeometricParams{};
  p.cloud.depth_jump_at_1m = -1.0f;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = GeometricParams{};
  p.plane.eval_points = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::segment
