// The `office` layout: a room with a floor, two walls, a desk on legs or side panels, a low
// open shelf, an office chair, and labelled objects (textured YCB models and built-in shapes)
// standing on the desk top, on the shelf boards and on the floor. Every movable object on a
// support is labelled; the furniture is not. One room per seed, seen from `frames` camera
// poses in front of the desk (Kinect v1 / TUM intrinsics by default).
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "objrecon/synth/scene.hpp"
#include "objrecon/synth/textured_models.hpp"

namespace objrecon::synth {

struct OfficeParams {
  std::filesystem::path models_dir;  ///< Textured models folder (<class>/textured.obj), required.
  int frames = 3;                    ///< Camera poses of the room, >= 1.
  std::uint64_t seed = 1;
  int desk_objects_min = 3, desk_objects_max = 6;    ///< Objects on the desk top.
  int shelf_objects_min = 1, shelf_objects_max = 3;  ///< Objects on the shelf boards.
  int floor_objects_min = 1, floor_objects_max = 2;  ///< Objects on the floor.
  double builtin_share = 0.35;  ///< Chance that an object is a built-in shape instead of a YCB model, [0, 1].
  double distance_min_m = 1.3, distance_max_m = 1.8;     ///< Camera to the look-at point, metres.
  double elevation_min_deg = 28, elevation_max_deg = 42;  ///< Camera above the horizontal, degrees.
  Intrinsics K{525.0, 525.0, 319.5, 239.5};  ///< TUM RGB-D default (Kinect v1).
  int width = 640, height = 480;
  void validate() const;  ///< Throws std::invalid_argument naming the field.
};

/// The room of params.seed as a Scene (Shading::BlinnPhong): labelled objects first, class ids
/// 1..n by sorted class name (YCB folder names, then "shape_NN_kind" for built-in shapes), then
/// the furniture (kinds "desk", "shelf", "chair", "floor", "wall"). Objects refer to `models`
/// (mesh copies, shared textures). Throws std::invalid_argument for bad params or no models.
[[nodiscard]] Scene build_office_scene(const std::vector<TexturedModel>& models, const OfficeParams& params);

}  // namespace objrecon::synth
