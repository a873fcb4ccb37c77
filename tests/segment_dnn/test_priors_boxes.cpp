// Priors, box decoding and IoU against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>

#include "objrecon/segment_dnn/boxes.hpp"
#include "objrecon/segment_dnn/priors.hpp"

namespace sd = objrecon::segment_dnn;

namespace {

sd::PriorParams two_levels() {
  sd::PriorParams p;
  p.levels = {{2, 3, {24.0, 30.0}}, {1, 1, {96.0}}};
  p.aspect_ratios = {1.0, 0.5, 2.0};
  p.max_size = 550.0;
  return p;
}

}  // namespace

TEST(Priors, CountAndOrder) {
  const auto p = two_levels();
  const auto priors = sd::make_priors(p);
  // level 0: 2 x 3 locations x 2 scales x 3 ratios = 36; level 1: 1 x 1 x 3 = 3.
  ASSERT_EQ(p.count(), 39u);
  ASSERT_EQ(priors.size(), 39u);
  // Location j = 0, i = 1 is the second location: priors 6..11. Scale 24 first, ratio 0.5 second.
  const auto& a = priors[6 + 1];
  EXPECT_FLOAT_EQ(a.cx, 1.5f / 3.0f);
  EXPECT_FLOAT_EQ(a.cy, 0.5f / 2.0f);
  EXPECT_FLOAT_EQ(a.w, static_cast<float>(24.0 * std::sqrt(0.5) / 550.0));
  EXPECT_FLOAT_EQ(a.h, static_cast<float>(24.0 / std::sqrt(0.5) / 550.0));
  // Same location, scale 30, ratio 2: index 6 + 3 + 2.
  const auto& b = priors[6 + 5];
  EXPECT_FLOAT_EQ(b.w, static_cast<float>(30.0 * std::sqrt(2.0) / 550.0));
  EXPECT_FLOAT_EQ(b.h, static_cast<float>(30.0 / std::sqrt(2.0) / 550.0));
  // Row j = 1, column i = 0 is the fourth location (rows first, then columns): priors 18..23.
  EXPECT_FLOAT_EQ(priors[18].cx, 0.5f / 3.0f);
  EXPECT_FLOAT_EQ(priors[18].cy, 1.5f / 2.0f);
  EXPECT_FLOAT_EQ(priors[18].w, 24.0f / 550.0f);
  EXPECT_FLOAT_EQ(priors[18].h, 24.0f / 550.0f);
  // Level 1: one location at the centre, ratio 1 square.
  EXPECT_FLOAT_EQ(priors[36].cx, 0.5f);
  EXPECT_FLOAT_EQ(priors[36].cy, 0.5f);
  EXPECT_FLOAT_EQ(priors[36].w, 96.0f / 550.0f);
  EXPECT_FLOAT_EQ(priors[36].h, 96.0f / 550.0f);
}

TEST(Priors, OfficialYolactPlusAt550) {
  // Conv sizes 69, 35, 18, 9, 5 (ResNet at 550), scales i * 2^(j/3), 3 ratios:
  // 9 * (4761 + 1225 + 324 + 81 + 25) = 57744 priors.
  sd::PriorParams p;
  const int sizes[5] = {69, 35, 18, 9, 5};
  const double base[5] = {24, 48, 96, 192, 384};
  for (int l = 0; l < 5; ++l) {
    sd::PriorLevel lv{sizes[l], sizes[l], {}};
    for (int j = 0; j < 3; ++j) lv.scales.push_back(base[l] * std::pow(2.0, j / 3.0));
    p.levels.push_back(lv);
  }
  EXPECT_EQ(sd::make_priors(p).size(), 57744u);
  // The last prior: P7 bottom-right location, largest scale, ratio 2.
  const auto last = sd::make_priors(p).back();
  EXPECT_FLOAT_EQ(last.cx, 0.9f);
  EXPECT_FLOAT_EQ(last.w, static_cast<float>(384.0 * std::pow(2.0, 2.0 / 3.0) * std::sqrt(2.0) / 550.0));
}

