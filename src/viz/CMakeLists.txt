# objrecon::viz: OpenGL drawing of reconstructions (headless OSMesa renders, GLFW viewer).
# Sits above core and io; core never links it.
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OBJRECON_OSMESA QUIET IMPORTED_TARGET osmesa)
  pkg_check_modules(OBJRECON_GLFW QUIET IMPORTED_TARGET glfw3)
endif()
find_path(OBJRECON_GLCOREARB_DIR NAMES GL/glcorearb.h REQUIRED)

add_library(objrecon_viz
  camera.cpp
  font.cpp
  fused_scene.cpp
  gl_api.cpp
  gl_libraries.cpp
  offscreen.cpp
  renderer.cpp
  scene.cpp
)
add_library(objrecon::viz ALIAS objrecon_viz)
target_include_directories(objrecon_viz PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(objrecon_viz SYSTEM PUBLIC ${OBJRECON_GLCOREARB_DIR})
target_link_libraries(objrecon_viz PUBLIC objrecon::core objrecon::io Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json objrecon_warnings)
# OSMesa and GLFW: their headers only; gl_libraries.cpp opens the libraries on first use.
target_link_libraries(objrecon_viz PRIVATE ${CMAKE_DL_LIBS})
if(OBJRECON_OSMESA_FOUND)
  target_include_directories(objrecon_viz SYSTEM PRIVATE ${OBJRECON_OSMESA_INCLUDE_DIRS})
  target_compile_definitions(objrecon_viz PRIVATE OBJRECON_VIZ_HAVE_OSMESA)
else()
  message(WARNING "objrecon::viz: OSMesa not found (libosmesa6-dev): `objrecon render` will report an error")
endif()

# The window needs GLFW (libglfw3-dev); without it `objrecon view` reports an error.
if(OBJRECON_GLFW_FOUND)
  target_sources(objrecon_viz PRIVATE viewer.cpp)
  target_include_directories(objrecon_viz SYSTEM PRIVATE ${OBJRECON_GLFW_INCLUDE_DIRS})
  target_compile_definitions(objrecon_viz PUBLIC OBJRECON_VIZ_HAVE_GLFW)
else()
  message(WARNING "objrecon::viz: GLFW not found (libglfw3-dev): no `objrecon view`")
endif()
objrecon_install_library(objrecon_viz viz)
