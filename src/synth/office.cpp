// build_office_scene: furniture (desk, shelf, chair, floor, walls), objects on the supports,
// camera poses in front of the desk that keep every object in view.
#include "objrecon/synth/office.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "objrecon/synth/rng.hpp"
#include "objrecon/synth/shapes.hpp"
#include "placement.hpp"
#include "train_items.hpp"
#include "train_look.hpp"

namespace objrecon::synth {
namespace {

using detail::Footprint;
using detail::Item;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

/// A horizontal rectangle objects may stand on (world x, y range at height z).
struct Support {
  Eigen::Vector2d lo, hi;
  double z = 0;
  std::vector<Footprint> placed;  ///< Objects and obstacles already on it.
};

Eigen::Isometry3d at(double x, double y, double z, double yaw = 0) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

/// A furniture box sx x sy x sz whose base centre is at T.
void add_box(Scene& s, const char* kind, double sx, double sy, double sz, const Eigen::Isometry3d& T,
             const Material& m) {
  SceneObject o = detail::furniture(kind, make_box(sx, sy, sz), T, m);
  o.casts_shadow = true;
  s.objects.push_back(std::move(o));
}

/// An upright quad (make_quad turned to face direction `facing`, horizontal) centred at c.
void add_wall(Scene& s, double sx, double sy, const Eigen::Vector3d& c, const Eigen::Vector2d& facing,
              const Material& m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = c;
  T.linear().col(2) = Eigen::Vector3d(facing.x(), facing.y(), 0).normalized();
  T.linear().col(1) = Eigen::Vector3d::UnitZ();
  T.linear().col(0) = T.linear().col(1).cross(T.linear().col(2));
  s.objects.push_back(detail::furniture("wall", make_quad(sx, sy), T, m));
}

/// A labelled built-in shape; `big` for the floor (bins, cartons).
Item builtin_item(int index, bool big, Rng& rng) {
  static const ShapeKind kinds[5] = {ShapeKind::Box, ShapeKind::Bottle, ShapeKind::Barrel, ShapeKind::Can,
                                     ShapeKind::Bowl};
  const int first = rng.uniform_int(0, big ? 2 : 4);
  const ShapeKind kind = kinds[big && first == 1 ? 2 : rng.uniform_int(0, 4)];  // the floor: more barrels (bins)
  const double s = big ? 1.6 : 1.0;  // floor objects: tops under SupportParams::min_support_area
  const double w = s * rng.uniform(0.07, 0.15), d = s * rng.uniform(0.06, 0.12);
  double h = s * rng.uniform(0.06, 0.2);
  if (kind == ShapeKind::Bowl) h = std::clamp(0.45 * w, 0.05, 0.08);
  Item it;
  it.obj.mesh = make_shape(kind, w, d, h);
  it.obj.kind = to_string(kind);
  char name[40];
  std::snprintf(name, sizeof name, "shape_%02d_%s", index, it.obj.kind.c_str());
  it.obj.class_name = name;
  it.obj.material = detail::random_material(rng, 30, 235, 0.015, 0.05, false);
  it.height = h;
  it.fp.circle = kind != ShapeKind::Box;
  it.fp.radius = footprint_radius(it.obj.mesh);
  it.fp.half = {0.5 * w, 0.5 * d};
  it.fp.yaw = rng.uniform(0, 2 * kPi);
  it.obj.class_id = 1;  // labelled; renumbered by name at the end
  return it;
}

/// A YCB model not used yet, standing at least 4 cm tall and 7 cm wide (flat or tiny objects
/// are below what a depth camera at 2 m separates from their support); false when none is left.
bool model_pick(const std::vector<TexturedModel>& models, std::vector<char>& used, Rng& rng, Item& out) {
  for (int attempt = 0; attempt < 12; ++attempt) {
    const auto m = static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(models.size()) - 1));
    if (used[m]) continue;
    Item it = detail::model_item(models[m], 0.75, rng);
    if (it.height < 0.04 || 2 * it.fp.half.maxCoeff() < 0.07) continue;
    used[m] = 1;
    out = std::move(it);
    return true;
  }
  return false;
}

