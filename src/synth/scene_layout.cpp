// build_scene: object specs, touching placement with one stacked pair, clutter, camera path.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <system_error>

#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "objrecon/synth/rng.hpp"
#include "objrecon/synth/scene.hpp"
#include "objrecon/synth/shapes.hpp"
#include "objrecon/synth/textured_models.hpp"
#include "placement.hpp"

namespace objrecon::synth {
namespace {

namespace fs = std::filesystem;
using detail::Footprint;
using detail::look_at;
constexpr double kPi = 3.14159265358979323846;
constexpr double kGap = 0.001;  // between touching objects, metres

double luminance(Rgb8 c) { return (0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b) / 255.0; }

Material material(Rgb8 base, Rgb8 accent, Pattern p, double period = 0.02, double ir = -1) {
  Material m;
  m.base = base;
  m.accent = accent;
  m.pattern = p;
  m.period_m = period;
  m.ir_albedo = ir >= 0 ? ir : 0.15 + 0.75 * luminance(base);  // bright surfaces reflect more NIR
  return m;
}

Rgb8 random_colour(Rng& rng, int lo, int hi) {
  return {static_cast<std::uint8_t>(rng.uniform_int(lo, hi)), static_cast<std::uint8_t>(rng.uniform_int(lo, hi)),
          static_cast<std::uint8_t>(rng.uniform_int(lo, hi))};
}

/// A built-in labelled object (k = 0-based index) with its mesh, material, kind and footprint.
struct Placed {
  SceneObject obj;
  Footprint fp;
  double height = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  ///< Rested-frame point placed at the footprint centre, z = base.
  Eigen::Matrix3d R_rest = Eigen::Matrix3d::Identity();  ///< Object frame -> rested frame (textured models).
};

Placed builtin_object(int k, Rng& rng) {
  static const ShapeKind cycle[5] = {ShapeKind::Box, ShapeKind::Bottle, ShapeKind::Barrel, ShapeKind::Can,
                                     ShapeKind::Bowl};
  ShapeKind kind = k < 8 ? std::array<ShapeKind, 8>{ShapeKind::Box, ShapeKind::Box, ShapeKind::Bottle,
                                                    ShapeKind::Barrel, ShapeKind::Can, ShapeKind::Bowl,
                                                    ShapeKind::Can, ShapeKind::Can}[k]
                         : cycle[(k - 8) % 5];
  double w = 0, d = 0, h = 0;
  Material m;
  switch (k) {
    case 0:  // brown box (Table 4), the base of the stack
      w = rng.uniform(0.14, 0.18), d = rng.uniform(0.09, 0.11), h = rng.uniform(0.07, 0.09);
      m = material({150, 104, 62}, {178, 134, 88}, Pattern::Checker, 0.03);
      break;
    case 1:  // blue box stacked on it (Figure 7)
      w = rng.uniform(0.08, 0.10), d = rng.uniform(0.06, 0.075), h = rng.uniform(0.045, 0.06);
      m = material({40, 80, 170}, {235, 235, 235}, Pattern::Label);
      m.label_z0 = 0.35 * h, m.label_z1 = 0.65 * h;
      break;
    case 2:  // bottle
      w = rng.uniform(0.06, 0.072), h = rng.uniform(0.20, 0.24);
      m = material({225, 232, 225}, {40, 140, 70}, Pattern::Label);
      m.label_z0 = 0.2 * h, m.label_z1 = 0.55 * h;
      break;
    case 3:  // blue barrel with hoops
      w = rng.uniform(0.09, 0.11), h = rng.uniform(0.10, 0.13);
      m = material({30, 90, 190}, {20, 55, 120}, Pattern::Bands, 0.025);
      break;
    case 4:  // blue can
      w = rng.uniform(0.06, 0.072), h = rng.uniform(0.09, 0.12);
      m = material({50, 110, 200}, {200, 200, 205}, Pattern::Label);
      m.label_z0 = 0.2 * h, m.label_z1 = 0.8 * h;
      break;
    case 5:  // red bowl
      w = rng.uniform(0.13, 0.16), h = rng.uniform(0.05, 0.06);
      m = material({200, 40, 35}, {200, 40, 35}, Pattern::Plain);
      break;
    case 6:  // dark cup: low NIR reflectance, holes on ToF
      w = rng.uniform(0.07, 0.08), h = rng.uniform(0.08, 0.10);
      m = material({38, 38, 42}, {38, 38, 42}, Pattern::Plain, 0.02, 0.05);
      break;
    case 7:  // white cup
      w = rng.uniform(0.07, 0.08), h = rng.uniform(0.08, 0.10);
      m = material({235, 235, 230}, {235, 235, 230}, Pattern::Plain);
      break;
    default:
      w = rng.uniform(0.06, 0.12), d = rng.uniform(0.05, 0.10), h = rng.uniform(0.05, 0.14);
      if (kind == ShapeKind::Bowl) h = std::min(h, 0.45 * w);
      m = material(random_colour(rng, 40, 230), random_colour(rng, 40, 230),
                   rng.bernoulli(0.5) ? Pattern::Bands : Pattern::Checker, rng.uniform(0.015, 0.04));
  }
  Placed p;
  p.obj.mesh = make_shape(kind, w, d, h);
  p.obj.material = m;
  p.obj.kind = to_string(kind);
  char name[32];
  std::snprintf(name, sizeof name, "%02d_%s", k + 1, p.obj.kind.c_str());
  p.obj.class_name = name;
  p.height = h;
  p.fp.circle = kind != ShapeKind::Box;
  p.fp.radius = footprint_radius(p.obj.mesh);
  p.fp.half = {0.5 * w, 0.5 * d};
  return p;
}

/// YCB models in `dir` (sub-folders with textured_simple.obj), sorted.
std::vector<std::string> list_models(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw io::IoError(dir.string() + ": models folder does not exist");
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e2;
    if (it->is_directory(e2) && fs::is_regular_file(it->path() / "textured_simple.obj", e2))
      names.push_back(it->path().filename().string());
  }
  if (ec) throw io::IoError(dir.string() + ": cannot list models folder (" + ec.message() + ")");
  std::sort(names.begin(), names.end());
  return names;
}

Placed model_object(const fs::path& dir, const std::string& name, int index) {
  static const Rgb8 palette[8] = {{200, 60, 50},  {60, 120, 200}, {230, 190, 60}, {70, 160, 90},
                                  {220, 220, 215}, {150, 100, 60}, {160, 80, 170}, {240, 140, 40}};
  Placed p;
  p.obj.source_model = dir / name / "textured_simple.obj";
  p.obj.mesh = io::read_obj(p.obj.source_model);
  p.obj.class_name = name;
  p.obj.kind = "model";
  const Rgb8 c = palette[index % 8];
  p.obj.material = material(c, {static_cast<std::uint8_t>(c.r / 2), static_cast<std::uint8_t>(c.g / 2),
                                static_cast<std::uint8_t>(c.b / 2)},
                            Pattern::Bands, 0.04);
  Eigen::Vector3f lo = p.obj.mesh.vertices.front(), hi = lo;
  for (const auto& v : p.obj.mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  p.offset = Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
  p.height = hi.z() - lo.z();
  p.fp.circle = false;
  p.fp.half = {0.5 * (hi.x() - lo.x()), 0.5 * (hi.y() - lo.y())};
  return p;
}

/// A textured YCB model standing in its most upright resting pose (down nearest the object's -z).
Placed textured_object(const TexturedModel& m) {
  Placed p;
  std::size_t best = 0;
  for (std::size_t i = 1; i < m.rests.size(); ++i) {
    if (-m.rests[i].down.z() > -m.rests[best].down.z()) best = i;
  }
  p.R_rest = m.rests[best].R;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& v : m.mesh.vertices) {
    const Eigen::Vector3d q = p.R_rest * v.cast<double>();
    lo = lo.cwiseMin(q), hi = hi.cwiseMax(q);
  }
  p.obj = scene_object(m);
  p.obj.material.specular = 0.2;
  p.offset = Eigen::Vector3d(0.5 * (lo.x() + hi.x()), 0.5 * (lo.y() + hi.y()), lo.z());
  p.height = hi.z() - lo.z();
  p.fp.circle = false;
  p.fp.half = {0.5 * (hi.x() - lo.x()), 0.5 * (hi.y() - lo.y())};
  return p;
}

Eigen::Isometry3d pose_of(const Placed& p, double z) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(p.fp.centre.x(), p.fp.centre.y(), z);
  T.linear() = Eigen::AngleAxisd(p.fp.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Isometry3d rest = Eigen::Isometry3d::Identity();
  rest.linear() = p.R_rest;
  return T * Eigen::Translation3d(-p.offset) * rest;
}

/// Puts `top` on `base` (a box) so that its footprint stays on the base's top face.
bool stack(const Placed& base, Placed& top, Rng& rng) {
  if (base.fp.circle) return false;
  for (int attempt = 0; attempt < 21; ++attempt) {
    const bool last = attempt == 20;
    const double dyaw = last ? 0 : rng.uniform(-0.35, 0.35);
    const Eigen::Vector2d local = last ? Eigen::Vector2d::Zero()
                                       : Eigen::Vector2d(rng.uniform(-0.5, 0.5) * base.fp.half.x(),
                                                         rng.uniform(-0.5, 0.5) * base.fp.half.y());
    bool fits = true;
    for (int c = 0; c < 4 && fits; ++c) {  // corners (or bounding square) of `top`, in the base frame
      const Eigen::Vector2d h = top.fp.circle ? Eigen::Vector2d(top.fp.radius, top.fp.radius) : top.fp.half;
      const Eigen::Vector2d corner((c & 1 ? 1 : -1) * h.x(), (c & 2 ? 1 : -1) * h.y());
      const Eigen::Vector2d q = local + Eigen::Rotation2Dd(dyaw) * corner;
      fits = std::abs(q.x()) <= base.fp.half.x() && std::abs(q.y()) <= base.fp.half.y();
    }
    if (!fits) continue;
    top.fp.yaw = base.fp.yaw + dyaw;
    top.fp.centre = base.fp.centre + Eigen::Rotation2Dd(base.fp.yaw) * local;
    return true;
  }
  return false;
}

/// Places `p` touching a random already placed floor object, overlapping none.
void place_touching(Placed& p, const std::vector<Footprint>& floor, Rng& rng) {
  double region = 1.0;
  for (int attempt = 0;; ++attempt) {
    if (attempt > 0 && attempt % 50 == 0) region *= 1.25;
    p.fp.yaw = rng.uniform(0, kPi);
    const Footprint& anchor = floor[static_cast<std::size_t>(rng.uniform_int(0, static_cast<int>(floor.size()) - 1))];
    const double a = rng.uniform(0, 2 * kPi);
    const Eigen::Vector2d dir(std::cos(a), std::sin(a));
    p.fp.centre = anchor.centre + (detail::touching_distance(anchor, p.fp, dir, kGap) + 1e-4) * dir;
    if (std::abs(p.fp.centre.x()) > 0.2 * region || std::abs(p.fp.centre.y()) > 0.15 * region) continue;
    bool free = true;
    for (const auto& f : floor) free = free && !detail::overlap(f, p.fp, kGap);
    if (free) return;
  }
}

/// Bounding sphere (centre, radius) of a posed mesh.
std::pair<Eigen::Vector3d, double> sphere(const SceneObject& o) {
  Eigen::Vector3f lo = o.mesh.vertices.front(), hi = lo;
  for (const auto& v : o.mesh.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  return {o.T_world_obj * (0.5 * (lo + hi)).cast<double>(), 0.5 * static_cast<double>((hi - lo).norm())};
}

SceneObject furniture(const char* kind, TriangleMesh mesh, const Eigen::Vector3d& at, const Material& m) {
  SceneObject o;
  o.kind = kind;
  o.mesh = std::move(mesh);
  o.T_world_obj = Eigen::Isometry3d(Eigen::Translation3d(at));
  o.material = m;
  return o;
}

/// The first n of `v` after a seeded partial Fisher-Yates shuffle.
template <typename T>
void choose(std::vector<T>& v, int n, Rng& rng) {
  for (int i = 0; i < n; ++i) {
    std::swap(v[static_cast<std::size_t>(i)], v[static_cast<std::size_t>(rng.uniform_int(i, static_cast<int>(v.size()) - 1))]);
  }
  v.resize(static_cast<std::size_t>(n));
}

/// The labelled objects: built-in shapes, or `objects` (textured) YCB models chosen by the seed.
std::vector<Placed> make_objects(const SceneParams& params, Rng& rng) {
  std::vector<Placed> objs;
  if (!params.textured_models_dir.empty()) {
    std::vector<TexturedModel> models = load_textured_models(params.textured_models_dir);
    if (static_cast<int>(models.size()) < params.objects) {
      throw std::invalid_argument(params.textured_models_dir.string() + ": has " + std::to_string(models.size()) +
                                  " textured models, " + std::to_string(params.objects) + " requested");
    }
    choose(models, params.objects, rng);
    std::sort(models.begin(), models.end(), [](const auto& a, const auto& b) { return a.class_id < b.class_id; });
    for (const auto& m : models) objs.push_back(textured_object(m));
  } else if (params.models_dir.empty()) {
    for (int k = 0; k < params.objects; ++k) objs.push_back(builtin_object(k, rng));
  } else {
    std::vector<std::string> names = list_models(params.models_dir);
    if (static_cast<int>(names.size()) < params.objects) {
      throw std::invalid_argument(params.models_dir.string() + ": has " + std::to_string(names.size()) +
                                  " models (<class>/textured_simple.obj), " + std::to_string(params.objects) +
                                  " requested");
    }
    choose(names, params.objects, rng);  // partial Fisher-Yates: the first N are the choice
    std::sort(names.begin(), names.end());  // class id = position in the sorted models folder
    for (int i = 0; i < params.objects; ++i) objs.push_back(model_object(params.models_dir, names[i], i));
  }
  return objs;
}

/// Places the objects: the first on the table, a box (the second built-in one, or the smaller
/// of two YCB boxes) stacked on it, every other one touching one already on the table. Returns
/// the footprints of the objects standing on the table; `slider`: the last object placed on the
/// table other than the stacked pair's base (-1 if none).
std::vector<Footprint> place_objects(std::vector<Placed>& objs, bool ycb, Rng& rng, int& slider) {
  slider = -1;
  std::vector<int> order(objs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  int stacked = -1;
  if (!ycb) {
    if (objs.size() >= 2) stacked = 1;
  } else {
    std::vector<int> boxes;
    for (std::size_t i = 0; i < objs.size(); ++i) {
      if (objs[i].obj.class_name.find("box") != std::string::npos) boxes.push_back(static_cast<int>(i));
    }
    if (boxes.size() >= 2) {
      auto area = [&](int i) { return objs[i].fp.half.x() * objs[i].fp.half.y(); };
      if (area(boxes[0]) < area(boxes[1])) std::swap(boxes[0], boxes[1]);
      std::swap(order[0], order[static_cast<std::size_t>(std::find(order.begin(), order.end(), boxes[0]) - order.begin())]);
      stacked = boxes[1];
    }
  }
  std::vector<Footprint> floor;
  Placed& first = objs[static_cast<std::size_t>(order[0])];
  first.fp.centre = {rng.uniform(-0.02, 0.02), rng.uniform(-0.02, 0.02)};
  first.fp.yaw = rng.uniform(0, kPi);
  first.obj.T_world_obj = pose_of(first, 0.0);
  floor.push_back(first.fp);
  if (stacked >= 0 && !stack(first, objs[static_cast<std::size_t>(stacked)], rng)) stacked = -1;
  if (stacked >= 0) {
    Placed& top = objs[static_cast<std::size_t>(stacked)];
    top.obj.T_world_obj = pose_of(top, first.height);
  }
  for (std::size_t i = 1; i < order.size(); ++i) {
    Placed& p = objs[static_cast<std::size_t>(order[i])];
    if (order[i] == stacked) continue;
    place_touching(p, floor, rng);
    p.obj.T_world_obj = pose_of(p, 0.0);
    floor.push_back(p.fp);
    slider = order[i];
  }
  return floor;
}

/// The slide of SceneParams::slide_m: along the table's x axis, away from the other objects.
void add_slide(Scene& scene, std::size_t i, const SceneParams& params) {
  SceneObject& o = scene.objects[i];
  const Eigen::Vector3d c(o.T_world_obj.translation().x(), o.T_world_obj.translation().y(), 0);
  double others = 0;
  for (std::size_t k = 0; k < scene.labelled(); ++k)
    if (k != i) others += scene.objects[k].T_world_obj.translation().x() / static_cast<double>(scene.labelled() - 1);
  const Eigen::Vector3d dir(c.x() >= others ? 1.0 : -1.0, 0, 0);
  const int moving = std::max(1, params.frames - params.slide_start);
  for (int f = 0; f < params.frames; ++f) {
    const double s = std::clamp(static_cast<double>(f - params.slide_start + 1) / moving, 0.0, 1.0);
    const Eigen::Isometry3d M = Eigen::Translation3d(c + s * params.slide_m * dir) *
                                Eigen::AngleAxisd(s * params.slide_yaw_deg * kPi / 180, Eigen::Vector3d::UnitZ()) *
                                Eigen::Translation3d(-c);
    o.T_world_obj_frames.push_back(M * o.T_world_obj);
  }
}

/// Camera poses around the bounding sphere of the labelled objects.
std::vector<Eigen::Isometry3d> camera_path(const Scene& scene, const SceneParams& params, Rng& rng) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& o : scene.objects) centre += sphere(o).first;
  centre /= static_cast<double>(scene.objects.size());
  double rho = 0;
  for (const auto& o : scene.objects) {
    const auto [c, r] = sphere(o);
    rho = std::max(rho, (c - centre).norm() + r);
  }
  const double half_fov = std::atan(0.5 * std::min(params.width / params.K.fx, params.height / params.K.fy));
  const double dist = std::max(rng.uniform(0.9, 1.05), 1.1 * rho / std::tan(half_fov));
  const double elev = rng.uniform(35, 50) * kPi / 180, az0 = rng.uniform(-15, 15) * kPi / 180;
  std::vector<Eigen::Isometry3d> path;
  for (int f = 0; f < params.frames; ++f) {
    double az = az0;
    if (params.motion == Motion::Orbit && params.frames > 1) {
      az += params.orbit_arc_deg * kPi / 180 * (static_cast<double>(f) / (params.frames - 1) - 0.5);
    }
    const Eigen::Vector3d eye =
        centre + dist * Eigen::Vector3d(std::sin(az) * std::cos(elev), -std::cos(az) * std::cos(elev), std::sin(elev));
    path.push_back(look_at(eye, centre));
  }
  return path;
}

/// Clutter on the table behind the objects (never in front of one from any camera), then the
/// table and the wall at its back edge.
void add_surroundings(Scene& scene, const std::vector<Footprint>& floor, Rng& rng) {
  double y_far = -std::numeric_limits<double>::infinity();
  for (const auto& f : floor) y_far = std::max(y_far, f.centre.y() + f.bounding_radius());
  y_far += 0.12;
  const double y_wall = y_far + rng.uniform(0.25, 0.40);
  std::vector<Footprint> clutter_fp;
  const int n_clutter = rng.uniform_int(3, 5);
  for (int c = 0; c < n_clutter; ++c) {
    const bool box = rng.bernoulli(0.5);
    const double w = rng.uniform(0.06, 0.14), d = rng.uniform(0.05, 0.12), h = rng.uniform(0.08, 0.25);
    Footprint fp;
    fp.circle = !box;
    fp.radius = 0.5 * w;
    fp.half = {0.5 * w, 0.5 * d};
    fp.yaw = rng.uniform(0, kPi);
    bool ok = false;
    for (int t = 0; t < 30 && !ok; ++t) {
      fp.centre = {rng.uniform(-0.45, 0.45), rng.uniform(y_far + fp.bounding_radius(), y_wall - fp.bounding_radius())};
      ok = true;
      for (const auto& o : clutter_fp) ok = ok && !detail::overlap(o, fp, 0.01);
    }
    const Rgb8 base = random_colour(rng, 50, 210);
    if (!ok) continue;
    SceneObject o = furniture("clutter", box ? make_box(w, d, h) : make_can(0.5 * w, h),
                              Eigen::Vector3d(fp.centre.x(), fp.centre.y(), 0), material(base, base, Pattern::Plain));
    o.T_world_obj.linear() = Eigen::AngleAxisd(fp.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const auto [cc, cr] = sphere(o);
    bool hides = false;  // could it be in front of a labelled object from some camera?
    for (const auto& T : scene.T_cam_world) {
      const Eigen::Vector3d eye = T.inverse().translation();
      for (std::size_t i = 0; i < scene.labelled() && !hides; ++i) {
        const auto [oc, orad] = sphere(scene.objects[i]);
        hides = (eye - cc).norm() - cr <= (eye - oc).norm() + orad;
      }
    }
    if (hides) continue;
    clutter_fp.push_back(fp);
    scene.objects.push_back(std::move(o));
  }
  // Table top and front edge, and the wall's face: single-sided quads (the core rasteriser's
  // cost grows with the screen area of every face, hidden ones too).
  const double table_front = -0.6, table_depth = y_wall - table_front;
  const Material wood = material({186, 156, 118}, {170, 140, 102}, Pattern::Checker, 0.05);
  scene.objects.push_back(
      furniture("table", make_quad(1.4, table_depth), Eigen::Vector3d(0, table_front + 0.5 * table_depth, 0), wood));
  const Eigen::Matrix3d face_front = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  SceneObject edge = furniture("table", make_quad(1.4, 0.04), Eigen::Vector3d(0, table_front, -0.02), wood);
  edge.T_world_obj.linear() = face_front;  // +z -> -y: faces the camera
  scene.objects.push_back(std::move(edge));
  SceneObject wall = furniture("wall", make_quad(2.4, 1.8), Eigen::Vector3d(0, y_wall, 0.1),
                               material({205, 205, 198}, {205, 205, 198}, Pattern::Plain));
  wall.T_world_obj.linear() = face_front;
  scene.objects.push_back(std::move(wall));
}

}  // namespace

Scene build_scene(const SceneParams& params) {
  params.validate();
  Rng rng(mix_seed(params.seed, 0x5ce7e));
  Scene scene;
  scene.K = params.K;
  scene.width = params.width;
  scene.height = params.height;
  std::vector<Placed> objs = make_objects(params, rng);
  const bool textured = !params.textured_models_dir.empty();
  int slider = -1;
  const std::vector<Footprint> floor = place_objects(objs, textured || !params.models_dir.empty(), rng, slider);
  for (std::size_t i = 0; i < objs.size(); ++i) {
    if (!textured) objs[i].obj.class_id = static_cast<int>(i) + 1;  // textured: the YCB-Video id
    scene.objects.push_back(std::move(objs[i].obj));
  }
  if (textured) {  // the only shading that reads UV textures; the tabletop's light, no shadows
    scene.shading = Shading::BlinnPhong;
    scene.lighting.ambient = Eigen::Vector3d::Constant(scene.ambient);
    scene.lighting.light = Eigen::Vector3d::Constant(1 - scene.ambient);
  }
  scene.T_cam_world = camera_path(scene, params, rng);
  add_surroundings(scene, floor, rng);
  if (params.slide_m > 0) {
    if (slider < 0) throw std::invalid_argument("SceneParams: slide_m needs two objects on the table");
    add_slide(scene, static_cast<std::size_t>(slider), params);
  }
  return scene;
}

}  // namespace objrecon::synth
