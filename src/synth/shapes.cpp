#include "objrecon/synth/shapes.hpp"

#include <cmath>
#include <stdexcept>

namespace objrecon::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

void require_positive(double v, const char* what) {
  if (!(v > 0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("shape: ") + what + " must be positive and finite, got " +
                                std::to_string(v));
  }
}

/// Points of an arc r = r0 + dr * sin(t), z = z0 + dz * (1 - cos(t)), t in (t0, t1], n steps.
void append_arc(std::vector<Eigen::Vector2d>& p, double r0, double dr, double z0, double dz, int n) {
  for (int i = 1; i <= n; ++i) {
    const double t = 0.5 * kPi * i / n;
    p.emplace_back(r0 + dr * std::sin(t), z0 + dz * (1 - std::cos(t)));
  }
}

}  // namespace

std::string to_string(ShapeKind k) {
  switch (k) {
    case ShapeKind::Box:
      return "box";
    case ShapeKind::Bottle:
      return "bottle";
    case ShapeKind::Barrel:
      return "barrel";
    case ShapeKind::Can:
      return "can";
    case ShapeKind::Bowl:
      return "bowl";
  }
  return "unknown";
}

TriangleMesh lathe(const std::vector<Eigen::Vector2d>& profile, int segments) {
  if (segments < 3) throw std::invalid_argument("lathe: segments must be >= 3");
  const int n = static_cast<int>(profile.size());
  if (n < 3) throw std::invalid_argument("lathe: the profile needs at least 3 points");
  if (profile.front().x() != 0 || profile.back().x() != 0) {
    throw std::invalid_argument("lathe: the profile must start and end on the axis (r = 0)");
  }
  for (int i = 1; i + 1 < n; ++i) {
    if (!(profile[i].x() > 0) || !profile[i].allFinite()) {
      throw std::invalid_argument("lathe: inner profile point " + std::to_string(i) + " must have r > 0");
    }
  }
  TriangleMesh m;
  std::vector<int> first(n);  // first vertex of each profile ring
  for (int i = 0; i < n; ++i) {
    first[i] = static_cast<int>(m.vertices.size());
    const double r = profile[i].x(), z = profile[i].y();
    if (r == 0) {
      m.vertices.emplace_back(0.0f, 0.0f, static_cast<float>(z));
      continue;
    }
    for (int j = 0; j < segments; ++j) {
      const double a = 2 * kPi * j / segments;
      m.vertices.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)),
                              static_cast<float>(z));
    }
  }
  auto idx = [&](int i, int j) { return profile[i].x() == 0 ? first[i] : first[i] + j % segments; };
  for (int i = 0; i + 1 < n; ++i) {
    const bool pole0 = profile[i].x() == 0, pole1 = profile[i + 1].x() == 0;
    for (int j = 0; j < segments; ++j) {
      const int a = idx(i, j), b = idx(i, j + 1), c = idx(i + 1, j + 1), d = idx(i + 1, j);
      if (!pole1) m.faces.emplace_back(a, c, d);
      if (!pole0) m.faces.emplace_back(a, b, c);
    }
  }
  return m;
}

TriangleMesh make_box(double sx, double sy, double sz) {
  require_positive(sx, "box width");
  require_positive(sy, "box depth");
  require_positive(sz, "box height");
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back(static_cast<float>((i & 1 ? 0.5 : -0.5) * sx),
                            static_cast<float>((i & 2 ? 0.5 : -0.5) * sy), static_cast<float>(i & 4 ? sz : 0.0));
  }
  // Corner bit 0 = +x, bit 1 = +y, bit 2 = +z; each quad is CCW seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.faces.emplace_back(q[0], q[1], q[2]);
    m.faces.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

