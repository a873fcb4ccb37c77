#include "objrecon/viz/viewer.hpp"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include "objrecon/io/cloud_io.hpp"
#include "objrecon/io/image_io.hpp"

namespace objrecon::viz {

namespace {

using Clock = std::chrono::steady_clock;

struct WindowState {
  DrawOptions draw;
  PlaybackControl* control = nullptr;
  ViewKind view = ViewKind::Orbit;
  bool have_scene = false, reset_camera = false, export_now = false, screenshot_now = false;
  bool dragging = false, panning = false;
  double last_x = 0, last_y = 0;
  int height = 1;
};

WindowState& state_of(GLFWwindow* w) { return *static_cast<WindowState*>(glfwGetWindowUserPointer(w)); }

void on_key(GLFWwindow* w, int key, int, int action, int) {
  if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
  WindowState& s = state_of(w);
  auto& c = *s.control;
  auto seek_by = [&](long long d) { c.seek = std::max(0LL, c.current.load() + d); };
  switch (key) {
    case GLFW_KEY_1: s.draw.layers.raw = !s.draw.layers.raw; break;
    case GLFW_KEY_2: s.draw.layers.vjtr = !s.draw.layers.vjtr; break;
    case GLFW_KEY_3: s.draw.layers.bcc = !s.draw.layers.bcc; break;
    case GLFW_KEY_4: s.draw.layers.dropped_red = !s.draw.layers.dropped_red; break;
    case GLFW_KEY_C:
      s.draw.colors = s.draw.colors == ColorMode::True ? ColorMode::Instance : ColorMode::True;
      break;
    case GLFW_KEY_V:
      s.view = s.view == ViewKind::Front ? ViewKind::Top : (s.view == ViewKind::Top ? ViewKind::Orbit : ViewKind::Front);
      s.reset_camera = true;
      break;
    case GLFW_KEY_R: s.reset_camera = true; break;
    case GLFW_KEY_L: s.draw.labels = !s.draw.labels; break;
    case GLFW_KEY_I: s.draw.show_image = !s.draw.show_image; break;
    case GLFW_KEY_SPACE: c.paused = !c.paused; break;
    case GLFW_KEY_N:
    case GLFW_KEY_RIGHT: c.paused = true; ++c.steps; break;
    case GLFW_KEY_LEFT: c.paused = true; seek_by(-1); ++c.steps; break;
    case GLFW_KEY_HOME: c.seek = 0; ++c.steps; break;
    case GLFW_KEY_PAGE_DOWN: seek_by(10); ++c.steps; break;
    case GLFW_KEY_PAGE_UP: seek_by(-10); ++c.steps; break;
    case GLFW_KEY_E: s.export_now = true; break;
    case GLFW_KEY_P: s.screenshot_now = true; break;
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: glfwSetWindowShouldClose(w, GLFW_TRUE); break;
    default: break;
  }
}

void on_button(GLFWwindow* w, int button, int action, int mods) {
  WindowState& s = state_of(w);
  const bool down = action == GLFW_PRESS;
  glfwGetCursorPos(w, &s.last_x, &s.last_y);
  if (button == GLFW_MOUSE_BUTTON_LEFT) {
    s.dragging = down && !(mods & GLFW_MOD_SHIFT);
    s.panning = down && (mods & GLFW_MOD_SHIFT);
  } else if (button == GLFW_MOUSE_BUTTON_RIGHT || button == GLFW_MOUSE_BUTTON_MIDDLE) {
    s.panning = down;
  }
}

void on_cursor(GLFWwindow* w, double x, double y) {
  WindowState& s = state_of(w);
  const auto dx = static_cast<float>(x - s.last_x), dy = static_cast<float>(y - s.last_y);
  s.last_x = x;
  s.last_y = y;
  if (s.dragging) s.draw.camera.rotate(-0.3f * dx, 0.3f * dy);
  if (s.panning) {
    const float k = 1.0f / static_cast<float>(s.height);
    s.draw.camera.pan(-dx * k, dy * k);
  }
}

void on_scroll(GLFWwindow* w, double, double dy) {
  state_of(w).draw.camera.zoom(dy > 0 ? 0.9f : 1.0f / 0.9f);
}

void* glfw_loader(const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }

std::string ms(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}

ColorImage read_back(const GlApi& gl, int w, int h) {
  std::vector<unsigned char> px(static_cast<std::size_t>(w) * h * 3);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, w, h, GL_RGB, GL_UNSIGNED_BYTE, px.data());
  ColorImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const unsigned char* p = px.data() + (static_cast<std::size_t>(h - 1 - y) * w + x) * 3;
      img.at(x, y) = Rgb8{p[0], p[1], p[2]};
    }
  return img;
}

std::string safe(const std::string& s) {
  std::string out;
  for (char ch : s) out += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-') ? ch : '_';
  return out;
}

}  // namespace

void ViewerParams::validate() const {
  if (width < 64 || height < 64) throw std::invalid_argument("viewer: window must be at least 64x64");
  if (screenshot_bits < 1 || screenshot_bits > 8) throw std::invalid_argument("viewer: screenshot_bits must be in [1, 8]");
  if (!(screenshot_after_s >= 0)) throw std::invalid_argument("viewer: screenshot_after_s must be >= 0");
  if (!(max_seconds >= 0)) throw std::invalid_argument("viewer: max_seconds must be >= 0");
}

std::size_t export_objects(const VizScene& scene, const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  std::size_t n = 0;
  for (const auto& o : scene.objects) {
    io::write_ply(dir / (safe(scene.frame_id) + "-" + std::to_string(o.id) + "-" + safe(o.label) + ".ply"), o.kept);
    ++n;
  }
  return n;
}

