// Objects being placed by the ycb-train and office layouts (train_items.hpp).
#include "train_items.hpp"

#include <cmath>
#include <limits>

#include "objrecon/synth/shapes.hpp"
#include "train_look.hpp"

namespace objrecon::synth::detail {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d pose_of(const Item& it) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(it.fp.centre.x(), it.fp.centre.y(), it.z);
  T.linear() = Eigen::AngleAxisd(it.fp.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();
  rest.linear() = it.R_rest;
  return T * Eigen::Translation3d(-it.offset) * rest;
}

namespace {

/// The resting pose whose down direction is nearest to the object frame's -z.
const RestingPose& upright(const TexturedModel& m) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < m.rests.size(); ++i) {
    if (-m.rests[i].down.z() > -m.rests[best].down.z()) best = i;
  }
  return m.rests[best];
}

}  // namespace

Item model_item(const TexturedModel& m, double upright_share, Rng& rng) {
  Item it;
  const RestingPose& rp =
      rng.bernoulli(upright_share)
          ? upright(m)
          : m.rests[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(m.rests.size()) - 1))];
  it.R_rest = rp.R;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  std::vector<Eigen::Vector3d> q;
  q.reserve(m.mesh.vertices.size());
  for (const auto& v : m.mesh.vertices) {
    q.push_back(rp.R * v.cast<double>());
    lo = lo.cwiseMin(q.back()), hi = hi.cwiseMax(q.back());
  }
  it.offset = Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
  it.height = hi.z() - lo.z();
  std::vector<Eigen::Vector2d> top, support;
  for (const auto& p : q) {
    const Eigen::Vector2d xy = p.head<2>() - it.offset.head<2>();
    if (p.z() >= hi.z() - 0.002) top.push_back(xy);
    if (p.z() <= lo.z() + 0.001) support.push_back(xy);
  }
  it.top = convex_hull_2d(std::move(top));
  it.support = convex_hull_2d(std::move(support));
  it.com = (rp.R * m.com).head<2>() - it.offset.head<2>();
  it.fp.circle = false;
  it.fp.half = 0.5 * (hi - lo).head<2>();
  it.fp.yaw = rng.uniform(0, 2 * kPi);
  it.obj = scene_object(m);
  it.obj.material.specular = rng.uniform(0.05, 0.45);
  it.obj.material.shininess = rng.uniform(10, 80);
  return it;
}

Item distractor_item(Rng& rng) {
  static const ShapeKind kinds[5] = {ShapeKind::Box, ShapeKind::Bottle, ShapeKind::Barrel, ShapeKind::Can,
                                     ShapeKind::Bowl};
  const ShapeKind kind = kinds[rng.uniform_int(0, 4)];
  const double w = rng.uniform(0.04, 0.14), d = rng.uniform(0.04, 0.12);
  double h = rng.uniform(0.03, 0.22);
  if (kind == ShapeKind::Bowl) h = std::min(h, 0.45 * w);
  Item it;
  it.obj.mesh = make_shape(kind, w, d, h);
  it.obj.kind = "distractor";
  it.obj.material = random_material(rng, 20, 235, 0.01, 0.05, false);
  it.height = h;
  it.fp.circle = kind != ShapeKind::Box;
  it.fp.radius = footprint_radius(it.obj.mesh);
  it.fp.half = {0.5 * w, 0.5 * d};
  it.fp.yaw = rng.uniform(0, 2 * kPi);
  return it;
}

bool free_of(const Footprint& f, const std::vector<Footprint>& others, double gap) {
  for (const auto& o : others) {
    if (detail::overlap(o, f, gap)) return false;
  }
  return true;
}

void place_on_table(Item& it, const std::vector<Footprint>& placed, Rng& rng) {
  if (placed.empty()) {
    it.fp.centre = {rng.uniform(-0.03, 0.03), rng.uniform(-0.03, 0.03)};
    return;
  }
  double region = 0.35;
  for (int attempt = 0;; ++attempt) {
    if (attempt > 0 && attempt % 40 == 0) region *= 1.3;
    const Footprint& anchor = placed[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(placed.size()) - 1))];
    const double a = rng.uniform(0, 2 * kPi);
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    const double gap = rng.bernoulli(0.7) ? rng.uniform(0.001, 0.01) : rng.uniform(0.01, 0.08);
    it.fp.centre = anchor.centre + (detail::touching_distance(anchor, it.fp, dir, gap) + 1e-4) * dir;
    if (it.fp.centre.norm() > region) continue;
    if (free_of(it.fp, placed, 0.001)) return;
  }
}

bool place_on_top(Item& it, const Item& base, const std::vector<Footprint>& others, Rng& rng) {
  if (base.top.size() < 3 || it.support.size() < 3) return false;
  Eigen::Vector2d lo = base.top[0], hi = lo;
  for (const auto& p : base.top) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Rotation2Dd base_rot(base.fp.yaw);
  for (int attempt = 0; attempt < 20; ++attempt) {
    const Eigen::Vector2d local(rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()));
    const double yaw = rng.uniform(0, 2 * kPi);
    const Eigen::Rotation2Dd rel(yaw - base.fp.yaw);  // item frame -> base frame
    bool fits = inside_distance(base.top, local + rel * it.com) >= 0.003;
    for (std::size_t k = 0; k < it.support.size() && fits; ++k) {
      fits = inside_distance(base.top, local + rel * it.support[k]) >= 0.003;
    }
    if (!fits) continue;
    Footprint fp = it.fp;
    fp.yaw = yaw;
    fp.centre = base.fp.centre + base_rot * local;
    if (!free_of(fp, others, 0.001)) continue;
    it.fp = fp;
    it.z = base.z + base.height;
    return true;
  }
  return false;
}

SceneObject furniture(const char* kind, TriangleMesh mesh, const Eigen::Isometry3d& T, const Material& m) {
  SceneObject o;
  o.kind = kind;
  o.mesh = std::move(mesh);
  o.T_world_obj = T;
  o.material = m;
  o.casts_shadow = false;
  return o;
}

}  // namespace objrecon::synth::detail