TEST(Priors, RejectsBadParams) {
  auto p = two_levels();
  p.levels[1].conv_w = 0;
  EXPECT_THROW((void)sd::make_priors(p), std::invalid_argument);
  p = two_levels();
  p.aspect_ratios.clear();
  EXPECT_THROW((void)sd::make_priors(p), std::invalid_argument);
  p = two_levels();
  p.levels[0].scales = {-1.0};
  EXPECT_THROW((void)sd::make_priors(p), std::invalid_argument);
  p = two_levels();
  p.levels.clear();
  EXPECT_THROW((void)sd::make_priors(p), std::invalid_argument);
}

TEST(Decode, ZeroRegressionGivesThePrior) {
  const sd::Prior pr{0.5f, 0.25f, 0.2f, 0.1f};
  const float loc[4] = {0, 0, 0, 0};
  const auto b = sd::decode_box(loc, pr);
  EXPECT_FLOAT_EQ(b.x1, 0.4f);
  EXPECT_FLOAT_EQ(b.y1, 0.2f);
  EXPECT_FLOAT_EQ(b.x2, 0.6f);
  EXPECT_FLOAT_EQ(b.y2, 0.3f);
}

TEST(Decode, HandCase) {
  // centre x = 0.5 + 1 * 0.1 * 0.2 = 0.52, y = 0.25 + (-2) * 0.1 * 0.1 = 0.23,
  // w = 0.2 * exp(0.5 * 0.2) = 0.2 e^0.1, h = 0.1 * exp(-1 * 0.2) = 0.1 e^-0.2.
  const sd::Prior pr{0.5f, 0.25f, 0.2f, 0.1f};
  const float loc[4] = {1.0f, -2.0f, 0.5f, -1.0f};
  const auto b = sd::decode_box(loc, pr);
  const double w = 0.2 * std::exp(0.1), h = 0.1 * std::exp(-0.2);
  EXPECT_NEAR(b.x1, 0.52 - w / 2, 1e-6);
  EXPECT_NEAR(b.x2, 0.52 + w / 2, 1e-6);
  EXPECT_NEAR(b.y1, 0.23 - h / 2, 1e-6);
  EXPECT_NEAR(b.y2, 0.23 + h / 2, 1e-6);
}

TEST(Decode, OtherVariancesAndShapes) {
  const std::vector<sd::Prior> pr{{0.5f, 0.5f, 0.5f, 0.5f}, {0.1f, 0.1f, 0.1f, 0.1f}};
  const std::vector<float> loc{2.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 1.0f};
  sd::DecodeParams v;
  v.center_variance = 0.5f;
  v.size_variance = 1.0f;
  const auto boxes = sd::decode_boxes({loc.data(), 2, 4}, pr, v);
  ASSERT_EQ(boxes.size(), 2u);
  EXPECT_FLOAT_EQ(boxes[0].x1, 0.5f + 2.0f * 0.5f * 0.5f - 0.25f);  // centre 1.0
  EXPECT_NEAR(boxes[1].x2 - boxes[1].x1, 0.1 * std::exp(1.0), 1e-6);
  EXPECT_THROW((void)sd::decode_boxes({loc.data(), 1, 4}, pr), std::invalid_argument);
  v.size_variance = 0;
  EXPECT_THROW((void)sd::decode_boxes({loc.data(), 2, 4}, pr, v), std::invalid_argument);
}

TEST(Iou, HandCases) {
  const sd::Box a{0, 0, 2, 2};
  EXPECT_FLOAT_EQ(sd::box_iou(a, a), 1.0f);
  EXPECT_FLOAT_EQ(sd::box_iou(a, {1, 0, 3, 2}), 2.0f / 6.0f);
  EXPECT_FLOAT_EQ(sd::box_iou(a, {1, 1, 3, 3}), 1.0f / 7.0f);
  EXPECT_FLOAT_EQ(sd::box_iou(a, {2, 0, 4, 2}), 0.0f);   // touching: no +1
  EXPECT_FLOAT_EQ(sd::box_iou(a, {5, 5, 6, 6}), 0.0f);
  EXPECT_TRUE(std::isnan(sd::box_iou({1, 1, 1, 1}, {1, 1, 1, 1})));  // 0/0 as torch
}
