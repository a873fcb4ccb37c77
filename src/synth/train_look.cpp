#include "train_look.hpp"

#include <algorithm>
#include <cmath>

namespace objrecon::synth::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

double luminance(Rgb8 c) { return (0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b) / 255.0; }

Rgb8 random_colour(Rng& rng, int lo, int hi) {
  return {static_cast<std::uint8_t>(rng.uniform_int(lo, hi)), static_cast<std::uint8_t>(rng.uniform_int(lo, hi)),
          static_cast<std::uint8_t>(rng.uniform_int(lo, hi))};
}

/// A colour of brightness in [lo, hi] and random saturation, greys and pale ones most often.
Rgb8 furniture_colour(Rng& rng, int lo, int hi) {
  const Rgb8 c = random_colour(rng, lo, hi);
  const double grey = rng.uniform(lo, hi), sat = std::pow(rng.uniform(), 1.7);
  auto f = [&](std::uint8_t x) { return static_cast<std::uint8_t>(std::clamp(grey + sat * (x - grey), 0.0, 255.0)); };
  return {f(c.r), f(c.g), f(c.b)};
}

/// `c` moved by up to +-spread per channel (one shared offset plus a little per channel).
Rgb8 near_colour(Rgb8 c, int spread, Rng& rng) {
  const int common = rng.uniform_int(-spread, spread);
  auto f = [&](int x) { return static_cast<std::uint8_t>(std::clamp(x + common + rng.uniform_int(-8, 8), 0, 255)); };
  return {f(c.r), f(c.g), f(c.b)};
}

}  // namespace

Material random_material(Rng& rng, int lo, int hi, double period_lo, double period_hi, bool furniture) {
  Material m;
  m.base = furniture ? furniture_colour(rng, lo, hi) : random_colour(rng, lo, hi);
  const double p = rng.uniform();
  m.pattern = p < 0.35 ? Pattern::Plain : p < 0.55 ? Pattern::Bands : p < 0.7 ? Pattern::Checker : Pattern::Noise;
  m.accent = rng.bernoulli(0.6) ? near_colour(m.base, 40, rng)
                                : (furniture ? furniture_colour(rng, lo, hi) : random_colour(rng, lo, hi));
  m.period_m = rng.uniform(period_lo, period_hi);
  if (m.pattern == Pattern::Noise) m.period_m *= 0.25;
  m.ir_albedo = 0.15 + 0.75 * luminance(m.base);
  m.specular = rng.bernoulli(0.5) ? rng.uniform(0.0, 0.3) : 0.0;
  m.shininess = rng.uniform(8, 64);
  return m;
}

/// Light colour and camera response.
void random_lighting(Scene& scene, Rng& rng) {
  const double el = rng.uniform(25, 85) * kDeg, az = rng.uniform(0, 2 * kPi);
  scene.light_world = {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
  const double t = rng.uniform();  // warm (t = 0) to cool (t = 1) light
  const Eigen::Vector3d tint = (1 - t) * Eigen::Vector3d(1.0, 0.88, 0.72) + t * Eigen::Vector3d(0.85, 0.93, 1.0);
  Lighting& L = scene.lighting;
  L.light = rng.uniform(0.5, 0.95) * tint;
  L.ambient = rng.uniform(0.2, 0.5) * (0.5 * tint + Eigen::Vector3d::Constant(0.5));
  const double exposure = rng.uniform(0.85, 1.3);
  L.gain = exposure * Eigen::Vector3d(rng.uniform(0.92, 1.08), rng.uniform(0.95, 1.05), rng.uniform(0.92, 1.08));
  L.noise_sigma = rng.uniform(0.5, 4.0);
  L.blur_sigma_px = rng.bernoulli(0.7) ? rng.uniform(0.3, 1.1) : 0.0;
  L.gamma = rng.bernoulli(0.5) ? rng.uniform(0.8, 1.25) : 1.0;
  L.shadow = rng.uniform(0.5, 0.95);
  L.shadow_softness = rng.uniform(0.7, 3.0);
  L.background = random_colour(rng, 10, 120);
}

}  // namespace objrecon::synth::detail
