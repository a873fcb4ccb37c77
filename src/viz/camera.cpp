#include "objrecon/viz/camera.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace objrecon::viz {

namespace {

constexpr float kPi = 3.14159265358979f;
float rad(float deg) { return deg * kPi / 180.0f; }

}  // namespace

ViewKind parse_view_kind(const std::string& s) {
  if (s == "front") return ViewKind::Front;
  if (s == "top") return ViewKind::Top;
  if (s == "orbit") return ViewKind::Orbit;
  throw std::invalid_argument("unknown view '" + s + "' (expected front, top or orbit)");
}

Eigen::Vector3f OrbitCamera::eye() const {
  const float y = rad(yaw_deg), p = rad(pitch_deg);
  return target + distance * Eigen::Vector3f(std::cos(p) * std::sin(y), std::sin(p), std::cos(p) * std::cos(y));
}

Eigen::Matrix4f OrbitCamera::view() const { return look_at(eye(), target, Eigen::Vector3f(0, 1, 0)); }

void OrbitCamera::rotate(float dyaw_deg, float dpitch_deg) {
  yaw_deg = std::fmod(yaw_deg + dyaw_deg, 360.0f);
  pitch_deg = std::clamp(pitch_deg + dpitch_deg, -89.0f, 89.0f);
}

void OrbitCamera::pan(float dx, float dy) {
  const Eigen::Matrix4f v = view();
  const Eigen::Vector3f right = v.block<1, 3>(0, 0).transpose();
  const Eigen::Vector3f up = v.block<1, 3>(1, 0).transpose();
  target += distance * (dx * right + dy * up);
}

void OrbitCamera::zoom(float factor) {
  if (factor > 0 && std::isfinite(factor)) distance = std::clamp(distance * factor, 0.01f, 100.0f);
}

Eigen::Matrix4f perspective(float fov_y_deg, float aspect, float z_near, float z_far) {
  const float f = 1.0f / std::tan(rad(fov_y_deg) / 2);
  Eigen::Matrix4f m = Eigen::Matrix4f::Zero();
  m(0, 0) = f / aspect;
  m(1, 1) = f;
  m(2, 2) = (z_far + z_near) / (z_near - z_far);
  m(2, 3) = 2 * z_far * z_near / (z_near - z_far);
  m(3, 2) = -1;
  return m;
}

Eigen::Matrix4f look_at(const Eigen::Vector3f& eye, const Eigen::Vector3f& target, const Eigen::Vector3f& up) {
  const Eigen::Vector3f f = (target - eye).normalized();
  const Eigen::Vector3f s = f.cross(up).normalized();
  const Eigen::Vector3f u = s.cross(f);
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m;
}

OrbitCamera camera_for(ViewKind kind, const VizScene& scene, float aspect) {
  if (!(aspect > 0) || !std::isfinite(aspect)) throw std::invalid_argument("camera_for: aspect must be > 0");
  std::vector<Eigen::Vector3f> pts;
  for (const auto& o : scene.objects)
    for (const auto& p : o.kept) pts.push_back(to_world(p.p));
  OrbitCamera c;
  if (scene.intrinsics.fy > 0 && scene.image.height > 0)
    c.fov_y_deg = 2.0f * std::atan(0.5f * static_cast<float>(scene.image.height) /
                                   static_cast<float>(scene.intrinsics.fy)) * 180.0f / kPi;
  if (pts.empty()) return c;
  // Robust framing: the per-axis median as the centre, the 95th percentile distance as the
  // radius, so that one stray far-away segment does not shrink the objects to a dot.
  std::vector<float> a(pts.size());
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < pts.size(); ++i) a[i] = pts[i][k];
    std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(a.size() / 2), a.end());
    c.target[k] = a[a.size() / 2];
  }
  for (std::size_t i = 0; i < pts.size(); ++i) a[i] = (pts[i] - c.target).norm();
  const auto q = static_cast<std::ptrdiff_t>((a.size() - 1) * 95 / 100);
  std::nth_element(a.begin(), a.begin() + q, a.end());
  const float r = std::max(a[static_cast<std::size_t>(q)], 0.05f);
  const float half_y = rad(c.fov_y_deg) / 2;
  const float half = std::min(half_y, std::atan(std::tan(half_y) * aspect));
  const float fit = 1.15f * r / std::sin(half);
  switch (kind) {
    case ViewKind::Front:  // The sensor's own viewpoint: eye at the origin.
      c.distance = c.target.norm();
      c.yaw_deg = std::atan2(-c.target.x(), -c.target.z()) * 180.0f / kPi;
      c.pitch_deg = std::asin(std::clamp(-c.target.y() / c.distance, -1.0f, 1.0f)) * 180.0f / kPi;
      break;
    case ViewKind::Top:
      c.pitch_deg = 89.0f;
      c.distance = fit;
      break;
    case ViewKind::Orbit:
      c.yaw_deg = 35.0f;
      c.pitch_deg = 30.0f;
      c.distance = fit;
      break;
  }
  return c;
}

}  // namespace objrecon::viz
