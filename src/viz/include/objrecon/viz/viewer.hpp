// The interactive window (GLFW, OpenGL 3.3 core). It draws on the calling thread and takes
// scenes from a LatestMailbox that the pipeline fills from its own thread; the pipeline never
// waits for it.
//
// Mouse: left drag orbits, right (or shift+left) drag pans, wheel zooms.
// Keys:  1 raw, 2 VJTR, 3 BCC-Drop, 4 dropped outliers in red; C true/instance colours;
//        V front/top/orbit view; R reset view; L labels; I input image;
//        Space pause, N or Right step, Left one back, Home first frame, PgDn/PgUp +/-10 frames;
//        E export per-object PLY; P screenshot; Esc or Q quit.
#pragma once

#include <atomic>
#include <cstddef>
#include <filesystem>
#include <mutex>
#include <string>

#include "objrecon/viz/mailbox.hpp"
#include "objrecon/viz/renderer.hpp"

namespace objrecon::viz {

/// Playback requests from the viewer to the pipeline thread. All members are thread-safe.
struct PlaybackControl {
  std::atomic<bool> paused{false};
  std::atomic<int> steps{0};        ///< Frames to process while paused.
  std::atomic<long long> seek{-1};  ///< Frame index to jump to (-1 = none).
  std::atomic<long long> current{0};  ///< Index of the newest frame, set by the pipeline.
  std::atomic<bool> quit{false};    ///< Set by the viewer on close.

  /// A line the pipeline wants shown (e.g. "device disconnected ..."); empty = none.
  void set_status(std::string s) {
    std::lock_guard<std::mutex> lk(status_m_);
    status_ = std::move(s);
  }
  [[nodiscard]] std::string status() const {
    std::lock_guard<std::mutex> lk(status_m_);
    return status_;
  }

 private:
  mutable std::mutex status_m_;
  std::string status_;
};

/// A scene as the pipeline hands it over.
struct ViewerFrame {
  VizScene scene;
  std::size_t index = 0;  ///< Position in the recording.
  std::size_t total = 0;  ///< Frames in the recording, 0 = live.
};

struct ViewerParams {
  int width = 1600, height = 900;  ///< Window size, px.
  std::string title = "objrecon";
  std::filesystem::path export_dir = "objrecon-export";  ///< Key E writes here.
  /// Write a screenshot here once a scene is shown and `screenshot_after_s` passed (empty = never).
  std::filesystem::path screenshot;
  double screenshot_after_s = 3.0;
  int screenshot_bits = 8;  ///< Colour bits per channel of the screenshot PNG (see posterize).
  /// Close after this long (0 = when the user closes the window), seconds.
  double max_seconds = 0;
  bool vsync = false;  ///< Off: draw as fast as possible (the FPS in the overlay is then the ceiling).
  ViewKind view = ViewKind::Orbit;  ///< Initial view (V cycles).
  DrawOptions draw;    ///< Initial toggles and colours; the camera is fitted to the first scene.
  void validate() const;
};

struct ViewerStats {
  std::size_t frames_drawn = 0;     ///< Window frames.
  std::size_t scenes_shown = 0;     ///< Pipeline frames taken from the mailbox.
  std::size_t scenes_dropped = 0;   ///< Pipeline frames replaced before the viewer took them.
  double seconds = 0;
  double fps = 0;                   ///< frames_drawn / seconds.
  bool screenshot_written = false;
};

/// Opens the window and runs until it is closed (or max_seconds). Sets control.quit on return.
/// Throws std::runtime_error when no window or GL 3.3 core context can be made.
ViewerStats run_viewer(LatestMailbox<ViewerFrame>& mailbox, PlaybackControl& control, const ViewerParams& params);

/// Writes every object's kept points to DIR/FID-<id>-<label>.ply; returns the files written.
std::size_t export_objects(const VizScene& scene, const std::filesystem::path& dir);

}  // namespace objrecon::viz
