#include "objrecon/viz/offscreen.hpp"

#include <stdexcept>
#include <string>
#include <vector>

#ifdef OBJRECON_VIZ_HAVE_OSMESA
#include <GL/osmesa.h>
#endif

namespace objrecon::viz {

#ifdef OBJRECON_VIZ_HAVE_OSMESA

namespace {
void* osmesa_loader(const char* name) { return reinterpret_cast<void*>(OSMesaGetProcAddress(name)); }
}  // namespace

struct OffscreenRenderer::Impl {
  OSMesaContext ctx = nullptr;
  int width = 0, height = 0;
  std::vector<unsigned char> buffer;
  GlApi gl;
  std::unique_ptr<Renderer> renderer;
  void make_current() {
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, width, height))
      throw std::runtime_error("OSMesa: cannot make the context current");
  }
};

bool offscreen_available() { return true; }

OffscreenRenderer::OffscreenRenderer(int width, int height) : impl_(std::make_unique<Impl>()) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw std::invalid_argument("offscreen: size " + std::to_string(width) + "x" + std::to_string(height) +
                                " outside [16, 8192]");
  const int attrs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                       OSMESA_PROFILE, OSMESA_CORE_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 3,
                       OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  impl_->ctx = OSMesaCreateContextAttribs(attrs, nullptr);
  if (impl_->ctx == nullptr) throw std::runtime_error("OSMesa: cannot create an OpenGL 3.3 core context");
  impl_->width = width;
  impl_->height = height;
  impl_->buffer.assign(static_cast<std::size_t>(width) * height * 4, 0);
  try {
    impl_->make_current();
    impl_->gl = load_gl(&osmesa_loader);
    impl_->renderer = std::make_unique<Renderer>(impl_->gl);
  } catch (...) {
    OSMesaDestroyContext(impl_->ctx);
    throw;
  }
}

OffscreenRenderer::~OffscreenRenderer() {
  if (!impl_) return;
  impl_->renderer.reset();
  OSMesaDestroyContext(impl_->ctx);
}

ColorImage OffscreenRenderer::render(const VizScene& scene, const DrawOptions& options) {
  auto& m = *impl_;
  m.make_current();
  m.renderer->set_scene(scene);
  m.renderer->draw(options, m.width, m.height);
  m.gl.Finish();
  ColorImage out(m.width, m.height);
  for (int y = 0; y < m.height; ++y) {
    const unsigned char* row = m.buffer.data() + static_cast<std::size_t>(m.height - 1 - y) * m.width * 4;
    for (int x = 0; x < m.width; ++x) out.at(x, y) = Rgb8{row[4 * x], row[4 * x + 1], row[4 * x + 2]};
  }
  return out;
}

#else

struct OffscreenRenderer::Impl {};
bool offscreen_available() { return false; }
OffscreenRenderer::OffscreenRenderer(int, int) {
  throw std::runtime_error("objrecon was built without OSMesa (install libosmesa6-dev): no headless rendering");
}
OffscreenRenderer::~OffscreenRenderer() = default;
ColorImage OffscreenRenderer::render(const VizScene&, const DrawOptions&) { return {}; }

#endif

}  // namespace objrecon::viz
