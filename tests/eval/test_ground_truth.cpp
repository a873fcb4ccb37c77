// Real data: the z-buffered posed models agree with label.png and with the raw sensor depth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "objrecon/eval/evaluate.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "test_data.hpp"

namespace objrecon::eval {
namespace {

TEST(GroundTruthRealData, ZBufferAgreesWithLabelAndRawDepth) {
  OBJRECON_REQUIRE_DATA("ycbv/0001");
  io::SourceOptions opt;
  opt.path = objrecon::testing::data_dir() / "ycbv/0001";
  auto src = io::open_source(opt);
  auto frame = src->next();
  ASSERT_TRUE(frame.has_value());
  ASSERT_EQ(frame->id, "000001");
  ASSERT_TRUE(frame->gt_label.has_value());
  ASSERT_EQ(frame->gt_poses.size(), 4u);
  const auto names = src->class_names();
  std::vector<TriangleMesh> meshes;
  for (const auto& p : frame->gt_poses) {
    meshes.push_back(io::read_obj(*src->models_dir() / names.at(p.class_id) / "textured_simple.obj"));
  }
  std::vector<const TriangleMesh*> ptrs;
  for (const auto& m : meshes) ptrs.push_back(&m);
  const LabelImage& label = *frame->gt_label;
  const RenderResult gt = render_ground_truth(*frame, ptrs, label.width, label.height);

  std::vector<double> err;
  for (const auto& p : frame->gt_poses) {
    std::size_t inter = 0, uni = 0;
    for (std::size_t i = 0; i < label.size(); ++i) {
      const bool a = label.data[i] == p.class_id, b = gt.owner.data[i] == p.class_id;
      inter += a && b;
      uni += a || b;
      if (a && frame->depth.data[i] > 0 && gt.depth.data[i] > 0) {
        err.push_back(std::abs(static_cast<double>(frame->depth.data[i]) - gt.depth.data[i]));
      }
    }
    ASSERT_GT(uni, 0u);
    const double iou = static_cast<double>(inter) / static_cast<double>(uni);
    std::cout << "class " << p.class_id << " (" << names[p.class_id] << "): owner-vs-label IoU " << iou << "\n";
    EXPECT_GT(iou, 0.8) << names[p.class_id];
  }
  ASSERT_GT(err.size(), 10000u);
  std::nth_element(err.begin(), err.begin() + static_cast<std::ptrdiff_t>(err.size() / 2), err.end());
  const double median = err[err.size() / 2];
  std::cout << "median |raw depth - GT depth| inside label masks: " << median * 1000 << " mm over " << err.size()
            << " pixels\n";
  EXPECT_LT(median, 0.005);
  EXPECT_GT(median, 0.0);  // real sensor data is never exact
}

}  // namespace
}  // namespace objrecon::eval
