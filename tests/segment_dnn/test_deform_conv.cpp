// DCNv2 im2col + GEMM against a direct per-output loop (double precision, zero-padded bilinear).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "objrecon/segment_dnn/deform_conv.hpp"

namespace sd = objrecon::segment_dnn;

namespace {

/// Direct definition: y[o, oy, ox] = b[o] + sum_{c, ky, kx} w[o, c, ky, kx] * m * x_c(p + d).
std::vector<double> naive(const sd::DeformConvShape& s, const std::vector<float>& x, const std::vector<float>& om,
                          const std::vector<float>& w, const std::vector<float>& b) {
  const int Ho = s.out_height(), Wo = s.out_width(), K = s.taps(), L = Ho * Wo;
  auto px = [&](int c, int yy, int xx) -> double {
    if (yy < 0 || xx < 0 || yy >= s.height || xx >= s.width) return 0.0;
    return x[(static_cast<std::size_t>(c) * s.height + yy) * s.width + xx];
  };
  auto sample = [&](int c, double y, double xv) {
    const int y0 = static_cast<int>(std::floor(y)), x0 = static_cast<int>(std::floor(xv));
    const double ly = y - y0, lx = xv - x0;
    return (1 - ly) * (1 - lx) * px(c, y0, x0) + (1 - ly) * lx * px(c, y0, x0 + 1) + ly * (1 - lx) * px(c, y0 + 1, x0) +
           ly * lx * px(c, y0 + 1, x0 + 1);
  };
  std::vector<double> out(static_cast<std::size_t>(s.out_channels) * L);
  for (int o = 0; o < s.out_channels; ++o) {
    for (int oy = 0; oy < Ho; ++oy) {
      for (int ox = 0; ox < Wo; ++ox) {
        const int l = oy * Wo + ox;
        double acc = b.empty() ? 0.0 : b[static_cast<std::size_t>(o)];
        for (int c = 0; c < s.in_channels; ++c) {
          for (int k = 0; k < K; ++k) {
            const int ky = k / s.kernel_w, kx = k % s.kernel_w;
            const double dy = om[static_cast<std::size_t>(2 * k) * L + l], dx = om[static_cast<std::size_t>(2 * k + 1) * L + l];
            const double m = 1.0 / (1.0 + std::exp(-static_cast<double>(om[static_cast<std::size_t>(2 * K + k) * L + l])));
            const double y = oy * s.stride - s.padding + ky * s.dilation + dy;
            const double xx = ox * s.stride - s.padding + kx * s.dilation + dx;
            acc += w[((static_cast<std::size_t>(o) * s.in_channels + c) * K) + k] * m * sample(c, y, xx);
          }
        }
        out[static_cast<std::size_t>(o) * L + l] = acc;
      }
    }
  }
  return out;
}

void check_against_naive(const sd::DeformConvShape& s, float offset_scale, unsigned seed, bool with_bias) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> n(0.0f, 1.0f);
  const int L = s.out_height() * s.out_width();
  std::vector<float> x(static_cast<std::size_t>(s.in_channels) * s.height * s.width), om(static_cast<std::size_t>(3 * s.taps()) * L),
      w(static_cast<std::size_t>(s.out_channels) * s.in_channels * s.taps()), b;
  for (auto& v : x) v = n(rng);
  for (std::size_t i = 0; i < om.size(); ++i) om[i] = n(rng) * (i < static_cast<std::size_t>(2 * s.taps()) * L ? offset_scale : 1.0f);
  for (auto& v : w) v = n(rng);
  if (with_bias) {
    b.resize(static_cast<std::size_t>(s.out_channels));
    for (auto& v : b) v = n(rng);
  }
  std::vector<float> y(static_cast<std::size_t>(s.out_channels) * L, -1.0f);
  sd::deform_conv2d(s, x.data(), om.data(), w.data(), with_bias ? b.data() : nullptr, y.data());
  const auto ref = naive(s, x, om, w, b);
  for (std::size_t i = 0; i < y.size(); ++i) ASSERT_NEAR(y[i], ref[i], 1e-4 * (1.0 + std::abs(ref[i]))) << i;
  // Split into position ranges (as the OpenCV layer does): the same numbers up to GEMM rounding.
  std::vector<float> y2(y.size(), -1.0f), scratch;
  for (int first = 0; first < L; first += 7)
    sd::deform_conv2d(s, x.data(), om.data(), w.data(), with_bias ? b.data() : nullptr, y2.data(), first, first + 7, scratch);
  for (std::size_t i = 0; i < y.size(); ++i) ASSERT_NEAR(y2[i], y[i], 1e-5 * (1.0 + std::abs(y[i]))) << i;
}

}  // namespace

