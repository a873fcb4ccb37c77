// `objrecon synth`: a synthetic tabletop recording in the YCB-Video layout, with exact ground
// truth and a sensor-noise model.
#pragma once

#include <cstdint>
#include <string>

namespace objrecon::app {

struct SynthCliOptions {
  std::string out;                ///< Output folder (required).
  int objects = 6;                ///< Labelled objects, 1..50.
  int frames = 10;                ///< Frames, >= 1.
  std::uint64_t seed = 1;
  std::string sensor = "kinect2";  ///< kinect2|xtion|ideal.
  std::string motion = "static";   ///< static|orbit.
  double slide = 0;                ///< Tabletop: one object slides this far, metres (0 = none).
  int slide_start = 0;             ///< First frame that has moved.
  std::string models;             ///< YCB models folder; empty = built-in shapes.
  int threads = 1;                ///< Frames rendered at once.
  std::string layout = "tabletop";  ///< tabletop|ycb-train|office.
  // ycb-train and office layouts:
  /// Textured YCB models folder (<class>/textured.obj): required by ycb-train and office;
  /// tabletop: its labelled objects are textured YCB models (empty = built-in shapes).
  std::string models_textured;
  int objects_min = 3, objects_max = 8;
  int distractors_min = 0, distractors_max = 4;
  int frames_per_layout = 1;
};

/// Generates the recording, shows progress on stderr and a summary line; returns 0, or 1 after
/// printing one "error: <message>" line.
int run_synth_command(const SynthCliOptions& options);

}  // namespace objrecon::app
