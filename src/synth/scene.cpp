#include <cmath>
#include <stdexcept>

#include "objrecon/synth/scene.hpp"

namespace objrecon::synth {

std::vector<std::string> Scene::class_names() const {
  std::vector<std::string> names{""};
  for (const auto& o : objects) {
    if (o.class_id <= 0) continue;
    const auto id = static_cast<std::size_t>(o.class_id);
    if (names.size() <= id) names.resize(id + 1);
    names[id] = o.class_name;
  }
  return names;
}

std::size_t Scene::labelled() const {
  std::size_t n = 0;
  for (const auto& o : objects) n += o.class_id > 0 ? 1 : 0;
  return n;
}

Motion parse_motion(const std::string& s) {
  if (s == "static") return Motion::Static;
  if (s == "orbit") return Motion::Orbit;
  throw std::invalid_argument("unknown motion '" + s + "' (expected static or orbit)");
}

std::string to_string(Motion m) { return m == Motion::Static ? "static" : "orbit"; }

Intrinsics ycbv_intrinsics() {
  Intrinsics K;
  K.fx = 1066.778;
  K.fy = 1067.487;
  K.cx = 312.9869;
  K.cy = 241.3109;
  return K;
}

void SceneParams::validate() const {
  if (objects < 1 || objects > 50) {
    throw std::invalid_argument("SceneParams: objects must be in 1..50, got " + std::to_string(objects));
  }
  if (frames < 1) throw std::invalid_argument("SceneParams: frames must be >= 1, got " + std::to_string(frames));
  if (!(orbit_arc_deg >= 0 && orbit_arc_deg <= 180)) {
    throw std::invalid_argument("SceneParams: orbit_arc_deg must be in [0, 180]");
  }
  if (!(slide_m >= 0 && slide_m <= 0.5)) throw std::invalid_argument("SceneParams: slide_m must be in [0, 0.5]");
  if (slide_start < 0) throw std::invalid_argument("SceneParams: slide_start must be >= 0");
  if (!std::isfinite(slide_yaw_deg)) throw std::invalid_argument("SceneParams: slide_yaw_deg must be finite");
  if (width <= 0 || height <= 0 || width > 4096 || height > 4096) {
    throw std::invalid_argument("SceneParams: image size must be in 1..4096");
  }
  if (!models_dir.empty() && !textured_models_dir.empty()) {
    throw std::invalid_argument("SceneParams: models_dir and textured_models_dir are exclusive");
  }
  K.validate();
}

}  // namespace objrecon::synth
