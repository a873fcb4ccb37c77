#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "objrecon/synth/rng.hpp"
#include "synth/synth_fixtures.hpp"

using objrecon::synth::BernoulliSequence;
using objrecon::synth::mix_seed;
using objrecon::synth::Rng;
using objrecon::testing::moments;

TEST(SynthRng, EngineIsTheStandardMt19937_64) {
  Rng rng(5489);  // the default seed; the standard fixes the 10000th output
  std::uint64_t x = 0;
  for (int i = 0; i < 10000; ++i) x = rng.bits();
  EXPECT_EQ(x, 9981545732273789042ULL);
}

TEST(SynthRng, SameSeedSameNumbersOtherSeedOthers) {
  Rng a(42), b(42), c(43);
  int same_c = 0;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    same_c += x == c.normal();
  }
  EXPECT_EQ(same_c, 0);
  EXPECT_NE(mix_seed(1, 2), mix_seed(2, 1));
  EXPECT_NE(mix_seed(1, 2), mix_seed(1, 3));
}

TEST(SynthRng, UniformAndIntegerRanges) {
  Rng rng(7);
  std::vector<int> count(7, 0);
  double sum = 0;
  const int n = 70000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    const int k = rng.uniform_int(-3, 3);
    ASSERT_GE(k, -3);
    ASSERT_LE(k, 3);
    ++count[k + 3];
  }
  EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
  for (int c : count) EXPECT_NEAR(c, n / 7.0, 5 * std::sqrt(n / 7.0));  // every value, equally often
}

TEST(SynthRng, NormalSamplersHaveUnitGaussianMoments) {
  for (const bool fast : {false, true}) {
    Rng rng(11);
    std::vector<double> x(200000);
    double max_abs = 0;
    for (double& v : x) {
      v = fast ? rng.normal_fast() : rng.normal();
      max_abs = std::max(max_abs, std::abs(v));
    }
    const auto m = moments(x);
    EXPECT_NEAR(m.mean, 0.0, 4 / std::sqrt(m.n)) << "fast=" << fast;
    EXPECT_NEAR(m.sd, 1.0, 0.01) << "fast=" << fast;
    double k4 = 0, within1 = 0;
    for (double v : x) k4 += std::pow((v - m.mean) / m.sd, 4), within1 += std::abs(v) < 1;
    EXPECT_NEAR(k4 / m.n, 3.0, 0.1) << "kurtosis, fast=" << fast;
    EXPECT_NEAR(within1 / m.n, 0.682689, 0.005) << "fast=" << fast;
    if (fast) {
      EXPECT_LE(max_abs, 4.34);  // the table's last quantile
    }
  }
}

TEST(SynthRng, BernoulliSequenceHasTheRequestedRate) {
  Rng rng(3);
  for (const double p : {0.0, 0.003, 0.2, 1.0}) {
    BernoulliSequence seq(p, rng);
    const int n = 400000;
    int hits = 0;
    for (int i = 0; i < n; ++i) hits += seq.next();
    EXPECT_NEAR(hits, p * n, 5 * std::sqrt(n * p * (1 - p)) + 1e-9) << "p=" << p;
  }
  EXPECT_THROW(BernoulliSequence(1.5, rng), std::invalid_argument);
}
