// build_train_scene: class choice, resting poses, touching / stacked placement, distractors,
// furniture, light and camera.
#include "objrecon/synth/ycb_train.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "objrecon/synth/rng.hpp"
#include "objrecon/synth/shapes.hpp"
#include "placement.hpp"
#include "train_look.hpp"

namespace objrecon::synth {
namespace {

using detail::Footprint;
using detail::look_at;
using detail::random_lighting;
using detail::random_material;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

/// An object being placed: the scene object, its footprint, and its rested shape.
struct Item {
  SceneObject obj;
  Footprint fp;
  Eigen::Matrix3d R_rest = Eigen::Matrix3d::Identity();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< Rested-frame point put at (centre, z).
  double height = 0;
  double z = 0;                                  ///< Height of its base above the table.
  std::vector<Eigen::Vector2d> top, support;      ///< Flat top and contact polygons, relative to offset.
  Eigen::Vector2d com = Eigen::Vector2d::Zero();  ///< Centre of mass (x, y), relative to offset.
};

Eigen::Isometry3d pose_of(const Item& it) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(it.fp.centre.x(), it.fp.centre.y(), it.z);
  T.linear() = Eigen::AngleAxisd(it.fp.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();
  rest.linear() = it.R_rest;
  return T * Eigen::Translation3d(-it.offset) * rest;
}

/// The resting pose whose down direction is nearest to the object frame's -z.
const RestingPose& upright(const TexturedModel& m) {
  std::size_t best = 0;
  for (std::size_t i = 1; i < m.rests.size(); ++i) {
    if (-m.rests[i].down.z() > -m.rests[best].down.z()) best = i;
  }
  return m.rests[best];
}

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
  it.obj.mesh = m.mesh;
  it.obj.class_id = m.class_id;
  it.obj.class_name = m.name;
  it.obj.kind = "model";
  it.obj.source_model = m.obj_path;
  it.obj.material.texture = m.texture;
  it.obj.shadow_mesh = m.shadow_mesh;
  it.obj.material.ir_albedo = m.ir_albedo;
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

/// Places `it` on the table touching (within a small random gap) a random placed footprint.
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

/// Puts `it` on the flat top of `base` (centre of mass and contact polygon inside it, 3 mm in).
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

/// The classes of layout L: class (L + offset) mod N, then a uniform pick of the others.
std::vector<int> choose_classes(std::size_t n, const TrainLayoutParams& p, std::size_t layout, Rng& rng) {
  const int N = static_cast<int>(n);
  const int anchor = static_cast<int>((layout + mix_seed(p.seed, 0xc1a55) % n) % n);
  const int k = rng.uniform_int(std::min(p.objects_min, N), std::min(p.objects_max, N));
  std::vector<int> rest;
  for (int i = 0; i < N; ++i) {
    if (i != anchor) rest.push_back(i);
  }
  for (int i = 0; i + 1 < k; ++i) {
    std::swap(rest[static_cast<std::size_t>(i)], rest[static_cast<std::size_t>(rng.uniform_int(i, N - 2))]);
  }
  std::vector<int> chosen(rest.begin(), rest.begin() + (k - 1));
  chosen.push_back(anchor);
  return chosen;
}

}  // namespace

void TrainLayoutParams::validate() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("TrainLayoutParams: " + what); };
  if (models_dir.empty()) bad("models_dir (the textured models folder) is empty");
  if (frames < 1) bad("frames must be >= 1, got " + std::to_string(frames));
  if (frames_per_layout < 1) bad("frames_per_layout must be >= 1, got " + std::to_string(frames_per_layout));
  if (objects_min < 1 || objects_max < objects_min || objects_max > 50) {
    bad("objects_min / objects_max must satisfy 1 <= min <= max <= 50, got " + std::to_string(objects_min) + " / " +
        std::to_string(objects_max));
  }
  if (distractors_min < 0 || distractors_max < distractors_min || distractors_max > 20) {
    bad("distractors_min / distractors_max must satisfy 0 <= min <= max <= 20, got " + std::to_string(distractors_min) +
        " / " + std::to_string(distractors_max));
  }
  if (!(stack_share >= 0 && stack_share <= 1)) bad("stack_share must be in [0, 1]");
  if (!(upright_share >= 0 && upright_share <= 1)) bad("upright_share must be in [0, 1]");
  if (!(distance_min_m >= 0.2 && distance_max_m >= distance_min_m && distance_max_m <= 5)) {
    bad("distance_min_m / distance_max_m must satisfy 0.2 <= min <= max <= 5 metres");
  }
  if (!(elevation_min_deg >= 5 && elevation_max_deg >= elevation_min_deg && elevation_max_deg <= 89)) {
    bad("elevation_min_deg / elevation_max_deg must satisfy 5 <= min <= max <= 89 degrees");
  }
  if (width <= 0 || height <= 0 || width > 4096 || height > 4096) bad("image size must be in 1..4096");
  K.validate();
}

std::size_t train_layouts(const TrainLayoutParams& p) {
  const auto f = static_cast<std::size_t>(p.frames), n = static_cast<std::size_t>(p.frames_per_layout);
  return (f + n - 1) / n;
}

