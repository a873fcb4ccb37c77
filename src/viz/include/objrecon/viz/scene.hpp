// What the viewer and the headless renderer draw for one frame: per-object point layers
// (raw depth, VJTR, BCC-Drop, dropped outliers), labels, the input image and stage timings.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "objrecon/core/reconstruct.hpp"
#include "objrecon/core/types.hpp"

namespace objrecon::viz {

struct VizObject {
  std::uint16_t id = 0;  ///< 1-based instance id.
  int class_id = 0;
  std::string label;                  ///< Class name, or "#id" when unknown.
  std::vector<ObjectPoint> kept;      ///< BCC-Drop's P_in (the final points).
  std::vector<ObjectPoint> dropped;   ///< BCC-Drop's P_out (empty when not known).
  std::vector<ObjectPoint> raw;       ///< Raw depth of the mask pixels (empty when not known).
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();  ///< Of `kept`, camera frame, metres.
};

/// A line segment, in the frame of the points (the sensor's, or the world of a fused scene).
struct VizLine {
  Eigen::Vector3f a = Eigen::Vector3f::Zero(), b = Eigen::Vector3f::Zero();
  Rgb8 color{255, 255, 255};
};

struct VizScene {
  std::string frame_id;
  ColorImage image;           ///< Input colour image (may be empty).
  Intrinsics intrinsics;      ///< Of `image`; fx = 0 when unknown.
  std::vector<VizObject> objects;
  LabelImage masks;           ///< Instance id per pixel of `image` (0 = none; may be empty).
  /// Overlay lines, e.g. {"vjtr", 3.2} in milliseconds, in display order.
  std::vector<std::pair<std::string, double>> timings_ms;
  std::vector<VizLine> lines;  ///< Drawn with the points (depth-tested), 1 px wide: camera path, frustum.
  [[nodiscard]] std::size_t point_count() const;
};

/// Centroid of a point set (zero for an empty one).
[[nodiscard]] Eigen::Vector3f centroid_of(const std::vector<ObjectPoint>& pts);

/// Splat edge (metres) that closes the surfaces of the kept points: 2.6 pixel footprints at their
/// median depth (the stride lattice leaves about 2.2 px between points); `fallback` without
/// intrinsics or points.
[[nodiscard]] float point_size_for(const VizScene& scene, float fallback = 0.005f);

/// The input image with every instance mask of `scene.masks` tinted in its instance colour and
/// outlined; the image itself when there are no masks of its size.
[[nodiscard]] ColorImage masks_over_image(const VizScene& scene);

/// Builds a scene from a live reconstruction. Raw points are the mask pixels with valid depth,
/// every `raw_stride`-th pixel in each direction (>= 1; throws std::invalid_argument).
[[nodiscard]] VizScene scene_from_reconstruction(const Frame& frame, const FrameReconstruction& rec,
                                                 int raw_stride = 2);

/// Loads one frame of an `objrecon run` output folder: DIR/FID.ply (points, split by instance)
/// and DIR/FID.json (class names, stage_ms), and DIR/FID-instances.png (the masks) when present. Raw and dropped points are not stored there, so
/// those layers stay empty. Throws io::IoError naming the file.
[[nodiscard]] VizScene load_recon_frame(const std::filesystem::path& dir, const Frame& frame);

}  // namespace objrecon::viz
