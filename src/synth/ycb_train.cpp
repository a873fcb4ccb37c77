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
#include "train_items.hpp"
#include "train_look.hpp"

namespace objrecon::synth {
namespace {

using detail::Footprint;
using detail::Item;
using detail::furniture;
using detail::model_item;
using detail::distractor_item;
using detail::place_on_table;
using detail::place_on_top;
using detail::pose_of;
using detail::look_at;
using detail::random_lighting;
using detail::random_material;
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180;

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