/// Puts `it` on `s` at a random free spot (from touching to well apart); false when none fits.
bool place_on(Item& it, Support& s, Rng& rng) {
  const double r = it.fp.bounding_radius();
  for (int attempt = 0; attempt < 60; ++attempt) {
    Eigen::Vector2d c;
    for (int k = 0; k < 2; ++k) {
      const double a = s.lo[k] + r, b = s.hi[k] - r;
      c[k] = a < b ? rng.uniform(a, b) : 0.5 * (s.lo[k] + s.hi[k]);
    }
    it.fp.centre = c;
    const double gap = rng.bernoulli(0.4) ? rng.uniform(0.004, 0.02) : rng.uniform(0.02, 0.15);
    if (!detail::free_of(it.fp, s.placed, gap)) continue;
    it.z = s.z;
    s.placed.push_back(it.fp);
    return true;
  }
  return false;
}

/// Desk (top on legs or on side panels), returns its top as a support.
Support add_desk(Scene& s, Rng& rng) {
  const double w = rng.uniform(1.2, 1.6), d = rng.uniform(0.65, 0.8), h = rng.uniform(0.71, 0.77), t = 0.03;
  const Material top = detail::random_material(rng, 120, 235, 0.03, 0.2, true);
  const Material frame = detail::random_material(rng, 25, 120, 0.03, 0.2, true);
  add_box(s, "desk", w, d, t, at(0, 0, h - t), top);
  if (rng.bernoulli(0.5)) {
    for (int k = 0; k < 4; ++k) {
      add_box(s, "desk", 0.05, 0.05, h - t, at((k & 1 ? 1 : -1) * (0.5 * w - 0.06), (k & 2 ? 1 : -1) * (0.5 * d - 0.06), 0),
              frame);
    }
  } else {
    for (int k = 0; k < 2; ++k) add_box(s, "desk", 0.025, d - 0.04, h - t, at((k ? 1 : -1) * (0.5 * w - 0.03), 0, 0), frame);
    add_box(s, "desk", w - 0.1, 0.02, 0.4, at(0, 0.5 * d - 0.06, h - t - 0.4), frame);
  }
  Support sup;
  sup.lo = {-0.5 * w + 0.04, -0.5 * d + 0.05};
  sup.hi = {0.5 * w - 0.04, 0.5 * d - 0.04};
  sup.z = h;
  return sup;
}

/// Open shelf beside the desk against the back wall; returns its top board and middle board.
std::vector<Support> add_shelf(Scene& s, double x_centre, double y_back, Rng& rng) {
  const double w = rng.uniform(0.6, 0.9), d = rng.uniform(0.3, 0.4), h = rng.uniform(0.8, 1.05);
  const double t = 0.025, mid = rng.uniform(0.38, 0.48);
  const double y = y_back - 0.5 * d;
  const Material m = detail::random_material(rng, 60, 220, 0.03, 0.2, true);
  for (int k = 0; k < 2; ++k) add_box(s, "shelf", t, d, h, at(x_centre + (k ? 1 : -1) * 0.5 * (w - t), y, 0), m);
  for (const double z : {0.04, mid, h - t}) add_box(s, "shelf", w - 2 * t, d, t, at(x_centre, y, z), m);
  Support top, middle;
  top.lo = {x_centre - 0.5 * w + 0.03, y - 0.5 * d + 0.03};
  top.hi = {x_centre + 0.5 * w - 0.03, y + 0.5 * d - 0.03};
  top.z = h;
  middle.lo = {x_centre - 0.5 * w + t + 0.02, y - 0.5 * d + 0.02};
  middle.hi = {x_centre + 0.5 * w - t - 0.02, y};  // the front half: the top board hides the rest
  middle.z = mid + t;
  return {top, middle};
}

