// Exact Euclidean distance transform and contour bands vs brute force.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "objrecon/eval/distance_transform.hpp"

namespace objrecon::eval {
namespace {

MaskImage random_mask(std::mt19937_64& rng, int w, int h, double p) {
  std::bernoulli_distribution b(p);
  MaskImage m(w, h, 0);
  for (auto& x : m.data) x = b(rng) ? 1 : 0;
  return m;
}

double brute_distance(const MaskImage& m, int u, int v) {
  double best = std::numeric_limits<double>::infinity();
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) {
      if (m.at(x, y)) best = std::min(best, std::hypot(x - u, y - v));
    }
  }
  return best;
}

TEST(DistanceTransform, EqualsBruteForceOnRandomMasks) {
  std::mt19937_64 rng(7);
  for (double p : {0.002, 0.02, 0.3}) {
    for (auto [w, h] : {std::pair{37, 23}, std::pair{1, 17}, std::pair{19, 1}, std::pair{64, 48}}) {
      const MaskImage m = random_mask(rng, w, h, p);
      const Image<float> dt = distance_transform(m);
      ASSERT_TRUE(dt.same_size(m));
      for (int v = 0; v < h; ++v) {
        for (int u = 0; u < w; ++u) {
          const double want = brute_distance(m, u, v);
          if (std::isinf(want)) {
            ASSERT_TRUE(std::isinf(dt.at(u, v)));
          } else {
            ASSERT_NEAR(dt.at(u, v), want, 1e-5) << u << "," << v << " p=" << p;
          }
        }
      }
    }
  }
}

TEST(DistanceTransform, EmptyMaskIsInfiniteAndEmptyImageIsEmpty) {
  const Image<float> dt = distance_transform(MaskImage(5, 4, 0));
  for (float x : dt.data) EXPECT_TRUE(std::isinf(x));
  EXPECT_TRUE(distance_transform(MaskImage()).empty());
}

TEST(ContourBand, ContourOfARectangleAndItsBand) {
  MaskImage m(20, 16, 0);
  for (int v = 4; v < 12; ++v) {
    for (int u = 5; u < 15; ++u) m.at(u, v) = 1;
  }
  const MaskImage c = mask_contour(m);
  for (int v = 0; v < 16; ++v) {
    for (int u = 0; u < 20; ++u) {
      const bool border = m.at(u, v) && (u == 5 || u == 14 || v == 4 || v == 11);
      ASSERT_EQ(c.at(u, v), border ? 1 : 0) << u << "," << v;
    }
  }
  const MaskImage band = contour_band(m, 1.5);
  for (int v = 0; v < 16; ++v) {
    for (int u = 0; u < 20; ++u) ASSERT_EQ(band.at(u, v), brute_distance(c, u, v) <= 1.5 ? 1 : 0) << u << "," << v;
  }
  EXPECT_EQ(band.at(10, 8), 0);  // deep inside
  EXPECT_EQ(band.at(4, 8), 1);   // one pixel outside the left edge
  EXPECT_THROW((void)contour_band(m, -1), std::invalid_argument);
}

TEST(ContourBand, ImageBorderIsNotAContour) {
  const MaskImage full(8, 6, 1);
  const MaskImage c = mask_contour(full);
  for (auto x : c.data) EXPECT_EQ(x, 0);
}

}  // namespace
}  // namespace objrecon::eval
