#include <gtest/gtest.h>

#include <set>
#include <stdexcept>
#include <string>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/segment/ground_truth.hpp"
#include "test_data.hpp"

namespace objrecon::segment {
namespace {

Frame labelled_frame() {
  Frame f;
  f.id = "t";
  f.source = "labelled.png";
  f.color = ColorImage(8, 6);
  f.depth = DepthImage(8, 6, 1.0f);
  LabelImage l(8, 6, 0);
  for (int v = 1; v < 3; ++v)
    for (int u = 2; u < 5; ++u) l.at(u, v) = 7;  // 3x2 block of class 7
  l.at(0, 5) = 3;                              // one pixel of class 3
  l.at(7, 0) = 7;                              // class 7 also far away: one instance, wider box
  f.gt_label = l;
  return f;
}

TEST(GroundTruthSegmenter, OneInstancePerClassSortedWithNamesAndTightBoxes) {
  GroundTruthParams p;
  p.class_names = {"", "a", "b", "sugar"};  // ids 1..3; 7 is outside the table
  const GroundTruthSegmenter seg(p);
  const auto inst = seg.segment(labelled_frame());
  ASSERT_EQ(inst.size(), 2u);
  EXPECT_EQ(inst[0].class_id, 3);
  EXPECT_EQ(inst[0].class_name, "sugar");
  EXPECT_EQ(inst[1].class_id, 7);
  EXPECT_EQ(inst[1].class_name, "class_7");
  EXPECT_EQ(mask_area(inst[0].mask), 1u);
  EXPECT_EQ(mask_area(inst[1].mask), 7u);
  EXPECT_EQ(inst[0].box.u0, 0);
  EXPECT_EQ(inst[0].box.v0, 5);
  EXPECT_EQ(inst[0].box.u1, 1);
  EXPECT_EQ(inst[0].box.v1, 6);
  for (const auto& i : inst) {
    EXPECT_FLOAT_EQ(i.score, 1.0f);
    EXPECT_EQ(i.mask.width, 8);
    EXPECT_EQ(i.mask.height, 6);
    const BBox b = mask_bbox(i.mask);
    EXPECT_EQ(b.u0, i.box.u0);
    EXPECT_EQ(b.v0, i.box.v0);
    EXPECT_EQ(b.u1, i.box.u1);
    EXPECT_EQ(b.v1, i.box.v1);
  }
  EXPECT_EQ(inst[1].box.u0, 2);
  EXPECT_EQ(inst[1].box.v0, 0);
  EXPECT_EQ(inst[1].box.u1, 8);
  EXPECT_EQ(inst[1].box.v1, 3);
  EXPECT_EQ(inst[1].mask.at(3, 2), 1);
  EXPECT_EQ(inst[1].mask.at(5, 2), 0);
}

TEST(GroundTruthSegmenter, MinPixelsDropsSmallLabels) {
  GroundTruthParams p;
  p.min_pixels = 2;
  const auto inst = GroundTruthSegmenter(p).segment(labelled_frame());
  ASSERT_EQ(inst.size(), 1u);
  EXPECT_EQ(inst[0].class_id, 7);
  p.min_pixels = 0;
  EXPECT_THROW(GroundTruthSegmenter{p}, std::invalid_argument);
}

TEST(GroundTruthSegmenter, ThrowsWithoutOrWithMismatchedLabels) {
  Frame f = labelled_frame();
  f.gt_label.reset();
  try {
    (void)GroundTruthSegmenter().segment(f);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("labelled.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no ground-truth label"), std::string::npos) << e.what();
  }
  f = labelled_frame();
  f.gt_label = LabelImage(4, 4, 1);
  EXPECT_THROW((void)GroundTruthSegmenter().segment(f), std::invalid_argument);
}

TEST(GroundTruthSegmenter, RealYcbvFrameGivesTheLabelledObjects) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  io::SourceOptions opt;
  opt.path = objrecon::testing::data_dir() / "ycbv/0001";
  auto src = io::open_source(opt);
  const auto frame = src->next();
  ASSERT_TRUE(frame.has_value());
  GroundTruthParams p;
  p.class_names = src->class_names();
  const auto inst = GroundTruthSegmenter(p).segment(*frame);
  std::set<int> ids;
  for (auto x : frame->gt_label->data)
    if (x) ids.insert(x);
  ASSERT_EQ(inst.size(), ids.size());
  ASSERT_EQ(inst.size(), 4u);  // master chef can, cracker box, sugar box, mustard bottle
  EXPECT_EQ(inst[0].class_name, "002_master_chef_can");
  EXPECT_EQ(inst[1].class_name, "003_cracker_box");
  EXPECT_EQ(inst[2].class_name, "004_sugar_box");
  EXPECT_EQ(inst[3].class_name, "006_mustard_bottle");
  std::size_t total = 0;
  for (const auto& i : inst) total += mask_area(i.mask);
  std::size_t labelled = 0;
  for (auto x : frame->gt_label->data) labelled += x != 0;
  EXPECT_EQ(total, labelled);
}

}  // namespace
}  // namespace objrecon::segment