Scene build_train_scene(const std::vector<TexturedModel>& models, const TrainLayoutParams& params, std::size_t layout) {
  params.validate();
  if (models.empty()) throw std::invalid_argument("build_train_scene: no models");
  if (layout >= train_layouts(params)) throw std::invalid_argument("build_train_scene: layout out of range");
  Rng rng(mix_seed(mix_seed(params.seed, 0x7472616e), layout));
  Scene scene;
  scene.K = params.K;
  scene.width = params.width;
  scene.height = params.height;
  scene.shading = Shading::BlinnPhong;

  // Labelled objects, in random order on the table; some on top of flat-topped ones.
  std::vector<int> classes = choose_classes(models.size(), params, layout, rng);
  std::vector<Item> items;
  std::vector<Footprint> placed;
  std::vector<std::size_t> floor_items;
  for (const int c : classes) {
    Item it = model_item(models[static_cast<std::size_t>(c)], params.upright_share, rng);
    bool stacked = false;
    if (!floor_items.empty() && rng.bernoulli(params.stack_share)) {
      const std::size_t b = floor_items[static_cast<std::size_t>(
          rng.uniform_int(0, static_cast<int>(floor_items.size()) - 1))];
      std::vector<Footprint> others;  // everything placed but the base (items[i] has placed[i])
      for (std::size_t i = 0; i < placed.size(); ++i) {
        if (i != b) others.push_back(placed[i]);
      }
      stacked = place_on_top(it, items[b], others, rng);
    }
    if (!stacked) {
      place_on_table(it, placed, rng);
      floor_items.push_back(items.size());
    }
    placed.push_back(it.fp);
    items.push_back(std::move(it));
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.obj.class_id < b.obj.class_id; });
  const int n_distractors = rng.uniform_int(params.distractors_min, params.distractors_max);
  for (int d = 0; d < n_distractors; ++d) {
    Item it = distractor_item(rng);
    place_on_table(it, placed, rng);
    placed.push_back(it.fp);
    items.push_back(std::move(it));
  }
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double n_labelled = 0;
  for (auto& it : items) {
    it.obj.T_world_obj = pose_of(it);
    const double r = it.fp.bounding_radius();
    lo = lo.cwiseMin(it.fp.centre - Eigen::Vector2d::Constant(r));
    hi = hi.cwiseMax(it.fp.centre + Eigen::Vector2d::Constant(r));
    if (it.obj.class_id > 0) {
      centre += Eigen::Vector3d(it.fp.centre.x(), it.fp.centre.y(), it.z + 0.5 * it.height);
      n_labelled += 1;
    }
    scene.objects.push_back(std::move(it.obj));
  }
  centre /= n_labelled;

  // Cameras: YCB-Video distances and elevations, any azimuth, a little roll.
  const double az0 = rng.uniform(0, 2 * kPi);
  const int poses = static_cast<int>(std::min<std::size_t>(
      static_cast<std::size_t>(params.frames_per_layout),
      static_cast<std::size_t>(params.frames) - layout * static_cast<std::size_t>(params.frames_per_layout)));
  for (int f = 0; f < poses; ++f) {
    const double az = az0 + (f == 0 ? 0.0 : rng.uniform(-0.6, 0.6));
    const double el = rng.uniform(params.elevation_min_deg, params.elevation_max_deg) * kDeg;
    const double dist = rng.uniform(params.distance_min_m, params.distance_max_m);
    const Eigen::Vector3d target =
        centre + Eigen::Vector3d(rng.uniform(-0.06, 0.06), rng.uniform(-0.06, 0.06), rng.uniform(-0.03, 0.03));
    const Eigen::Vector3d eye =
        target + dist * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    scene.T_cam_world.push_back(look_at(eye, target, rng.uniform(-4, 4) * kDeg));
  }

  // Table (covering every object), floor below it, and sometimes a wall behind the objects.
  const Eigen::Vector2d table_half(std::max(0.5 * (hi.x() - lo.x()) + 0.05, rng.uniform(0.4, 1.0)),
                                   std::max(0.5 * (hi.y() - lo.y()) + 0.05, rng.uniform(0.4, 0.8)));
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  const Eigen::Vector2d slack = table_half - 0.5 * (hi - lo) - Eigen::Vector2d::Constant(0.03);
  const Eigen::Vector2d table_c(mid.x() + rng.uniform(-1, 1) * std::max(0.0, slack.x()),
                                mid.y() + rng.uniform(-1, 1) * std::max(0.0, slack.y()));
  Material table = random_material(rng, 30, 240, 0.02, 0.25, true);
  scene.objects.push_back(furniture("table", make_quad(2 * table_half.x(), 2 * table_half.y()),
                                    Eigen::Isometry3d(Eigen::Translation3d(table_c.x(), table_c.y(), 0)), table));
  const double floor_z = -rng.uniform(0.65, 0.8);
  scene.objects.push_back(furniture("floor", make_quad(8, 8),
                                    Eigen::Isometry3d(Eigen::Translation3d(centre.x(), centre.y(), floor_z)),
                                    random_material(rng, 20, 180, 0.01, 0.3, true)));
  if (rng.bernoulli(0.6)) {
    const Eigen::Vector2d away(-std::cos(az0), -std::sin(az0));  // from the camera across the objects
    const double reach = 0.5 * (hi - lo).norm();
    const Eigen::Vector2d at = centre.head<2>() + (reach + rng.uniform(0.1, 1.2)) * away;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(at.x(), at.y(), floor_z + 1.5);
    // make_quad faces +z; turn it upright, facing back towards the camera.
    T.linear().col(2) = Eigen::Vector3d(-away.x(), -away.y(), 0);
    T.linear().col(1) = Eigen::Vector3d::UnitZ();
    T.linear().col(0) = T.linear().col(1).cross(T.linear().col(2));
    scene.objects.push_back(furniture("wall", make_quad(6, 3), T, random_material(rng, 40, 240, 0.05, 0.5, true)));
  }
  random_lighting(scene, rng);
  return scene;
}

}  // namespace objrecon::synth