/// Office chair (five-star base on castors, column, seat, backrest) standing at (x, y).
void add_chair(Scene& s, double x, double y, Rng& rng) {
  const double yaw = rng.uniform(0, 2 * kPi), seat = rng.uniform(0.42, 0.5);
  const Material cover = detail::random_material(rng, 30, 200, 0.01, 0.05, true);
  const Material metal = detail::random_material(rng, 20, 70, 0.01, 0.05, true);
  for (int k = 0; k < 5; ++k) {
    const double a = yaw + k * 2 * kPi / 5;
    add_box(s, "chair", 0.28, 0.04, 0.035, at(x + 0.15 * std::cos(a), y + 0.15 * std::sin(a), 0.05, a), metal);
    SceneObject wheel = detail::furniture("chair", make_can(0.025, 0.05), at(x + 0.29 * std::cos(a), y + 0.29 * std::sin(a), 0), metal);
    s.objects.push_back(std::move(wheel));
  }
  s.objects.push_back(detail::furniture("chair", make_can(0.025, seat - 0.12), at(x, y, 0.085), metal));
  add_box(s, "chair", 0.46, 0.44, 0.07, at(x, y, seat - 0.07, yaw), cover);
  const Eigen::Vector2d back = Eigen::Rotation2Dd(yaw) * Eigen::Vector2d(0, -0.21);
  add_box(s, "chair", 0.04, 0.03, 0.16, at(x + back.x(), y + back.y(), seat, yaw), metal);
  add_box(s, "chair", 0.44, 0.05, rng.uniform(0.3, 0.42), at(x + back.x(), y + back.y(), seat + 0.14, yaw), cover);
}

/// Whether every labelled object's centre projects at least `margin` px inside the image.
bool all_in_view(const Scene& s, const Eigen::Isometry3d& T, const std::vector<Eigen::Vector3d>& centres, double margin) {
  for (const auto& c : centres) {
    const Eigen::Vector3d p = T * c;
    if (p.z() <= 0.2) return false;
    const double u = s.K.fx * p.x() / p.z() + s.K.cx, v = s.K.fy * p.y() / p.z() + s.K.cy;
    if (u < margin || v < margin || u > s.width - margin || v > s.height - margin) return false;
  }
  return true;
}

}  // namespace

void OfficeParams::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("OfficeParams: " + what); };
  if (models_dir.empty()) bad("models_dir (the textured models folder) is empty");
  if (frames < 1) bad("frames must be >= 1, got " + std::to_string(frames));
  auto range = [&](int lo, int hi, const char* what) {
    if (lo < 0 || hi < lo || hi > 12) bad(std::string(what) + ": need 0 <= min <= max <= 12");
  };
  range(desk_objects_min, desk_objects_max, "desk_objects");
  range(shelf_objects_min, shelf_objects_max, "shelf_objects");
  range(floor_objects_min, floor_objects_max, "floor_objects");
  if (desk_objects_max + shelf_objects_max + floor_objects_max < 1) bad("no objects at all");
  if (!(builtin_share >= 0 && builtin_share <= 1)) bad("builtin_share must be in [0, 1]");
  if (!(distance_min_m >= 0.5 && distance_max_m >= distance_min_m && distance_max_m <= 6)) {
    bad("distance_min_m / distance_max_m must satisfy 0.5 <= min <= max <= 6 metres");
  }
  if (!(elevation_min_deg >= 5 && elevation_max_deg >= elevation_min_deg && elevation_max_deg <= 85)) {
    bad("elevation_min_deg / elevation_max_deg must satisfy 5 <= min <= max <= 85 degrees");
  }
  if (width <= 0 || height <= 0 || width > 4096 || height > 4096) bad("image size must be in 1..4096");
  K.validate();
}

