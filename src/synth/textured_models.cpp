#include "objrecon/synth/textured_models.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/mesh_io.hpp"
#include "objrecon/synth/shading.hpp"

namespace objrecon::synth {
namespace {

namespace fs = std::filesystem;

/// The texture file named by the `map_Kd` line of an MTL file, or texture_map.png.
fs::path texture_path(const fs::path& folder) {
  const fs::path mtl = folder / "textured.mtl";
  std::error_code ec;
  if (fs::is_regular_file(mtl, ec)) {
    const std::string text = io::read_file_bytes(mtl);
    std::size_t pos = 0;
    while (pos < text.size()) {
      std::size_t eol = text.find('\n', pos);
      if (eol == std::string::npos) eol = text.size();
      std::string line = text.substr(pos, eol - pos);
      pos = eol + 1;
      const std::size_t k = line.find_first_not_of(" \t");
      if (k == std::string::npos || line.compare(k, 6, "map_Kd") != 0) continue;
      line = line.substr(k + 6);
      const std::size_t b = line.find_first_not_of(" \t"), e = line.find_last_not_of(" \t\r");
      if (b != std::string::npos) return folder / line.substr(b, e - b + 1);
    }
  }
  return folder / "texture_map.png";
}

TexturedModel load_one(const fs::path& folder, const std::string& name, int class_id, const RestingPoseParams& rest) {
  TexturedModel m;
  m.name = name;
  m.class_id = class_id;
  m.obj_path = folder / "textured.obj";
  m.mesh = io::read_obj(m.obj_path);
  if (!m.mesh.has_uvs()) throw io::IoError(m.obj_path.string() + ": OBJ has no texture coordinates (vt) on its faces");
  const fs::path tex = texture_path(folder);
  m.texture = std::make_shared<const ColorImage>(io::read_color(tex));
  double lum = 0;
  for (const Rgb8& c : m.texture->data) lum += 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b;
  m.ir_albedo = 0.15 + 0.75 * lum / (255.0 * static_cast<double>(std::max<std::size_t>(1, m.texture->size())));
  m.shadow_mesh = std::make_shared<const TriangleMesh>(clustered(m.mesh, 0.006));
  m.com = centre_of_mass(m.mesh);
  m.rests = resting_poses(m.mesh, rest);
  if (m.rests.empty()) throw io::IoError(m.obj_path.string() + ": no stable resting pose found");
  return m;
}

}  // namespace

std::vector<TexturedModel> load_textured_models(const fs::path& dir, int threads, const RestingPoseParams& rest) {
  if (threads < 1) throw std::invalid_argument("load_textured_models: threads must be >= 1");
  rest.validate();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw io::IoError(dir.string() + ": textured models folder does not exist");
  std::vector<std::string> names;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e2;
    if (it->is_directory(e2) && fs::is_regular_file(it->path() / "textured.obj", e2)) {
      names.push_back(it->path().filename().string());
    }
  }
  if (ec) throw io::IoError(dir.string() + ": cannot list textured models folder (" + ec.message() + ")");
  if (names.empty()) throw io::IoError(dir.string() + ": holds no <class>/textured.obj");
  std::sort(names.begin(), names.end());
  std::vector<TexturedModel> models(names.size());
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto work = [&] {
    for (std::size_t i = next++; i < names.size(); i = next++) {
      try {
        models[i] = load_one(dir / names[i], names[i], static_cast<int>(i) + 1, rest);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next = names.size();
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(threads, static_cast<int>(names.size())); ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  return models;
}

SceneObject scene_object(const TexturedModel& m) {
  SceneObject o;
  o.mesh = m.mesh;
  o.class_id = m.class_id;
  o.class_name = m.name;
  o.kind = "model";
  o.source_model = m.obj_path;
  o.material.texture = m.texture;
  o.material.ir_albedo = m.ir_albedo;
  o.shadow_mesh = m.shadow_mesh;
  return o;
}

}  // namespace objrecon::synth
