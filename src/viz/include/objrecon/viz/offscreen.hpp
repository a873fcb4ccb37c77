// Headless rendering with OSMesa (Mesa's software rasteriser): no display and no GPU needed,
// so it runs in CI. Same drawing code as the window (renderer.hpp).
#pragma once

#include <memory>

#include "objrecon/viz/renderer.hpp"

namespace objrecon::viz {

/// True when this build has OSMesa.
[[nodiscard]] bool offscreen_available();

/// An OpenGL 3.3 core context drawing into memory. One per thread; not copyable.
class OffscreenRenderer {
 public:
  /// Throws std::runtime_error when OSMesa is missing or the context cannot be created, and
  /// std::invalid_argument for a size outside [16, 8192].
  OffscreenRenderer(int width, int height);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  /// Draws `scene` and returns the picture, top row first.
  [[nodiscard]] ColorImage render(const VizScene& scene, const DrawOptions& options);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace objrecon::viz