Scene build_office_scene(const std::vector<TexturedModel>& models, const OfficeParams& params) {
  params.validate();
  if (models.empty()) throw std::invalid_argument("build_office_scene: no models");
  Rng rng(mix_seed(params.seed, 0x0ff1ce));
  Scene scene;
  scene.K = params.K;
  scene.width = params.width;
  scene.height = params.height;
  scene.shading = Shading::BlinnPhong;

  // Furniture: desk at the origin, back wall behind it, shelf on one side, chair in front.
  Support desk = add_desk(scene, rng);
  const double y_wall = desk.hi.y() + rng.uniform(0.06, 0.3);
  const double side = rng.bernoulli(0.5) ? 1.0 : -1.0;
  const double shelf_x = side * (desk.hi.x() + rng.uniform(0.45, 0.7));
  std::vector<Support> shelf = add_shelf(scene, shelf_x, y_wall - 0.01, rng);
  const Eigen::Vector2d chair(rng.uniform(desk.lo.x() + 0.2, desk.hi.x() - 0.2), desk.lo.y() - rng.uniform(0.05, 0.35));
  add_chair(scene, chair.x(), chair.y(), rng);
  Support floor;
  floor.lo = {std::min(desk.lo.x(), shelf_x) - 0.3, desk.lo.y() - 1.0};
  floor.hi = {std::max(desk.hi.x(), shelf_x) + 0.3, desk.lo.y() - 0.12};
  Footprint chair_fp;
  chair_fp.centre = chair;
  chair_fp.radius = 0.36;
  floor.placed.push_back(chair_fp);

  // Objects on the desk, the shelf boards and the floor.
  std::vector<char> used(models.size(), 0);
  std::vector<Item> items;
  int shapes = 0;
  auto fill = [&](Support& s, int n, bool big) {
    for (int k = 0; k < n; ++k) {
      Item it;
      if (rng.bernoulli(params.builtin_share) || !model_pick(models, used, rng, it)) it = builtin_item(++shapes, big, rng);
      if (place_on(it, s, rng)) items.push_back(std::move(it));
    }
  };
  fill(desk, rng.uniform_int(params.desk_objects_min, params.desk_objects_max), false);
  const int n_shelf = rng.uniform_int(params.shelf_objects_min, params.shelf_objects_max);
  for (int k = 0; k < n_shelf; ++k) fill(shelf[static_cast<std::size_t>(rng.bernoulli(0.6) ? 0 : 1)], 1, false);
  fill(floor, rng.uniform_int(params.floor_objects_min, params.floor_objects_max), true);
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.obj.class_name < b.obj.class_name; });
  std::vector<SceneObject> furniture = std::move(scene.objects);
  scene.objects.clear();
  std::vector<Eigen::Vector3d> centres;
  for (auto& it : items) {
    it.obj.class_id = static_cast<int>(scene.objects.size()) + 1;
    it.obj.T_world_obj = detail::pose_of(it);
    centres.emplace_back(it.fp.centre.x(), it.fp.centre.y(), it.z + 0.5 * it.height);
    scene.objects.push_back(std::move(it.obj));
  }
  for (auto& f : furniture) scene.objects.push_back(std::move(f));

  // Floor and walls (a side wall beyond the desk's far end half of the time).
  scene.objects.push_back(detail::furniture("floor", make_quad(10, 10), at(0, 0, 0),
                                            detail::random_material(rng, 60, 200, 0.01, 0.3, true)));
  const Material wall = detail::random_material(rng, 150, 240, 0.05, 0.5, true);
  add_wall(scene, 8, 3, Eigen::Vector3d(0, y_wall, 1.5), {0, -1}, wall);
  if (rng.bernoulli(0.5)) {
    const double x = -side * (desk.hi.x() + rng.uniform(0.3, 1.0));
    add_wall(scene, 6, 3, Eigen::Vector3d(x, y_wall - 3, 1.5), {side, 0}, wall);
  }

  // Cameras in front of the desk, looking at the objects; pulled back until all are in view.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& c : centres) lo = lo.cwiseMin(c), hi = hi.cwiseMax(c);
  const Eigen::Vector3d target = centres.empty() ? Eigen::Vector3d(0, 0, 0.5) : Eigen::Vector3d(0.5 * (lo + hi));
  const double az0 = rng.uniform(-20, 20) * kDeg;
  for (int f = 0; f < params.frames; ++f) {
    const double az = az0 + (params.frames > 1 ? 16 * kDeg * (static_cast<double>(f) / (params.frames - 1) - 0.5) : 0);
    const double el = rng.uniform(params.elevation_min_deg, params.elevation_max_deg) * kDeg;
    double dist = rng.uniform(params.distance_min_m, params.distance_max_m);
    const Eigen::Vector3d dir(std::sin(az) * std::cos(el), -std::cos(az) * std::cos(el), std::sin(el));
    const Eigen::Vector3d aim = target + Eigen::Vector3d(rng.uniform(-0.05, 0.05), 0, rng.uniform(-0.05, 0.05));
    Eigen::Isometry3d T = detail::look_at(aim + dist * dir, aim, rng.uniform(-3, 3) * kDeg);
    for (int k = 0; k < 12 && !all_in_view(scene, T, centres, 40); ++k) {
      dist *= 1.08;
      T = detail::look_at(aim + dist * dir, aim, 0);
    }
    scene.T_cam_world.push_back(T);
  }
  detail::random_lighting(scene, rng);
  return scene;
}

}  // namespace objrecon::synth
