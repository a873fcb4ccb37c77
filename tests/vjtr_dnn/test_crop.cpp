// The learned-VJTR crop against a per-cell brute force of its definition (crop.hpp), on an
// analytic frame with holes, a notched mask and a mask that runs off the image corner.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "objrecon/vjtr_dnn/crop.hpp"

namespace objrecon::vjtr_dnn {
namespace {

constexpr int kW = 80, kH = 60;

Frame frame() {
  Frame f;
  f.color = ColorImage(kW, kH);
  f.depth = DepthImage(kW, kH, 0.0f);
  for (int v = 0; v < kH; ++v)
    for (int u = 0; u < kW; ++u) {
      f.color.at(u, v) = Rgb8{static_cast<std::uint8_t>(3 * u), static_cast<std::uint8_t>(4 * v),
                              static_cast<std::uint8_t>(u + v)};
      f.depth.at(u, v) =
          ((u * 7 + v * 3) % 11 == 0) ? 0.0f : static_cast<float>(0.8 + 0.002 * u + 0.001 * v);
    }
  return f;
}

MaskImage rect_mask(int u0, int v0, int u1, int v1) {
  MaskImage m(kW, kH, 0);
  for (int v = v0; v < v1; ++v)
    for (int u = u0; u < u1; ++u) m.at(u, v) = 1;
  return m;
}

/// Straight from the definition, one cell at a time, with floating-point floor.
void expect_matches_brute_force(const Frame& f, const MaskImage& mask, const CropParams& p) {
  const BBox box = mask_bbox(mask);
  const Crop c = build_crop(f, mask, box, p);
  const int m = std::max(box.width(), box.height());
  const int side = m + 2 * std::max(2, m / 8);
  ASSERT_EQ(c.side, side);
  EXPECT_EQ(c.u0, static_cast<int>(std::floor((box.u0 + box.u1 - side) / 2.0)));
  EXPECT_EQ(c.v0, static_cast<int>(std::floor((box.v0 + box.v1 - side) / 2.0)));
  const int n = p.size;
  std::vector<float> zs;
  auto pix = [&](int k, int o) {
    return o + static_cast<int>(std::floor((2.0 * k + 1) * side / (2.0 * n)));
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int u = pix(j, c.u0), v = pix(i, c.v0);
      if (f.depth.inside(u, v) && mask.at(u, v) && f.depth.at(u, v) > 0)
        zs.push_back(f.depth.at(u, v));
    }
  std::sort(zs.begin(), zs.end());
  ASSERT_FALSE(zs.empty());
  const float zmed = zs[(zs.size() - 1) / 2];
  EXPECT_EQ(c.z_med, zmed);
  ASSERT_EQ(c.x.size(), static_cast<std::size_t>(kCropChannels * n * n));
  const auto at = [&](int k, int i, int j) {
    return c.x[(static_cast<std::size_t>(k) * n + i) * n + j];
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int u = pix(j, c.u0), v = pix(i, c.v0);
      const bool in = f.depth.inside(u, v);
      const bool mk = in && mask.at(u, v);
      const bool valid = in && f.depth.at(u, v) > 0;
      const Rgb8 rgb = in ? f.color.at(u, v) : Rgb8{};
      EXPECT_EQ(at(0, i, j), mk ? rgb.r / 255.0f : 0.0f);
      EXPECT_EQ(at(1, i, j), mk ? rgb.g / 255.0f : 0.0f);
      EXPECT_EQ(at(2, i, j), mk ? rgb.b / 255.0f : 0.0f);
      EXPECT_EQ(at(3, i, j),
                valid ? std::clamp((f.depth.at(u, v) - zmed) / p.scale_m, -p.clip, p.clip) : 0.0f);
      EXPECT_EQ(at(4, i, j), valid ? 0.0f : 1.0f);
      EXPECT_EQ(at(5, i, j), mk ? 1.0f : 0.0f);
      EXPECT_EQ(at(6, i, j), mk && (u + 2 * v) % 5 == 0 ? 1.0f : 0.0f);
    }
}

TEST(VjtrCrop, MatchesBruteForce) {
  const Frame f = frame();
  MaskImage mask = rect_mask(5, 10, 30, 40);
  for (int v = 12; v < 20; ++v)
    for (int u = 5; u < 9; ++u) mask.at(u, v) = 0;  // notch
  for (int n : {32, 64}) {
    CropParams p;
    p.size = n;
    expect_matches_brute_force(f, mask, p);
  }
  const Crop c = build_crop(f, mask, mask_bbox(mask), CropParams{});
  EXPECT_EQ(c.side, 36);  // m = 30, pad = 3
  EXPECT_EQ(c.u0, -1);    // floor((5 + 30 - 36) / 2)
  EXPECT_EQ(c.v0, 7);
}

TEST(VjtrCrop, OffTheImageCornerAndWithoutDepth) {
  Frame f = frame();
  const MaskImage corner = rect_mask(0, 0, 10, 15);
  CropParams p;
  p.size = 32;
  expect_matches_brute_force(f, corner, p);
  f.depth = DepthImage(kW, kH, 0.0f);
  EXPECT_TRUE(build_crop(f, corner, mask_bbox(corner), p).empty());
  EXPECT_THROW((void)build_crop(f, MaskImage(10, 10, 0), BBox{0, 0, 5, 5}, p),
               std::invalid_argument);
}

}  // namespace
}  // namespace objrecon::vjtr_dnn
