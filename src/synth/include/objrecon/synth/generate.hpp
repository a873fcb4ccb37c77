// `objrecon synth`: builds a scene, renders every frame with a sensor model and writes the
// recording in the YCB-Video layout (ycbv_writer.hpp) plus synth.json (the parameters).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "objrecon/synth/frame.hpp"
#include "objrecon/synth/office.hpp"
#include "objrecon/synth/scene.hpp"
#include "objrecon/synth/ycb_train.hpp"

namespace objrecon::synth {

/// Tabletop: one scene (SceneParams), a camera path over it. YcbTrain: every frame (or every
/// frames_per_layout frames) a new scene of textured YCB models (TrainLayoutParams). Office: a
/// room with desk, shelf, chair and objects on all three supports (OfficeParams).
enum class Layout { Tabletop, YcbTrain, Office };
[[nodiscard]] Layout parse_layout(const std::string& s);  ///< "tabletop|ycb-train|office"; throws.
[[nodiscard]] std::string to_string(Layout l);

struct SynthParams {
  std::filesystem::path out_dir;  ///< Created if missing; see generate() for a non-empty one.
  Layout layout = Layout::Tabletop;
  SceneParams scene;              ///< Tabletop layout.
  TrainLayoutParams train;        ///< YcbTrain layout.
  OfficeParams office;            ///< Office layout.
  /// Office layout: objects with fewer visible pixels in a frame are left out of its poses
  /// (meta.mat), so that an object hidden behind furniture is not a GT object of that frame.
  int office_min_visible_pixels = 150;
  SensorParams sensor;
  int threads = 1;                ///< Frames rendered at once, >= 1. Output does not depend on it.
  void validate() const;          ///< Throws std::invalid_argument.
};

struct SynthSummary {
  std::size_t frames = 0;
  std::vector<std::string> class_names;  ///< By class id; entry 0 is "".
  std::filesystem::path out_dir;
};

/// Called after each frame is written, with (frames written, total); serialised.
using SynthProgress = std::function<void(std::size_t done, std::size_t total)>;

/// Writes the recording. `out_dir` must be missing, empty, or an earlier synth output (it
/// holds synth.json), whose frame files and models/ are then replaced. Same parameters ->
/// same bytes. Throws std::invalid_argument for bad parameters and io::IoError (naming the
/// path) for a folder that cannot be used or a file that cannot be written.
[[nodiscard]] SynthSummary generate(const SynthParams& params, const SynthProgress& progress = {});

/// synth.json: the parameters and class names, as written by generate() (tabletop layout).
[[nodiscard]] std::string synth_json(const SynthParams& params, const Scene& scene);

/// One frame of the YcbTrain layout: frame `index` of build_train_scene's layout
/// index / frames_per_layout, rendered with its sensor noise seeded from (seed, index); poses
/// of objects with no visible pixel are dropped.
[[nodiscard]] SynthFrame render_train_frame(const std::vector<TexturedModel>& models, const SynthParams& params,
                                            std::size_t index);

/// Frame stem of frame `index`: six digits, "000000".
[[nodiscard]] std::string frame_id(std::size_t index);

}  // namespace objrecon::synth
