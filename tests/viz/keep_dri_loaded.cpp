// LD_PRELOAD helper of viz_view_xvfb_smoke in ASan builds only (tests/viz/CMakeLists.txt): makes
// dlclose() a no-op for Mesa's DRI driver (*_dri.so, swrast_dri.so under Xvfb) and forwards every
// other call to the real dlclose.
//
// Why: Mesa's swrast_dri.so keeps two 56-byte blocks, allocated while a GLSL program is linked,
// in its own globals and does not free them when GLX unloads it (glfwTerminate -> XCloseDisplay).
// Once the driver is unmapped LeakSanitizer can no longer see those globals and reports the blocks
// as leaked, with the frames in the unloaded module unsymbolised ("<unknown module>"), which no
// suppression can match. A 50-line GLFW program with nothing of objrecon (3.3 core context, one
// shader program, one draw, glReadPixels, teardown) built with -fsanitize=address under
// xvfb-run reports exactly the same 112 bytes in 2 blocks; with this helper preloaded it reports
// nothing. Keeping only the driver mapped lets LSan scan it as it scans every loaded library, so
// every other leak of the viewer (ours, GLFW's, GLX's) is still reported.
#include <dlfcn.h>
#include <link.h>

#include <cstring>

extern "C" int dlclose(void* handle) {
  link_map* map = nullptr;
  if (::dlinfo(handle, RTLD_DI_LINKMAP, &map) == 0 && map != nullptr &&
      map->l_name != nullptr && std::strstr(map->l_name, "_dri.so") != nullptr) {
    return 0;
  }
  using Dlclose = int (*)(void*);
  static const auto real = reinterpret_cast<Dlclose>(::dlsym(RTLD_NEXT, "dlclose"));
  return real(handle);
}
