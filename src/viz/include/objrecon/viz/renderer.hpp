// OpenGL 3.3 core drawing shared by the window and the offscreen renderer: point splats with a
// depth test, class labels at the object centroids, the input image beside the 3D view and a
// text overlay. Needs a current context; not thread-safe (use it on the context's thread).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "objrecon/viz/camera.hpp"
#include "objrecon/viz/gl_api.hpp"
#include "objrecon/viz/scene.hpp"

namespace objrecon::viz {

enum class ColorMode { True, Instance };
[[nodiscard]] ColorMode parse_color_mode(const std::string& s);  ///< "true|instance"; throws.

/// Which point sets are drawn. VJTR = kept + dropped (before BCC-Drop); BCC-Drop = kept.
struct Layers {
  bool raw = false;
  bool vjtr = false;
  bool bcc = true;
  bool dropped_red = true;  ///< BCC-Drop's outliers in red, on top.
};

struct DrawOptions {
  OrbitCamera camera;
  ColorMode colors = ColorMode::True;
  Layers layers;
  /// Splat edge in metres (screen size follows the distance), clamped to [1, 24] px.
  float point_size_m = 0.005f;
  bool labels = true;
  bool show_image = true;              ///< The input image in the left half.
  std::vector<std::string> overlay;    ///< Lines at the top-left of the 3D view.
  void validate() const;               ///< Throws std::invalid_argument.
};

/// A fixed, well-separated colour per instance id.
[[nodiscard]] Rgb8 instance_color(std::uint16_t id);

/// Where the panels lie in a width x height framebuffer (pixels, origin top-left).
struct Layout {
  int image_x = 0, image_y = 0, image_w = 0, image_h = 0;  ///< Fitted image; w = 0 if none.
  int view_x = 0, view_w = 0, height = 0;                  ///< 3D view: [view_x, view_x+view_w).
};
/// The image (image_width x image_height; 0 = none) is fitted into the left half when shown.
[[nodiscard]] Layout layout_for(int image_width, int image_height, bool show_image, int width, int height);

/// Keeps the top `bits` bits of each channel (1..8; 8 = unchanged; throws otherwise), the
/// dropped ones set to their midpoint. Makes documentation PNGs several times smaller.
[[nodiscard]] ColorImage posterize(const ColorImage& image, int bits);

class Renderer {
 public:
  explicit Renderer(const GlApi& gl);  ///< Compiles the shaders; throws std::runtime_error.
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Uploads the points and the image of `scene` (kept until the next call).
  void set_scene(const VizScene& scene);
  /// Draws into the current framebuffer of size width x height.
  void draw(const DrawOptions& options, int width, int height);

 private:
  struct Range {
    int first = 0, count = 0;
  };
  const GlApi& gl_;
  unsigned prog3d_ = 0, prog2d_ = 0, vao3d_ = 0, vbo3d_ = 0, vao2d_ = 0, vbo2d_ = 0, tex_ = 0;
  Range raw_, kept_, dropped_, lines_;
  struct Label {
    std::uint16_t id = 0;
    std::string text;
    Eigen::Vector3f centroid;  // Sensor frame.
  };
  int image_w_ = 0, image_h_ = 0;  // Of the uploaded image; 0 = none.
  std::vector<Label> labels_;      // Objects with points.
};

}  // namespace objrecon::viz