TriangleMesh make_quad(double sx, double sy) {
  require_positive(sx, "quad width");
  require_positive(sy, "quad depth");
  TriangleMesh m;
  const auto hx = static_cast<float>(0.5 * sx), hy = static_cast<float>(0.5 * sy);
  m.vertices = {{-hx, -hy, 0}, {hx, -hy, 0}, {hx, hy, 0}, {-hx, hy, 0}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TriangleMesh make_can(double radius, double height, int segments) {
  require_positive(radius, "can radius");
  require_positive(height, "can height");
  const double e = std::min(0.003, 0.1 * std::min(radius, height));
  return lathe({{0, 0}, {radius - e, 0}, {radius, e}, {radius, height - e}, {radius - e, height}, {0, height}},
               segments);
}

TriangleMesh make_bottle(double radius, double height, int segments) {
  require_positive(radius, "bottle radius");
  require_positive(height, "bottle height");
  const double e = std::min(0.003, 0.1 * radius), neck = 0.38 * radius, cap = 0.44 * radius;
  std::vector<Eigen::Vector2d> p{{0, 0}, {radius - e, 0}, {radius, e}, {radius, 0.62 * height}};
  // Shoulder: from (radius, 0.62 h) inward and up to (neck, 0.80 h).
  for (int i = 1; i <= 6; ++i) {
    const double t = 0.5 * kPi * i / 6;
    p.emplace_back(neck + (radius - neck) * std::cos(t), 0.62 * height + 0.18 * height * std::sin(t));
  }
  p.emplace_back(neck, 0.88 * height);
  p.emplace_back(cap, 0.88 * height);
  p.emplace_back(cap, height);
  p.emplace_back(0, height);
  return lathe(p, segments);
}

TriangleMesh make_barrel(double radius, double height, int segments) {
  require_positive(radius, "barrel radius");
  require_positive(height, "barrel height");
  std::vector<Eigen::Vector2d> p{{0, 0}};
  const int steps = 12;
  for (int i = 0; i <= steps; ++i) {
    const double z = height * i / steps;
    p.emplace_back(radius * (0.86 + 0.14 * std::sin(kPi * z / height)), z);
  }
  p.emplace_back(0, height);
  return lathe(p, segments);
}

TriangleMesh make_bowl(double rim_radius, double height, double wall, int segments) {
  require_positive(rim_radius, "bowl radius");
  require_positive(height, "bowl height");
  require_positive(wall, "bowl wall");
  const double foot = 0.45 * rim_radius;
  if (wall >= 0.5 * foot || wall >= 0.5 * height) {
    throw std::invalid_argument("make_bowl: wall is too thick for the bowl's size");
  }
  std::vector<Eigen::Vector2d> p{{0, 0}, {foot, 0}};
  append_arc(p, foot, rim_radius - foot, 0, height, 8);       // outside, up to the rim
  std::vector<Eigen::Vector2d> inner{{foot - wall, wall}};  // inside, bottom to rim
  append_arc(inner, foot - wall, rim_radius - foot, wall, height - wall, 8);
  for (auto it = inner.rbegin(); it != inner.rend(); ++it) p.push_back(*it);  // down the inside
  p.emplace_back(0, wall);
  return lathe(p, segments);
}

TriangleMesh make_shape(ShapeKind kind, double width, double depth, double height) {
  switch (kind) {
    case ShapeKind::Box:
      return make_box(width, depth, height);
    case ShapeKind::Bottle:
      return make_bottle(0.5 * width, height);
    case ShapeKind::Barrel:
      return make_barrel(0.5 * width, height);
    case ShapeKind::Can:
      return make_can(0.5 * width, height);
    case ShapeKind::Bowl:
      return make_bowl(0.5 * width, height, std::min(0.006, 0.08 * width));
  }
  throw std::invalid_argument("make_shape: unknown kind");
}

double footprint_radius(const TriangleMesh& mesh) {
  double r2 = 0;
  for (const auto& v : mesh.vertices) r2 = std::max(r2, static_cast<double>(v.x() * v.x() + v.y() * v.y()));
  return std::sqrt(r2);
}

}  // namespace objrecon::synth
