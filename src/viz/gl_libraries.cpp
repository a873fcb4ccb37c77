// The OSMesa and GLFW functions objrecon::viz calls, defined here as forwarders into the real
// libraries, which are opened (dlopen) on the first call. libobjrecon_viz therefore does not link
// them: OSMesa brings LLVM, and loading both costs every objrecon command ~0.1 s of CPU time and
// ~50 MB even when it draws nothing. A missing library is a std::runtime_error naming the
// Debian package, thrown by the first call.
#include <stdexcept>

#include "objrecon/io/dynamic_library.hpp"

#ifdef OBJRECON_VIZ_HAVE_OSMESA
#include <GL/osmesa.h>
#endif
#ifdef OBJRECON_VIZ_HAVE_GLFW
#include <GLFW/glfw3.h>
#endif

namespace {

using objrecon::io::DynamicLibrary;

// Each library is opened once per process and never closed (dynamic_library.hpp).
[[maybe_unused]] const DynamicLibrary& osmesa() {
  static const auto lib =
      DynamicLibrary::open({"libOSMesa.so.8", "libOSMesa.so"},
                           "OSMesa for headless rendering (Debian package libosmesa6)");
  return lib;
}

[[maybe_unused]] const DynamicLibrary& glfw() {
  static const auto lib = DynamicLibrary::open(
      {"libglfw.so.3", "libglfw.so"}, "GLFW for the viewer window (Debian package libglfw3)");
  return lib;
}

}  // namespace

// Defines `name` with the header's signature; the real function is looked up on the first call.
#define OBJRECON_FORWARD(lib, ret, name, params, args)               \
  ret name params {                                                  \
    static const auto real = lib().function<decltype(&name)>(#name); \
    return real args;                                                \
  }

extern "C" {

#ifdef OBJRECON_VIZ_HAVE_OSMESA
OBJRECON_FORWARD(osmesa, OSMesaContext GLAPIENTRY, OSMesaCreateContextAttribs,
                 (const int* attribs, OSMesaContext share), (attribs, share))
OBJRECON_FORWARD(osmesa, void GLAPIENTRY, OSMesaDestroyContext, (OSMesaContext ctx), (ctx))
OBJRECON_FORWARD(osmesa, GLboolean GLAPIENTRY, OSMesaMakeCurrent,
                 (OSMesaContext ctx, void* buffer, GLenum type, GLsizei width, GLsizei height),
                 (ctx, buffer, type, width, height))
OBJRECON_FORWARD(osmesa, OSMESAproc GLAPIENTRY, OSMesaGetProcAddress, (const char* name), (name))
#endif

#ifdef OBJRECON_VIZ_HAVE_GLFW
OBJRECON_FORWARD(glfw, int, glfwInit, (void), ())
OBJRECON_FORWARD(glfw, void, glfwTerminate, (void), ())
OBJRECON_FORWARD(glfw, void, glfwWindowHint, (int hint, int value), (hint, value))
OBJRECON_FORWARD(glfw, GLFWwindow*, glfwCreateWindow,
                 (int width, int height, const char* title, GLFWmonitor* monitor,
                  GLFWwindow* share),
                 (width, height, title, monitor, share))
OBJRECON_FORWARD(glfw, void, glfwDestroyWindow, (GLFWwindow * w), (w))
OBJRECON_FORWARD(glfw, void, glfwMakeContextCurrent, (GLFWwindow * w), (w))
OBJRECON_FORWARD(glfw, GLFWglproc, glfwGetProcAddress, (const char* name), (name))
OBJRECON_FORWARD(glfw, void, glfwSwapInterval, (int interval), (interval))
OBJRECON_FORWARD(glfw, void, glfwSwapBuffers, (GLFWwindow * w), (w))
OBJRECON_FORWARD(glfw, void, glfwPollEvents, (void), ())
OBJRECON_FORWARD(glfw, int, glfwWindowShouldClose, (GLFWwindow * w), (w))
OBJRECON_FORWARD(glfw, void, glfwSetWindowShouldClose, (GLFWwindow * w, int value), (w, value))
OBJRECON_FORWARD(glfw, void, glfwSetWindowUserPointer, (GLFWwindow * w, void* p), (w, p))
OBJRECON_FORWARD(glfw, void*, glfwGetWindowUserPointer, (GLFWwindow * w), (w))
OBJRECON_FORWARD(glfw, void, glfwGetFramebufferSize, (GLFWwindow * w, int* width, int* height),
                 (w, width, height))
OBJRECON_FORWARD(glfw, void, glfwGetCursorPos, (GLFWwindow * w, double* x, double* y), (w, x, y))
OBJRECON_FORWARD(glfw, GLFWkeyfun, glfwSetKeyCallback, (GLFWwindow * w, GLFWkeyfun f), (w, f))
OBJRECON_FORWARD(glfw, GLFWmousebuttonfun, glfwSetMouseButtonCallback,
                 (GLFWwindow * w, GLFWmousebuttonfun f), (w, f))
OBJRECON_FORWARD(glfw, GLFWcursorposfun, glfwSetCursorPosCallback,
                 (GLFWwindow * w, GLFWcursorposfun f), (w, f))
OBJRECON_FORWARD(glfw, GLFWscrollfun, glfwSetScrollCallback, (GLFWwindow * w, GLFWscrollfun f),
                 (w, f))
#endif

}  // extern "C"
