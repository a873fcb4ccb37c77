#include "objrecon/synth/generate.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdio>
#include <exception>
#include <functional>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "objrecon/io/atomic_file.hpp"
#include "objrecon/io/frame_source.hpp"
#include "objrecon/synth/ycbv_writer.hpp"

namespace objrecon::synth {
namespace {

namespace fs = std::filesystem;

/// NNNNNN-{color,depth,depth-gt,label}.png or NNNNNN-meta.mat.
bool is_frame_file(const std::string& name) {
  if (name.size() < 7 || name[6] != '-') return false;
  for (int i = 0; i < 6; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return false;
  }
  const std::string rest = name.substr(7);
  return rest == "color.png" || rest == "depth.png" || rest == "depth-gt.png" || rest == "label.png" ||
         rest == "meta.mat";
}

/// Makes `dir` ready: created, or emptied of an earlier synth output.
void prepare(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) {
    fs::create_directories(dir, ec);
    if (ec) throw io::IoError(dir.string() + ": cannot create folder (" + ec.message() + ")");
    return;
  }
  if (!fs::is_directory(dir, ec)) throw io::IoError(dir.string() + ": exists and is not a folder");
  if (fs::is_empty(dir, ec)) return;
  if (!fs::is_regular_file(dir / "synth.json", ec)) {
    throw io::IoError(dir.string() + ": folder is not empty and holds no synth.json (not an earlier synth "
                      "output); choose an empty or new folder");
  }
  std::vector<fs::path> stale;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (is_frame_file(it->path().filename().string())) stale.push_back(it->path());
  }
  if (ec) throw io::IoError(dir.string() + ": cannot list folder (" + ec.message() + ")");
  for (const auto& p : stale) {
    if (!fs::remove(p, ec) && ec) throw io::IoError(p.string() + ": cannot remove (" + ec.message() + ")");
  }
  fs::remove_all(dir / "models", ec);
  if (ec) throw io::IoError((dir / "models").string() + ": cannot remove (" + ec.message() + ")");
}

void write_models(const fs::path& dir, const Scene& scene) {
  for (const auto& o : scene.objects) {
    if (o.class_id == 0) continue;
    const fs::path folder = dir / "models" / o.class_name;
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw io::IoError(folder.string() + ": cannot create folder (" + ec.message() + ")");
    if (o.source_model.empty()) {
      write_obj(folder / "textured_simple.obj", o.mesh, "objrecon synth " + o.kind + ", metres, z up");
    } else {
      io::write_bytes_atomic(folder / "textured_simple.obj", io::read_file_bytes(o.source_model));
    }
  }
}

/// Sub-folders of `dir` with textured.obj, sorted: class id i is the i-th (load_textured_models).
std::vector<std::string> textured_names(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code e2;
    if (it->is_directory(e2) && fs::is_regular_file(it->path() / "textured.obj", e2))
      names.push_back(it->path().filename().string());
  }
  if (ec) throw io::IoError(dir.string() + ": cannot list the textured models folder (" + ec.message() + ")");
  std::sort(names.begin(), names.end());
  return names;
}

/// Every textured model, so that class id i = the i-th sorted folder of models/ here too.
void write_textured_models(const fs::path& out, const fs::path& dir) {
  for (const auto& name : textured_names(dir)) {
    const fs::path folder = out / "models" / name;
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw io::IoError(folder.string() + ": cannot create folder (" + ec.message() + ")");
    io::write_bytes_atomic(folder / "textured_simple.obj", io::read_file_bytes(dir / name / "textured.obj"));
  }
}

/// Runs job(i) for every frame i < total on `threads` threads (the calling one included),
/// reporting progress after each; the first exception stops the others and is rethrown.
void for_each_frame(std::size_t total, int threads, const SynthProgress& progress,
                    const std::function<void(std::size_t)>& job) {
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mutex;
  std::exception_ptr error;
  auto work = [&] {
    for (std::size_t i = next++; i < total; i = next++) {
      try {
        job(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next = total;
        return;
      }
      const std::lock_guard<std::mutex> lock(mutex);
      ++done;
      if (progress && !error) progress(done, total);
    }
  };
  const int n = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), total));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

