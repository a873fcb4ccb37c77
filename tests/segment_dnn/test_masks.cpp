// Mask assembly, crop and up-sampling against hand-computed values and a full-image oracle.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "objrecon/segment_dnn/masks.hpp"

namespace sd = objrecon::segment_dnn;

namespace {

float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

sd::ProtoMask constant_mask(int w, int h, float v) {
  sd::ProtoMask m;
  m.width = w;
  m.height = h;
  m.data.assign(static_cast<std::size_t>(w) * h, v);
  return m;
}

}  // namespace

TEST(Masks, AssembleIsSigmoidOfTheLinearCombination) {
  // proto 3 x 2 pixels (Hp = 2, Wp = 3), K = 2: pixel p has prototypes (p, 1 - p).
  std::vector<float> proto;
  for (int p = 0; p < 6; ++p) {
    proto.push_back(static_cast<float>(p));
    proto.push_back(static_cast<float>(1 - p));
  }
  const std::vector<float> coeffs{0.5f, -1.0f, 0.0f, 2.0f};  // D = 2
  const auto m = sd::assemble_masks({proto.data(), 6, 2}, 3, 2, {coeffs.data(), 2, 2});
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].width, 3);
  EXPECT_EQ(m[0].height, 2);
  for (int p = 0; p < 6; ++p) {
    const auto f = static_cast<float>(p);
    EXPECT_NEAR(m[0].data[static_cast<std::size_t>(p)], sigmoid(0.5f * f - (1.0f - f)), 1e-6f);
    EXPECT_NEAR(m[1].data[static_cast<std::size_t>(p)], sigmoid(2.0f * (1.0f - f)), 1e-6f);
  }
  EXPECT_NEAR(m[0].at(2, 1), sigmoid(0.5f * 5 - (1.0f - 5)), 1e-6f);  // x = 2, y = 1 is pixel 5
  EXPECT_THROW((void)sd::assemble_masks({proto.data(), 6, 2}, 2, 2, {coeffs.data(), 2, 2}), std::invalid_argument);
}

TEST(Masks, CropKeepsTheBoxWithOnePixelOfPadding) {
  auto m = constant_mask(10, 10, 1.0f);
  // x: 0.21 * 10 - 1 = 1.1 .. 0.55 * 10 + 1 = 6.5 -> columns 2..6; y: 2.0 .. 7.2 -> rows 2..7.
  sd::crop_mask(m, {0.21f, 0.3f, 0.55f, 0.62f});
  for (int y = 0; y < 10; ++y) {
    for (int x = 0; x < 10; ++x) {
      const bool in = x >= 2 && x <= 6 && y >= 2 && y <= 7;
      EXPECT_EQ(m.at(x, y), in ? 1.0f : 0.0f) << x << "," << y;
    }
  }
  // Swapped corners and a box over the border: min / max, clamped to [0, size].
  auto n = constant_mask(4, 4, 1.0f);
  sd::crop_mask(n, {0.5f, 1.2f, -0.1f, 0.6f}, 0);  // x: [0, 2), y: [2.4, 4) -> rows 3
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) EXPECT_EQ(n.at(x, y), (x < 2 && y == 3) ? 1.0f : 0.0f) << x << "," << y;
  }
}

TEST(Masks, ResampleTapsHalfPixelCentres) {
  const auto t = sd::resample_taps(2, 4);  // scale 0.5: s = 0 (clamped), 0.25, 0.75, 1.25
  ASSERT_EQ(t.i0.size(), 4u);
  EXPECT_EQ(t.i0[0], 0);
  EXPECT_FLOAT_EQ(t.t[0], 0.0f);
  EXPECT_EQ(t.i0[1], 0);
  EXPECT_EQ(t.i1[1], 1);
  EXPECT_FLOAT_EQ(t.t[1], 0.25f);
  EXPECT_FLOAT_EQ(t.t[2], 0.75f);
  EXPECT_EQ(t.i0[3], 1);
  EXPECT_EQ(t.i1[3], 1);  // clamped at the last source pixel
  const auto down = sd::resample_taps(6, 3);  // scale 2: s = 0.5, 2.5, 4.5
  EXPECT_EQ(down.i0[1], 2);
  EXPECT_FLOAT_EQ(down.t[1], 0.5f);
}

TEST(Masks, UpsampleHandValues) {
  sd::ProtoMask m;
  m.width = 2;
  m.height = 2;
  m.data = {0.0f, 1.0f, 1.0f, 1.0f};
  const auto up = sd::upsample(m, 4, 4);
  // (1, 1): tx = ty = 0.25: top = 0.75 * 0 + 0.25 * 1, bottom = 1 -> 0.75 * 0.25 + 0.25 = 0.4375.
  EXPECT_FLOAT_EQ(up.at(1, 1), 0.4375f);
  EXPECT_FLOAT_EQ(up.at(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(up.at(3, 0), 1.0f);
  // (2, 1): tx = 0.75, ty = 0.25: top = 0.75, bottom = 1 -> 0.8125.
  EXPECT_FLOAT_EQ(up.at(2, 1), 0.8125f);
}

TEST(Masks, UpsampleThresholdMatchesTheFullImageOracle) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int trial = 0; trial < 40; ++trial) {
    const int pw = 5 + trial % 7, ph = 4 + trial % 5;
    const int W = 13 + 7 * (trial % 9), H = 11 + 5 * (trial % 6);
    sd::ProtoMask m = constant_mask(pw, ph, 0.0f);
    for (auto& v : m.data) v = u(rng);
    sd::Box b{u(rng) * 1.2f - 0.1f, u(rng) * 1.2f - 0.1f, u(rng) * 1.2f - 0.1f, u(rng) * 1.2f - 0.1f};
    sd::crop_mask(m, b);
    const auto full = sd::upsample(m, W, H);
    const auto fast = sd::upsample_threshold(m, sd::resample_taps(pw, W), sd::resample_taps(ph, H), b, 0.5f);
    ASSERT_EQ(fast.width, W);
    ASSERT_EQ(fast.height, H);
    for (int y = 0; y < H; ++y) {
      for (int x = 0; x < W; ++x) ASSERT_EQ(fast.at(x, y), full.at(x, y) > 0.5f ? 1 : 0) << trial << ": " << x << "," << y;
    }
  }
}
