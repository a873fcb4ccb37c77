// Deterministic random numbers for the scene generator: the same seed gives the same numbers
// with every standard library. std::mt19937_64's output sequence is fixed by the C++ standard;
// the standard distributions are not, so the distributions here are our own.
#pragma once

#include <cstdint>
#include <random>

namespace objrecon::synth {

/// splitmix64 finaliser of a ^ (b * golden ratio): derives independent stream seeds.
[[nodiscard]] std::uint64_t mix_seed(std::uint64_t a, std::uint64_t b);

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// 64 uniformly random bits.
  [[nodiscard]] std::uint64_t bits() { return engine_(); }
  /// Uniform in [0, 1), 53 random bits.
  [[nodiscard]] double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  [[nodiscard]] double uniform(double a, double b) { return a + (b - a) * uniform(); }
  /// Uniform integer in [lo, hi] (requires lo <= hi), by multiply-shift of 32 random bits.
  [[nodiscard]] int uniform_int(int lo, int hi);
  /// True with probability p.
  [[nodiscard]] bool bernoulli(double p) { return uniform() < p; }
  /// Standard normal sample: the polar form of the Box-Muller transform (Marsaglia), which
  /// yields two independent samples per accepted pair; the second is kept for the next call.
  [[nodiscard]] double normal();
  /// Fast standard normal sample for per-pixel sensor noise: the inverse normal CDF at the
  /// 2^16 quantile midpoints (k + 0.5) / 65536, picked by 16 random bits (four per draw). A
  /// discretised Gaussian truncated at 4.33 sigma, variance 0.9997.
  [[nodiscard]] double normal_fast();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0;
  bool has_spare_ = false;
  std::uint64_t fast_bits_ = 0;
  int fast_left_ = 0;
};

/// Bernoulli(p) trials in a sequence, drawn as geometric gaps between the successes: one
/// random number per success instead of one per trial (for rare per-pixel events).
class BernoulliSequence {
 public:
  BernoulliSequence(double p, Rng& rng);  ///< p in [0, 1]; throws std::invalid_argument.
  /// The outcome of the next trial.
  [[nodiscard]] bool next() {
    if (gap_ > 0) {
      --gap_;
      return false;
    }
    draw();
    return true;
  }

 private:
  void draw();  ///< Failures before the next success.
  Rng& rng_;
  double log_q_ = 0;  ///< log(1 - p); 0 for p = 0 (no success), -inf for p = 1.
  std::uint64_t gap_ = 0;
};

}  // namespace objrecon::synth