/// Class names by id; entry 0 is "".
std::vector<std::string> class_names(const std::vector<TexturedModel>& models) {
  std::vector<std::string> names{""};
  for (const auto& m : models) names.push_back(m.name);
  return names;
}

std::string train_json(const SynthParams& params, const std::vector<TexturedModel>& models) {
  using nlohmann::json;
  const TrainLayoutParams& t = params.train;
  json j;
  j["generator"] = "objrecon synth";
  j["layout"] = to_string(params.layout);
  j["seed"] = t.seed;
  j["frames"] = t.frames;
  j["frames_per_layout"] = t.frames_per_layout;
  j["objects"] = {t.objects_min, t.objects_max};
  j["distractors"] = {t.distractors_min, t.distractors_max};
  j["stack_share"] = t.stack_share;
  j["upright_share"] = t.upright_share;
  j["distance_m"] = {t.distance_min_m, t.distance_max_m};
  j["elevation_deg"] = {t.elevation_min_deg, t.elevation_max_deg};
  j["models_textured_dir"] = t.models_dir.string();
  j["sensor"] = to_string(params.sensor.kind);
  j["factor_depth"] = kFactorDepth;
  j["class_names"] = class_names(models);
  j["intrinsics"] = {{"fx", t.K.fx}, {"fy", t.K.fy}, {"cx", t.K.cx}, {"cy", t.K.cy},
                     {"width", t.width}, {"height", t.height}};
  return j.dump(2) + "\n";
}

SynthSummary generate_train(const SynthParams& params, const SynthProgress& progress) {
  const std::vector<TexturedModel> models = load_textured_models(params.train.models_dir, params.threads);
  prepare(params.out_dir);
  io::write_text_atomic(params.out_dir / "synth.json", train_json(params, models));
  for (const auto& m : models) {  // every class, so that class id i = i-th sorted folder here too
    const fs::path folder = params.out_dir / "models" / m.name;
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw io::IoError(folder.string() + ": cannot create folder (" + ec.message() + ")");
    io::write_bytes_atomic(folder / "textured_simple.obj", io::read_file_bytes(m.obj_path));
  }
  const auto total = static_cast<std::size_t>(params.train.frames);
  for_each_frame(total, params.threads, progress, [&](std::size_t i) {
    write_frame(params.out_dir, frame_id(i), render_train_frame(models, params, i));
  });
  return {total, class_names(models), params.out_dir};
}

/// Drops the poses of objects with fewer than min_pixels label pixels.
void drop_hidden(SynthFrame& f, int min_pixels) {
  std::vector<int> count(65536, 0);
  for (const std::uint16_t c : f.label.data) ++count[c];
  std::vector<ObjectPose> kept;
  for (const auto& p : f.poses) {
    if (count[static_cast<std::size_t>(p.class_id) & 0xffff] >= min_pixels) kept.push_back(p);
  }
  f.poses = std::move(kept);
}

std::string office_json(const SynthParams& params, const Scene& scene) {
  using nlohmann::json;
  const OfficeParams& o = params.office;
  json j;
  j["generator"] = "objrecon synth";
  j["layout"] = to_string(params.layout);
  j["seed"] = o.seed;
  j["frames"] = o.frames;
  j["desk_objects"] = {o.desk_objects_min, o.desk_objects_max};
  j["shelf_objects"] = {o.shelf_objects_min, o.shelf_objects_max};
  j["floor_objects"] = {o.floor_objects_min, o.floor_objects_max};
  j["builtin_share"] = o.builtin_share;
  j["distance_m"] = {o.distance_min_m, o.distance_max_m};
  j["elevation_deg"] = {o.elevation_min_deg, o.elevation_max_deg};
  j["min_visible_pixels"] = params.office_min_visible_pixels;
  j["models_textured_dir"] = o.models_dir.string();
  j["sensor"] = to_string(params.sensor.kind);
  j["factor_depth"] = kFactorDepth;
  j["class_names"] = scene.class_names();
  j["intrinsics"] = {{"fx", o.K.fx}, {"fy", o.K.fy}, {"cx", o.K.cx}, {"cy", o.K.cy},
                     {"width", o.width}, {"height", o.height}};
  return j.dump(2) + "\n";
}

