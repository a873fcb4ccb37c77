// Virtual cameras for the views: the sensor's own (front), from above (top), 3/4 (orbit), and
// the interactive orbit/pan/zoom camera of the viewer.
//
// World frame = the sensor's camera frame turned to OpenGL's convention: (x, -y, -z), so the
// sensor sits at the origin looking down -Z with +Y up.
#pragma once

#include <Eigen/Core>
#include <string>

#include "objrecon/viz/scene.hpp"

namespace objrecon::viz {

enum class ViewKind { Front, Top, Orbit };
[[nodiscard]] ViewKind parse_view_kind(const std::string& s);  ///< "front|top|orbit"; throws.

/// Sensor camera frame (metres) -> world frame above.
[[nodiscard]] inline Eigen::Vector3f to_world(const Eigen::Vector3f& p) { return {p.x(), -p.y(), -p.z()}; }

struct OrbitCamera {
  Eigen::Vector3f target = Eigen::Vector3f(0, 0, -1);  ///< World frame, metres.
  float yaw_deg = 0;     ///< About +Y; 0 = looking down -Z.
  float pitch_deg = 0;   ///< Elevation above the target, degrees, within (-89.5, 89.5).
  float distance = 1;    ///< Eye to target, metres, > 0.
  float fov_y_deg = 45;  ///< Vertical field of view.
  [[nodiscard]] Eigen::Vector3f eye() const;
  [[nodiscard]] Eigen::Matrix4f view() const;
  /// Mouse controls: drag angles (degrees), pan in screen units of the distance, zoom factor.
  void rotate(float dyaw_deg, float dpitch_deg);
  void pan(float dx, float dy);
  void zoom(float factor);
};

/// Column-major OpenGL matrices.
[[nodiscard]] Eigen::Matrix4f perspective(float fov_y_deg, float aspect, float z_near, float z_far);
[[nodiscard]] Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                                      const Eigen::Vector3f& up);

/// The camera that frames every kept point of `scene` from the given side. Front uses the
/// sensor's vertical field of view when the intrinsics are known. `aspect` (width / height of
/// the view, > 0) narrows the fit for tall views. An empty scene looks at 1 m.
[[nodiscard]] OrbitCamera camera_for(ViewKind kind, const VizScene& scene, float aspect = 4.0f / 3.0f);

}  // namespace objrecon::viz
