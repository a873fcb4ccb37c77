#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "objrecon/core/bcc_drop.hpp"

namespace objrecon {
namespace {

std::vector<float> random_values(std::mt19937& rng, std::size_t m, bool ties) {
  std::uniform_real_distribution<float> u(0.0f, 0.3f);
  std::uniform_int_distribution<int> q(0, 40);
  std::vector<float> n(m);
  for (auto& x : n) x = ties ? 0.005f * static_cast<float>(q(rng)) : u(rng);
  return n;
}

TEST(BccDrop, CutoffMatchesBruteForce) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t m = 2 + rng() % 300;
    const auto n = random_values(rng, m, trial % 2 == 0);
    for (double f : {0.01, 0.02, 0.3, 0.9}) {
      EXPECT_EQ(cutoff_distance(n, f), cutoff_distance_naive(n, f)) << "m=" << m << " f=" << f;
    }
  }
}

TEST(BccDrop, CutoffGivesRequestedMeanNeighbourCount) {
  std::mt19937 rng(3);
  const auto n = random_values(rng, 2000, false);
  const float dc = cutoff_distance(n, 0.02);
  const auto dp = density_peaks(n, dc);
  double mean = 0;
  for (auto r : dp.rho) mean += r;
  mean /= static_cast<double>(n.size());
  EXPECT_NEAR(mean / static_cast<double>(n.size()), 0.02, 0.002);
}

TEST(BccDrop, FastDensityPeaksAgreeExactlyWithNaive) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    const std::size_t m = 1 + rng() % 400;
    const auto n = random_values(rng, m, trial % 3 != 0);
    const float dc = trial % 7 == 0 ? 0.0f : cutoff_distance(n, 0.02 + 0.1 * (trial % 4));
    const auto fast = density_peaks(n, dc);
    const auto slow = density_peaks_naive(n, dc);
    ASSERT_EQ(fast.rho, slow.rho) << "trial " << trial;
    ASSERT_EQ(fast.delta, slow.delta) << "trial " << trial;
    ASSERT_EQ(fast.higher, slow.higher) << "trial " << trial;
    ASSERT_EQ(fast.s, slow.s) << "trial " << trial;
  }
}

TEST(BccDrop, DensityPeaksHandCase) {
  // Values 0, 1, 1.1, 1.2, 5 with dc = 0.15: rho = 0,1,2,1,0.
  const std::vector<float> n = {0.0f, 1.0f, 1.1f, 1.2f, 5.0f};
  const auto dp = density_peaks(n, 0.15f);
  EXPECT_EQ(dp.rho, (std::vector<std::int32_t>{0, 1, 2, 1, 0}));
  EXPECT_EQ(dp.higher[2], -1);                // the density maximum
  EXPECT_FLOAT_EQ(dp.delta[2], 5.0f - 1.1f);  // max distance by convention
  EXPECT_FLOAT_EQ(dp.delta[4], 5.0f - 1.2f);  // nearest denser point is 1.2 (rho 1)
  EXPECT_EQ(dp.s, 2);
}

std::vector<Eigen::Vector3f> ring_with_outliers(std::mt19937& rng, std::size_t inliers,
                                                std::size_t outliers) {
  std::normal_distribution<float> g(0.0f, 0.02f);
  std::vector<Eigen::Vector3f> pts;
  for (std::size_t i = 0; i < inliers; ++i) pts.emplace_back(g(rng), g(rng), 1.0f + g(rng));
  std::uniform_real_distribution<float> far(0.3f, 0.5f);
  for (std::size_t i = 0; i < outliers; ++i) pts.emplace_back(0.0f, 0.0f, 1.0f + far(rng));
  return pts;
}

TEST(BccDrop, PaperModeFollowsAlgorithmOne) {
  std::mt19937 rng(5);
  const auto pts = ring_with_outliers(rng, 500, 20);
  BccDropParams p;
  p.mode = BccMode::Paper;
  p.lambda = 1.5;
  const auto r = bcc_drop(pts, p);
  // Oracle: recompute n, d_c, s by the naive definitions and apply line 16.
  Eigen::Vector3d c;
  const auto n = centroid_distances(pts, &c);
  const float dc = cutoff_distance_naive(n, p.neighbor_fraction);
  const auto dp = density_peaks_naive(n, dc);
  const double radius = p.lambda * static_cast<double>(n[static_cast<std::size_t>(dp.s)]);
  EXPECT_DOUBLE_EQ(r.radius, radius);
  for (std::size_t i = 0; i < pts.size(); ++i) EXPECT_EQ(r.keep[i], n[i] < radius ? 1 : 0);
  for (std::size_t i = 500; i < pts.size(); ++i) EXPECT_EQ(r.keep[i], 0) << "outlier kept";
}

TEST(BccDrop, ClusterModeDropsSeparatedGroupAndKeepsElongatedObject) {
  // A 30 cm long bar (elongated: n spreads continuously) plus a far group of 15 points.
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> along(-0.15f, 0.15f);
  std::normal_distribution<float> g(0.0f, 0.003f);
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < 600; ++i) pts.emplace_back(along(rng), g(rng), 1.0f + g(rng));
  for (int i = 0; i < 15; ++i) pts.emplace_back(0.0f, 0.0f, 1.45f + g(rng));
  BccDropParams p;
  p.mode = BccMode::Cluster;
  const auto r = bcc_drop(pts, p);
  for (int i = 0; i < 600; ++i) EXPECT_EQ(r.keep[static_cast<std::size_t>(i)], 1) << i;
  for (int i = 600; i < 615; ++i) EXPECT_EQ(r.keep[static_cast<std::size_t>(i)], 0) << i;
  // The paper's radial cut trims the bar's ends.
  p.mode = BccMode::Paper;
  const auto rp = bcc_drop(pts, p);
  EXPECT_LT(rp.kept, 600u);
}

TEST(BccDrop, NoneKeepsAllAndEmptyIsEmpty) {
  BccDropParams p;
  p.mode = BccMode::None;
  std::mt19937 rng(1);
  const auto pts = ring_with_outliers(rng, 50, 5);
  EXPECT_EQ(bcc_drop(pts, p).kept, pts.size());
  EXPECT_TRUE(bcc_drop({}, BccDropParams{}).keep.empty());
}

TEST(BccDrop, NormalizeIsMinMax) {
  const std::vector<Eigen::Vector3f> pts = {{0, 1, 2}, {2, 3, 2}, {1, 2, 2}};
  const auto out = normalize_minmax(pts);
  EXPECT_FLOAT_EQ(out[0].x(), 0);
  EXPECT_FLOAT_EQ(out[1].x(), 1);
  EXPECT_FLOAT_EQ(out[2].y(), 0.5f);
  EXPECT_FLOAT_EQ(out[2].z(), 0);  // zero extent
}

TEST(BccDrop, ParamsValidate) {
  BccDropParams p;
  EXPECT_NO_THROW(p.validate());
  p.neighbor_fraction = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.lambda = -1;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  EXPECT_THROW((void)parse_bcc_mode("foo"), std::invalid_argument);
}

}  // namespace
}  // namespace objrecon