SynthSummary generate_office(const SynthParams& params, const SynthProgress& progress) {
  const std::vector<TexturedModel> models = load_textured_models(params.office.models_dir, params.threads);
  const Scene scene = build_office_scene(models, params.office);
  prepare(params.out_dir);
  io::write_text_atomic(params.out_dir / "synth.json", office_json(params, scene));
  write_models(params.out_dir, scene);
  const std::size_t total = scene.T_cam_world.size();
  for_each_frame(total, params.threads, progress, [&](std::size_t i) {
    SynthFrame f = render_frame(scene, i, params.sensor, mix_seed(params.office.seed, i));
    drop_hidden(f, params.office_min_visible_pixels);
    write_frame(params.out_dir, frame_id(i), f);
  });
  return {total, scene.class_names(), params.out_dir};
}

}  // namespace

Layout parse_layout(const std::string& s) {
  if (s == "tabletop") return Layout::Tabletop;
  if (s == "ycb-train") return Layout::YcbTrain;
  if (s == "office") return Layout::Office;
  throw std::invalid_argument("unknown layout '" + s + "' (expected tabletop, ycb-train or office)");
}

std::string to_string(Layout l) {
  switch (l) {
    case Layout::Tabletop: return "tabletop";
    case Layout::YcbTrain: return "ycb-train";
    case Layout::Office: return "office";
  }
  return "tabletop";
}

void SynthParams::validate() const {
  if (out_dir.empty()) throw std::invalid_argument("SynthParams: out_dir is empty");
  if (threads < 1) throw std::invalid_argument("SynthParams: threads must be >= 1");
  if (layout == Layout::Tabletop) {
    scene.validate();
  } else if (layout == Layout::YcbTrain) {
    train.validate();
  } else {
    office.validate();
    if (office_min_visible_pixels < 0) throw std::invalid_argument("SynthParams: office_min_visible_pixels must be >= 0");
  }
  sensor.validate();
}

std::string frame_id(std::size_t index) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "%06zu", index);
  return buf;
}

