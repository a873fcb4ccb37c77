#include "objrecon/viz/gl_api.hpp"

#include <stdexcept>
#include <string>

namespace objrecon::viz {

GlApi load_gl(GlLoader loader) {
  if (loader == nullptr) throw std::invalid_argument("load_gl: no loader");
  GlApi gl;
#define OBJRECON_GL_LOAD(type, name)                                                   \
  gl.name = reinterpret_cast<type>(loader("gl" #name));                                \
  if (gl.name == nullptr) throw std::runtime_error("OpenGL function gl" #name " is missing");
  OBJRECON_GL_FUNCTIONS(OBJRECON_GL_LOAD)
#undef OBJRECON_GL_LOAD
  return gl;
}

}  // namespace objrecon::viz
