# objrecon::synth: synthetic RGB-D recordings with exact ground truth and sensor-noise models.
# Sits above core and io.
find_package(nlohmann_json 3 REQUIRED)
add_library(objrecon_synth
  rng.cpp
  shapes.cpp
  placement.cpp
  scene.cpp
  scene_layout.cpp
  structured_light.cpp
  tof.cpp
  frame.cpp
  ycbv_writer.cpp
  generate.cpp
  shading.cpp
  resting_poses.cpp
  textured_models.cpp
  train_items.cpp
  ycb_train.cpp
  office.cpp
  train_look.cpp
)
add_library(objrecon::synth ALIAS objrecon_synth)
# Not unity-built (scripts/test-sanitizers): its files' helpers (kPi, kDeg, check) share names.
set_target_properties(objrecon_synth PROPERTIES UNITY_BUILD OFF)
target_include_directories(objrecon_synth PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(objrecon_synth PUBLIC objrecon::core objrecon::io Threads::Threads
                      PRIVATE objrecon_io_matio_headers nlohmann_json::nlohmann_json objrecon_warnings)
objrecon_install_library(objrecon_synth synth)
