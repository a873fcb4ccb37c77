# objrecon::eval: metrics against posed meshes. Sits above core and io.
find_package(nlohmann_json 3 REQUIRED)

add_library(objrecon_eval
  distance_transform.cpp
  metrics.cpp
  recon_reader.cpp
  report.cpp
  evaluate.cpp
  fused_eval.cpp
  fused_segments.cpp
  plots.cpp
  segmentation.cpp
  segmentation_report.cpp
)
add_library(objrecon::eval ALIAS objrecon_eval)
# Not unity-built (scripts/test-sanitizers): its files' helpers (require, fmt) share names.
set_target_properties(objrecon_eval PROPERTIES UNITY_BUILD OFF)
target_include_directories(objrecon_eval PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(objrecon_eval PUBLIC objrecon::core objrecon::io
                      PRIVATE nlohmann_json::nlohmann_json objrecon_warnings)
objrecon_install_library(objrecon_eval eval)
