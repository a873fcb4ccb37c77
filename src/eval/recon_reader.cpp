#include "objrecon/eval/recon_reader.hpp"

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/io/image_io.hpp"
#include "objrecon/io/mesh_io.hpp"

namespace objrecon::eval {

namespace {

using nlohmann::json;

std::filesystem::path file_of(const std::filesystem::path& dir, const std::string& fid, const char* suffix) {
  return dir / (fid + suffix);
}

double number_or_nan(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::numeric_limits<double>::quiet_NaN();
  return it->get<double>();
}

std::map<std::string, double> stage_times(const json& j) {
  std::map<std::string, double> out;
  const auto it = j.find("stage_ms");
  if (it == j.end() || !it->is_object()) return out;
  for (const auto& [name, value] : it->items()) {
    if (value.is_number()) out[name] = value.get<double>();
  }
  return out;
}

std::vector<ReconInstance> parse_meta(const std::filesystem::path& path, ReconFrame& frame) {
  json j;
  try {
    j = json::parse(io::read_file_bytes(path));
  } catch (const json::exception& e) {
    throw io::IoError(path.string() + ": invalid JSON (" + e.what() + ")");
  }
  if (!j.is_object() || !j.contains("instances") || !j["instances"].is_array()) {
    throw io::IoError(path.string() + ": no \"instances\" array");
  }
  frame.stage_ms = stage_times(j);
  if (const auto u = j.find("units"); u != j.end()) {
    if (!u->is_string()) throw io::IoError(path.string() + ": \"units\" is not a string");
    frame.units = u->get<std::string>();
  }
  if (frame.units != "metres") {
    throw io::IoError(path.string() + ": points are in units \"" + frame.units +
                      "\"; metric evaluation needs \"metres\" (run without --normalize)");
  }
  std::vector<ReconInstance> out;
  for (const auto& e : j["instances"]) {
    if (!e.is_object() || !e.contains("id") || !e["id"].is_number_integer() || e["id"].get<long long>() < 1 ||
        e["id"].get<long long>() > 65535) {
      throw io::IoError(path.string() + ": an instance without a valid \"id\" (1..65535)");
    }
    ReconInstance r;
    r.id = static_cast<std::uint16_t>(e["id"].get<long long>());
    if (e.contains("class_id") && e["class_id"].is_number_integer()) r.class_id = e["class_id"].get<int>();
    if (e.contains("class_name") && e["class_name"].is_string()) r.class_name = e["class_name"].get<std::string>();
    r.score = number_or_nan(e, "score");
    r.w = number_or_nan(e, "w");
    r.k = number_or_nan(e, "k");
    r.kept = number_or_nan(e, "kept");
    r.dropped = number_or_nan(e, "dropped");
    r.stage_ms = stage_times(e);
    out.push_back(r);
  }
  return out;
}

}  // namespace

bool has_recon_frame(const std::filesystem::path& dir, const std::string& frame_id) {
  return std::filesystem::is_regular_file(file_of(dir, frame_id, ".json"));
}

ReconFrame read_recon_frame(const std::filesystem::path& dir, const std::string& frame_id, int width, int height) {
  ReconFrame f;
  f.meta = parse_meta(file_of(dir, frame_id, ".json"), f);
  const auto png = file_of(dir, frame_id, "-instances.png");
  f.instances = io::read_label_png16(png);
  if (!f.instances.same_size(width, height)) {
    std::ostringstream os;
    os << png.string() << ": image is " << f.instances.width << "x" << f.instances.height << ", the frame is "
       << width << "x" << height;
    throw io::IoError(os.str());
  }
  const auto ply = file_of(dir, frame_id, ".ply");
  f.points = io::read_ply(ply);
  for (const auto& p : f.points) {
    if (!f.instances.inside(p.u, p.v)) {
      std::ostringstream os;
      os << ply.string() << ": point pixel (" << p.u << ", " << p.v << ") outside the " << width << "x" << height
         << " frame";
      throw io::IoError(os.str());
    }
  }
  return f;
}

void check_models(const std::filesystem::path& models_dir, const std::vector<std::string>& class_names) {
  for (const auto& name : class_names) {
    if (!name.empty()) io::check_obj(models_dir / name / "textured_simple.obj");
  }
}

void check_inputs(const std::filesystem::path& dir, const std::optional<std::filesystem::path>& models_dir,
                  const std::vector<std::string>& class_names) {
  if (models_dir) check_models(*models_dir, class_names);
  std::error_code ec;
  for (std::filesystem::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const auto& p = it->path();
    if (p.extension() != ".json") continue;
    const auto ply = file_of(dir, p.stem().string(), ".ply");
    if (std::filesystem::is_regular_file(ply)) (void)io::check_ply(ply);
  }
}

}  // namespace objrecon::eval
