// The fused view of `objrecon run --fuse` / `objrecon view --fuse`: every object's fused points
// in the world frame (the first camera's), the camera path as a line strip and the current
// camera's frustum. The world frame takes the place of the sensor frame of a per-frame scene,
// so the renderer and the cameras of camera.hpp draw it unchanged.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "objrecon/viz/camera.hpp"
#include "objrecon/viz/scene.hpp"

namespace objrecon::viz {

struct PathStyle {
  Rgb8 path{255, 200, 40};      ///< The camera path.
  Rgb8 frustum{255, 255, 255};  ///< The current camera.
  float frustum_depth_m = 0.08f;  ///< Distance of the frustum's far rectangle from its apex (> 0).
};

/// Line segments of the camera path through the positions of trajectory[0..current] (camera ->
/// world) and the frustum of trajectory[current]: apex at the camera centre, a rectangle of the
/// image corners (width x height, intrinsics K) at frustum_depth_m. Empty for an empty
/// trajectory; `current` is clamped to the last pose.
[[nodiscard]] std::vector<VizLine> camera_path_lines(const std::vector<Eigen::Isometry3d>& trajectory, std::size_t current,
                                                     const Intrinsics& K, int width, int height,
                                                     const PathStyle& style = {});

/// Reads a `run --fuse` output folder: objects.json (ids, class names), objects/<id>.ply (the
/// fused points: position, colour) and trajectory.txt; the intrinsics and image size from the
/// first frame's FID.json. Objects become VizObjects (kept = fused points, instance = object
/// id) and the path runs up to pose `current` (clamped to the last). Throws io::IoError naming
/// the file for a missing or malformed one.
[[nodiscard]] VizScene load_fused_run(const std::filesystem::path& dir, std::size_t current = SIZE_MAX,
                                      const PathStyle& style = {});

/// The camera that frames a fused scene (its points and its path) from behind and above the
/// first camera, looking at the models.
[[nodiscard]] OrbitCamera fused_camera(const VizScene& scene, float aspect = 4.0f / 3.0f);

}  // namespace objrecon::viz
