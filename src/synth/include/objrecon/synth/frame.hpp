// One synthetic RGB-D frame: colour (Lambertian shading of procedural textures), per-pixel
// class labels, exact depth and the depth a sensor model reports, all on the colour grid.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "objrecon/synth/scene.hpp"
#include "objrecon/synth/structured_light.hpp"
#include "objrecon/synth/tof.hpp"

namespace objrecon::synth {

enum class SensorKind { Ideal, Xtion, Kinect2 };
[[nodiscard]] SensorKind parse_sensor(const std::string& s);  ///< "ideal|xtion|kinect2"; throws.
[[nodiscard]] std::string to_string(SensorKind k);

struct SensorParams {
  SensorKind kind = SensorKind::Kinect2;
  StructuredLightParams xtion;  ///< Used when kind == Xtion.
  TofParams kinect2;            ///< Used when kind == Kinect2.
  void validate() const;        ///< Validates the parameters of the chosen model.
};

struct SynthFrame {
  ColorImage color;
  DepthImage depth;     ///< What the sensor reports, registered to colour; metres, 0 = none.
  DepthImage depth_gt;  ///< Exact z of the nearest surface (table, wall and clutter too).
  LabelImage label;     ///< Class id per pixel, 0 = not a labelled object.
  std::vector<ObjectPose> poses;  ///< Labelled objects, by class id (object -> colour camera).
  Intrinsics K;
  Eigen::Isometry3d T_cam_world = Eigen::Isometry3d::Identity();
};

/// Renders frame `index` (< scene.T_cam_world.size()) of `scene` with the core rasteriser.
/// The sensor noise is drawn from a generator seeded from (seed, index) only, so that
/// frames are independent of each other and of the order they are made in. Throws
/// std::invalid_argument for an index out of range or bad parameters.
[[nodiscard]] SynthFrame render_frame(const Scene& scene, std::size_t index, const SensorParams& sensor,
                                      std::uint64_t seed);

/// The scene's objects placed in the camera of frame `index`, ids = object index + 1.
[[nodiscard]] std::vector<RenderObject> camera_objects(const Scene& scene, std::size_t index);

}  // namespace objrecon::synth