TEST(DeformConv, ZeroOffsetsAndFullMaskIsAPlainConvolution) {
  // 1 channel 3 x 3 input 1..9, 3 x 3 kernel of ones, padding 1; mask logit +inf ~ 1 (use 30).
  sd::DeformConvShape s{1, 3, 3, 1, 3, 3, 1, 1, 1};
  std::vector<float> x{1, 2, 3, 4, 5, 6, 7, 8, 9}, om(27 * 9, 0.0f), w(9, 1.0f);
  for (int k = 0; k < 9; ++k)
    for (int l = 0; l < 9; ++l) om[static_cast<std::size_t>(18 + k) * 9 + l] = 30.0f;
  std::vector<float> y(9);
  sd::deform_conv2d(s, x.data(), om.data(), w.data(), nullptr, y.data());
  // Centre: sum 1..9 = 45; corner (0, 0): 1 + 2 + 4 + 5 = 12; edge (0, 1): 1+2+3+4+5+6 = 21.
  EXPECT_NEAR(y[4], 45.0f, 1e-4f);
  EXPECT_NEAR(y[0], 12.0f, 1e-4f);
  EXPECT_NEAR(y[1], 21.0f, 1e-4f);
}

TEST(DeformConv, HalfPixelOffsetAndMask) {
  // 1 x 1 kernel, one channel, x = [0, 10] (1 x 2): dx = 0.5 samples the middle = 5, mask logit 0 -> 0.5.
  sd::DeformConvShape s{1, 1, 2, 1, 1, 1, 1, 0, 1};
  std::vector<float> x{0.0f, 10.0f}, om{0.0f, 0.0f, 0.5f, 0.5f, 0.0f, 0.0f}, w{2.0f}, b{1.0f};
  std::vector<float> y(2);
  sd::deform_conv2d(s, x.data(), om.data(), w.data(), b.data(), y.data());
  EXPECT_NEAR(y[0], 1.0f + 2.0f * 0.5f * 5.0f, 1e-5f);
  // Position 1 samples x = 1.5: between 10 and the zero outside -> 5.
  EXPECT_NEAR(y[1], 1.0f + 2.0f * 0.5f * 5.0f, 1e-5f);
}

TEST(DeformConv, MatchesTheDirectLoop) {
  check_against_naive({3, 7, 9, 4, 3, 3, 1, 1, 1}, 2.5f, 1, true);
  check_against_naive({5, 8, 6, 3, 3, 3, 2, 1, 1}, 3.0f, 2, true);   // stride 2
  check_against_naive({2, 9, 9, 2, 3, 3, 1, 2, 2}, 1.5f, 3, false);  // dilation 2
  check_against_naive({4, 5, 11, 6, 3, 3, 1, 1, 1}, 8.0f, 4, true);  // most taps outside
}

TEST(DeformConv, ValidatesTheShape) {
  sd::DeformConvShape s{1, 2, 2, 1, 3, 3, 1, 0, 1};  // 2 x 2 input, 3 x 3 kernel, no padding: empty
  EXPECT_THROW(s.validate(), std::invalid_argument);
  s = {1, 4, 4, 1, 3, 3, 0, 1, 1};
  EXPECT_THROW(s.validate(), std::invalid_argument);
}
