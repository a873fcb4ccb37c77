// The geometric segmenter on the TUM RGB-D office frame of ../shared (Kinect v1, depth / 5000,
// default intrinsics): the desk objects are found, the desk's front edge and the chairs' hubs,
// columns and most spokes are not. The oracle is hand-located pixels of the colour image
// (single-frames/TUM_color.png): a 7 x 7 window around each must (not) hold mask pixels.
#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

#include "objrecon/io/image_io.hpp"
#include "objrecon/segment/geometric.hpp"
#include "test_data.hpp"

namespace {

using namespace objrecon;

struct Spot {
  const char* what;
  int u, v;
};

/// Instance ids (1-based, in segment() order) covering the 7 x 7 window around (u, v).
std::vector<std::size_t> ids_at(const std::vector<Instance>& inst, int u, int v) {
  std::vector<std::size_t> ids;
  for (std::size_t k = 0; k < inst.size(); ++k) {
    bool any = false;
    for (int dv = -3; dv <= 3 && !any; ++dv)
      for (int du = -3; du <= 3 && !any; ++du) any = inst[k].mask.at(u + du, v + dv) != 0;
    if (any) ids.push_back(k + 1);
  }
  return ids;
}

TEST(TumFrame, DeskObjectsFoundChairBasesAndDeskEdgeNot) {
  OBJRECON_REQUIRE_DATA("single-frames/TUM_color.png");
  const auto dir = objrecon::testing::data_dir() / "single-frames";
  Frame f;
  f.color = io::read_color(dir / "TUM_color.png");
  f.depth = io::read_depth(dir / "TUM_depth.png", 5000.0);
  f.intrinsics = {525.0, 525.0, 319.5, 239.5, 0.0};
  const auto inst = segment::GeometricSegmenter().segment(f);
  const std::vector<Spot> objects = {
      {"mug", 541, 213},         {"bottle left of the desk's centre", 345, 160},
      {"brown bottle", 395, 150}, {"bottle beside the cup", 437, 160},
      {"red toy plane", 400, 215}, {"cup on its saucer", 487, 208}};
  std::vector<std::size_t> seen;
  for (const Spot& s : objects) {
    const auto ids = ids_at(inst, s.u, s.v);
    ASSERT_FALSE(ids.empty()) << s.what << " at (" << s.u << ", " << s.v << ") is in no mask";
    for (const std::size_t i : seen) EXPECT_NE(i, ids[0]) << s.what << " shares its mask with another object";
    seen.push_back(ids[0]);
  }
  const std::vector<Spot> background = {
      {"desk front edge, left", 100, 247},   {"desk front edge, middle", 300, 247},
      {"desk front edge, right", 560, 250},  {"left chair hub", 150, 410},
      {"left chair column", 150, 440},       {"right chair hub", 440, 330},
      {"right chair column", 445, 360},      {"right chair spoke", 400, 350},
      {"left chair right spoke", 225, 435},  {"right chair front wheel", 455, 425}};
  for (const Spot& s : background) {
    EXPECT_TRUE(ids_at(inst, s.u, s.v).empty()) << s.what << " at (" << s.u << ", " << s.v << ") is in a mask";
  }
  // The room's furniture is background: far fewer segments than the desk's objects and clutter.
  EXPECT_LE(inst.size(), 24u);
}

}  // namespace
