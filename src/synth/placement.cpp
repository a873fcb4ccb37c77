#include "placement.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace objrecon::synth::detail {
namespace {

Eigen::Vector2d axis(double yaw, int k) {
  return k == 0 ? Eigen::Vector2d(std::cos(yaw), std::sin(yaw)) : Eigen::Vector2d(-std::sin(yaw), std::cos(yaw));
}

/// Half-length of the projection of footprint f onto the unit axis n.
double projected_radius(const Footprint& f, const Eigen::Vector2d& n) {
  if (f.circle) return f.radius;
  return f.half.x() * std::abs(axis(f.yaw, 0).dot(n)) + f.half.y() * std::abs(axis(f.yaw, 1).dot(n));
}

bool circle_rect(const Footprint& c, const Footprint& r, double gap) {
  const Eigen::Vector2d d = c.centre - r.centre;
  const Eigen::Vector2d local(axis(r.yaw, 0).dot(d), axis(r.yaw, 1).dot(d));
  const Eigen::Vector2d hx = r.half.array() + 0.5 * gap;
  const Eigen::Vector2d clamped(std::clamp(local.x(), -hx.x(), hx.x()), std::clamp(local.y(), -hx.y(), hx.y()));
  return (local - clamped).norm() < c.radius + 0.5 * gap;
}

}  // namespace

bool overlap(const Footprint& a, const Footprint& b, double gap) {
  if ((a.centre - b.centre).norm() >= a.bounding_radius() + b.bounding_radius() + gap) return false;
  if (a.circle && b.circle) return (a.centre - b.centre).norm() < a.radius + b.radius + gap;
  if (a.circle) return circle_rect(a, b, gap);
  if (b.circle) return circle_rect(b, a, gap);
  const std::array<Eigen::Vector2d, 4> axes{axis(a.yaw, 0), axis(a.yaw, 1), axis(b.yaw, 0), axis(b.yaw, 1)};
  const Eigen::Vector2d d = b.centre - a.centre;
  for (const auto& n : axes) {
    if (std::abs(d.dot(n)) >= projected_radius(a, n) + projected_radius(b, n) + gap) return false;  // separating axis
  }
  return true;
}

double touching_distance(const Footprint& a, Footprint b, const Eigen::Vector2d& dir, double gap) {
  double lo = 0, hi = a.bounding_radius() + b.bounding_radius() + gap + 1e-4;
  while (hi - lo > 1e-5) {
    const double mid = 0.5 * (lo + hi);
    b.centre = a.centre + mid * dir;
    (overlap(a, b, gap) ? lo : hi) = mid;
  }
  return hi;
}

}  // namespace objrecon::synth::detail
