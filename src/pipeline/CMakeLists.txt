# objrecon::pipeline: orchestration over a recording. Sits above core, io and segment.
find_package(nlohmann_json 3 REQUIRED)
add_library(objrecon_pipeline
  runner.cpp
  resume.cpp
  fusion_run.cpp
  mask_carry.cpp
  batch.cpp
  batch_merge.cpp
)
add_library(objrecon::pipeline ALIAS objrecon_pipeline)
target_include_directories(objrecon_pipeline PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(objrecon_pipeline PUBLIC objrecon::core objrecon::io objrecon::segment objrecon::fusion Threads::Threads
                      PRIVATE nlohmann_json::nlohmann_json objrecon_warnings)
objrecon_install_library(objrecon_pipeline pipeline)
