#include "objrecon/synth/rng.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace objrecon::synth {

std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b) {
  std::uint64_t x = a ^ (b * 0x9e3779b97f4a7c15ULL);
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

namespace {

constexpr int kTableBits = 16;
constexpr std::size_t kTableSize = std::size_t{1} << kTableBits;

/// Phi^-1((k + 0.5) / 2^16) for every k, by Newton's method on Phi(x) = erfc(-x / sqrt 2) / 2,
/// each entry started from its neighbour. Built once; immutable afterwards.
const std::array<float, kTableSize>& normal_table() {
  static const std::array<float, kTableSize> table = [] {
    std::array<float, kTableSize> t{};
    const double inv_sqrt2 = 0.70710678118654752440, inv_sqrt2pi = 0.39894228040143267794;
    double x = 0;
    for (std::size_t k = kTableSize / 2; k < kTableSize; ++k) {
      const double p = (static_cast<double>(k) + 0.5) / static_cast<double>(kTableSize);
      for (int it = 0; it < 100; ++it) {
        const double step = (0.5 * std::erfc(-x * inv_sqrt2) - p) / (inv_sqrt2pi * std::exp(-0.5 * x * x));
        x -= step;
        if (std::abs(step) < 1e-13) break;
      }
      t[k] = static_cast<float>(x);
      t[kTableSize - 1 - k] = static_cast<float>(-x);  // symmetric
    }
    return t;
  }();
  return table;
}

}  // namespace

double Rng::normal_fast() {
  if (fast_left_ == 0) {
    fast_bits_ = engine_();
    fast_left_ = 64 / kTableBits;
  }
  const std::size_t k = static_cast<std::size_t>(fast_bits_ & (kTableSize - 1));
  fast_bits_ >>= kTableBits;
  --fast_left_;
  return normal_table()[k];
}

BernoulliSequence::BernoulliSequence(double p, Rng& rng) : rng_(rng) {
  if (!(p >= 0 && p <= 1)) throw std::invalid_argument("BernoulliSequence: p must be in [0, 1]");
  log_q_ = p == 1 ? -std::numeric_limits<double>::infinity() : std::log1p(-p);
  draw();
}

void BernoulliSequence::draw() {
  if (log_q_ == 0) {  // p = 0: never
    gap_ = std::numeric_limits<std::uint64_t>::max();
    return;
  }
  // P(gap >= k) = (1 - p)^k: gap = floor(log(U) / log(1 - p)), U in (0, 1].
  const double g = std::floor(std::log(1.0 - rng_.uniform()) / log_q_);
  gap_ = g >= 1.8e19 ? std::numeric_limits<std::uint64_t>::max() : static_cast<std::uint64_t>(g);
}

int Rng::uniform_int(int lo, int hi) {
  const auto span = static_cast<std::uint64_t>(static_cast<std::int64_t>(hi) - lo + 1);
  const std::uint64_t r = ((engine_() >> 32) * span) >> 32;
  return static_cast<int>(static_cast<std::int64_t>(lo) + static_cast<std::int64_t>(r));
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double x = 0, y = 0, s = 0;
  do {
    x = 2.0 * uniform() - 1.0;
    y = 2.0 * uniform() - 1.0;
    s = x * x + y * y;
  } while (s >= 1.0 || s == 0.0);
  const double f = std::sqrt(-2.0 * std::log(s) / s);
  spare_ = y * f;
  has_spare_ = true;
  return x * f;
}

}  // namespace objrecon::synth
