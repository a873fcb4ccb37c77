// Internal: the random looks of the ycb-train layout: materials of furniture and distractors,
// light and camera response.
#pragma once

#include "objrecon/synth/rng.hpp"
#include "objrecon/synth/scene.hpp"

namespace objrecon::synth::detail {

/// A material of random colours and pattern (plain, bands, checker, value noise); `lo`, `hi`
/// bound the brightness (0..255), the pattern period is drawn from [period_lo, period_hi] m.
/// Furniture colours are mostly muted; distractor colours are anything.
[[nodiscard]] Material random_material(Rng& rng, int lo, int hi, double period_lo, double period_hi, bool furniture);

/// Draws Scene::light_world and Scene::lighting: light direction, colour and strength, ambient,
/// exposure and white balance, noise, blur, tone curve, shadows, background.
void random_lighting(Scene& scene, Rng& rng);

}  // namespace objrecon::synth::detail