std::string synth_json(const SynthParams& params, const Scene& scene) {
  using nlohmann::json;
  const auto& sl = params.sensor.xtion;
  const auto& tf = params.sensor.kinect2;
  json j;
  j["generator"] = "objrecon synth";
  j["seed"] = params.scene.seed;
  j["objects"] = params.scene.objects;
  j["frames"] = params.scene.frames;
  j["motion"] = to_string(params.scene.motion);
  if (params.scene.slide_m > 0)
    j["slide"] = {{"metres", params.scene.slide_m}, {"start", params.scene.slide_start}, {"yaw_deg", params.scene.slide_yaw_deg}};
  j["models_dir"] = params.scene.models_dir.string();
  std::vector<std::string> names = scene.class_names();
  if (!params.scene.textured_models_dir.empty()) {
    j["models_textured_dir"] = params.scene.textured_models_dir.string();
    names = textured_names(params.scene.textured_models_dir);  // every class, as in models/
    names.insert(names.begin(), "");
  }
  j["sensor"] = to_string(params.sensor.kind);
  j["factor_depth"] = kFactorDepth;
  j["class_names"] = names;
  j["intrinsics"] = {{"fx", scene.K.fx}, {"fy", scene.K.fy}, {"cx", scene.K.cx}, {"cy", scene.K.cy},
                     {"width", scene.width}, {"height", scene.height}};
  if (params.sensor.kind == SensorKind::Xtion) {
    j["xtion"] = {{"ir_focal_px", sl.ir_focal_px}, {"baseline_m", sl.baseline_m},
                  {"disparity_sigma_px", sl.disparity_sigma_px}, {"disparity_step_px", sl.disparity_step_px},
                  {"lateral_sigma_px", sl.lateral_sigma_px}, {"max_incidence_deg", sl.max_incidence_deg},
                  {"min_ir_albedo", sl.min_ir_albedo}, {"dropout", sl.dropout},
                  {"range_m", {sl.min_depth_m, sl.max_depth_m}}, {"sigma_1m_m", sl.expected_sigma_m(1.0)},
                  {"sigma_2m_m", sl.expected_sigma_m(2.0)}};
  }
  if (params.sensor.kind == SensorKind::Kinect2) {
    j["kinect2"] = {{"size", {tf.width, tf.height}}, {"fx", tf.K.fx}, {"fy", tf.K.fy}, {"cx", tf.K.cx},
                    {"cy", tf.K.cy}, {"position_m", {tf.position_m.x(), tf.position_m.y(), tf.position_m.z()}},
                    {"axial_mm", {tf.a0_mm, tf.a1_mm, tf.a2_mm, tf.a3_mm}}, {"border_gain", tf.border_gain},
                    {"flying_share", tf.flying_share}, {"multipath_gain_m", tf.multipath_gain_m},
                    {"grazing_deg", {tf.grazing_start_deg, tf.grazing_end_deg}}, {"min_amplitude", tf.min_amplitude},
                    {"dropout", tf.dropout}, {"quantum_m", tf.quantum_m}, {"range_m", {tf.min_depth_m, tf.max_depth_m}},
                    {"sigma_1m_m", tf.axial_sigma_m(1.0, 0, 0)}, {"sigma_2m_m", tf.axial_sigma_m(2.0, 0, 0)}};
  }
  return j.dump(2) + "\n";
}

SynthSummary generate(const SynthParams& params, const SynthProgress& progress) {
  params.validate();
  if (params.layout == Layout::YcbTrain) return generate_train(params, progress);
  if (params.layout == Layout::Office) return generate_office(params, progress);
  const Scene scene = build_scene(params.scene);
  prepare(params.out_dir);
  // First, so that an interrupted run leaves a folder that the next run may reuse.
  io::write_text_atomic(params.out_dir / "synth.json", synth_json(params, scene));
  if (params.scene.textured_models_dir.empty()) {
    write_models(params.out_dir, scene);
  } else {
    write_textured_models(params.out_dir, params.scene.textured_models_dir);
  }
  const std::size_t total = scene.T_cam_world.size();
  for_each_frame(total, params.threads, progress, [&](std::size_t i) {
    write_frame(params.out_dir, frame_id(i), render_frame(scene, i, params.sensor, params.scene.seed));
  });
  return {total, scene.class_names(), params.out_dir};
}

SynthFrame render_train_frame(const std::vector<TexturedModel>& models, const SynthParams& params, std::size_t index) {
  const std::size_t per = static_cast<std::size_t>(params.train.frames_per_layout);
  const Scene scene = build_train_scene(models, params.train, index / per);
  SynthFrame f = render_frame(scene, index % per, params.sensor, mix_seed(params.train.seed, index));
  std::vector<char> visible(256, 0);
  for (const std::uint16_t c : f.label.data) visible[c & 255] = 1;
  std::vector<ObjectPose> kept;
  for (const auto& p : f.poses) {
    if (visible[static_cast<std::size_t>(p.class_id) & 255]) kept.push_back(p);
  }
  f.poses = std::move(kept);
  return f;
}

}  // namespace objrecon::synth
