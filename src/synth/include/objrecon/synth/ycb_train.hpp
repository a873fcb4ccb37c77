// The `ycb-train` layout: training scenes for instance segmentation out of the textured YCB
// models. Every layout is new: a random subset of the classes in stable resting poses on a
// table, touching (sometimes stacked on) each other, distractor shapes (label 0), random
// table / floor / wall materials, light and camera response, and camera poses at YCB-Video
// distances and elevations. Layout L is built from (seed, L) alone.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "objrecon/synth/scene.hpp"
#include "objrecon/synth/textured_models.hpp"

namespace objrecon::synth {

struct TrainLayoutParams {
  std::filesystem::path models_dir;  ///< Textured models folder (<class>/textured.obj), required.
  int frames = 100;                  ///< Frames in all, >= 1.
  std::uint64_t seed = 1;
  int frames_per_layout = 1;         ///< Camera poses per layout, >= 1 (each frame its own layout by default).
  /// Labelled objects per layout, 1 <= min <= max (at most the number of models). Layout L
  /// always holds class (L + offset(seed)) mod N plus a uniform pick of the others, so every
  /// N consecutive layouts show every class and all classes are equally frequent.
  int objects_min = 3, objects_max = 8;
  int distractors_min = 0, distractors_max = 4;  ///< Built-in shapes with label 0, 0 <= min <= max <= 20.
  double stack_share = 0.2;          ///< Chance that an object is tried on top of a flat-topped one, [0, 1].
  /// Chance that an object stands upright (the resting pose nearest to its object frame's +z
  /// up, as most YCB-Video objects stand) instead of a pose drawn by landing frequency, [0, 1].
  double upright_share = 0.5;
  double distance_min_m = 0.65, distance_max_m = 1.35;   ///< Camera to the look-at point, metres.
  double elevation_min_deg = 20, elevation_max_deg = 60;  ///< Camera above the table plane, degrees.
  Intrinsics K = ycbv_intrinsics();
  int width = 640, height = 480;
  void validate() const;  ///< Throws std::invalid_argument naming the field.
};

/// Layouts needed for params.frames frames.
[[nodiscard]] std::size_t train_layouts(const TrainLayoutParams& params);

/// Layout `layout` (0-based) as a Scene with Shading::BlinnPhong and frames_per_layout camera
/// poses (the last layout may need fewer). Labelled objects come first (class_id = the
/// model's), then distractors, table, floor and wall. Objects refer to `models` (mesh copies,
/// shared textures). Throws std::invalid_argument for bad params or too few models.
[[nodiscard]] Scene build_train_scene(const std::vector<TexturedModel>& models, const TrainLayoutParams& params,
                                      std::size_t layout);

}  // namespace objrecon::synth