ViewerStats run_viewer(LatestMailbox<ViewerFrame>& mailbox, PlaybackControl& control, const ViewerParams& params) {
  params.validate();
  struct QuitOnExit {
    PlaybackControl& c;
    ~QuitOnExit() { c.quit = true; }
  } quit_on_exit{control};
  if (!glfwInit()) throw std::runtime_error("viewer: GLFW cannot initialise (no display? try xvfb-run)");
  struct Terminate {
    ~Terminate() { glfwTerminate(); }
  } terminate;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* win = glfwCreateWindow(params.width, params.height, params.title.c_str(), nullptr, nullptr);
  if (win == nullptr) throw std::runtime_error("viewer: cannot open a window with an OpenGL 3.3 core context");
  glfwMakeContextCurrent(win);
  glfwSwapInterval(params.vsync ? 1 : 0);
  const GlApi gl = load_gl(&glfw_loader);
  Renderer renderer(gl);

  WindowState st;
  st.draw = params.draw;
  st.control = &control;
  st.view = params.view;
  glfwSetWindowUserPointer(win, &st);
  glfwSetKeyCallback(win, on_key);
  glfwSetMouseButtonCallback(win, on_button);
  glfwSetCursorPosCallback(win, on_cursor);
  glfwSetScrollCallback(win, on_scroll);

  ViewerStats stats;
  ViewerFrame current;
  std::string message;
  const auto t0 = Clock::now();
  auto window_fps = t0;
  std::size_t fps_frames = 0;
  double fps_now = 0;
  while (!glfwWindowShouldClose(win)) {
    glfwPollEvents();
    if (auto f = mailbox.take()) {
      current = std::move(*f);
      renderer.set_scene(current.scene);
      ++stats.scenes_shown;
      if (!st.have_scene) st.reset_camera = true;
      st.have_scene = true;
    }
    if (st.reset_camera && st.have_scene) {
      int fw = 0, fh = 0;
      glfwGetFramebufferSize(win, &fw, &fh);
      const Layout lay = layout_for(current.scene.image.width, current.scene.image.height, st.draw.show_image, std::max(fw, 2), std::max(fh, 1));
      st.draw.camera = camera_for(st.view, current.scene,
                                  static_cast<float>(lay.view_w) / static_cast<float>(std::max(fh, 1)));
      st.draw.point_size_m = point_size_for(current.scene, st.draw.point_size_m);
      st.reset_camera = false;
    }
    if (st.export_now && st.have_scene) {
      try {
        const auto n = export_objects(current.scene, params.export_dir);
        message = "EXPORTED " + std::to_string(n) + " PLY TO " + params.export_dir.string();
      } catch (const std::exception& e) {
        message = std::string("EXPORT FAILED: ") + e.what();
      }
    }
    st.export_now = false;
    int w = 0, h = 0;
    glfwGetFramebufferSize(win, &w, &h);
    if (w <= 0 || h <= 0) continue;
    st.height = h;
    const auto& L = st.draw.layers;
    std::vector<std::string> overlay;
    overlay.push_back("FRAME " + current.scene.frame_id + " (" + std::to_string(current.index + 1) + "/" +
                      (current.total ? std::to_string(current.total) : std::string("LIVE")) + ")" +
                      (control.paused ? "  PAUSED" : ""));
    overlay.push_back("VIEW FPS " + ms(fps_now) + "  DROPPED " + std::to_string(mailbox.dropped()));
    for (const auto& [name, t] : current.scene.timings_ms) overlay.push_back(name + " " + ms(t) + " MS");
    overlay.push_back(std::string("[1]RAW ") + (L.raw ? "ON" : "OFF") + " [2]VJTR " + (L.vjtr ? "ON" : "OFF") +
                      " [3]BCC " + (L.bcc ? "ON" : "OFF") + " [4]DROPPED " + (L.dropped_red ? "ON" : "OFF"));
    if (!message.empty()) overlay.push_back(message);
    if (const std::string status = control.status(); !status.empty()) overlay.push_back(status);
    DrawOptions d = st.draw;
    d.overlay = std::move(overlay);
    renderer.draw(d, w, h);
    ++stats.frames_drawn;
    ++fps_frames;
    const bool auto_shot = !params.screenshot.empty() && !stats.screenshot_written &&
                           stats.scenes_shown > 0 &&
                           std::chrono::duration<double>(Clock::now() - t0).count() >= params.screenshot_after_s;
    if (auto_shot || st.screenshot_now) {
      const auto path = params.screenshot.empty() ? std::filesystem::path("objrecon-screenshot.png") : params.screenshot;
      io::write_color_png(path, posterize(read_back(gl, w, h), params.screenshot_bits));
      stats.screenshot_written = true;
      message = "SCREENSHOT " + path.string();
      st.screenshot_now = false;
    }
    glfwSwapBuffers(win);
    const auto now = Clock::now();
    const double dt = std::chrono::duration<double>(now - window_fps).count();
    if (dt >= 0.5) {
      fps_now = static_cast<double>(fps_frames) / dt;
      fps_frames = 0;
      window_fps = now;
    }
    if (params.max_seconds > 0 && std::chrono::duration<double>(now - t0).count() >= params.max_seconds) break;
  }
  stats.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  stats.fps = stats.seconds > 0 ? static_cast<double>(stats.frames_drawn) / stats.seconds : 0;
  stats.scenes_dropped = mailbox.dropped();
  glfwDestroyWindow(win);
  return stats;
}

}  // namespace objrecon::viz
