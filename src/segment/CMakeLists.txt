# objrecon::segment: instance segmenters. Sits above core.
add_library(objrecon_segment
  ground_truth.cpp
  organized_cloud.cpp
  plane.cpp
  geometric.cpp
  regions.cpp
  components.cpp
  filter.cpp
  table.cpp
  supports.cpp
  furniture.cpp
  masks.cpp
)
add_library(objrecon::segment ALIAS objrecon_segment)
target_include_directories(objrecon_segment PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(objrecon_segment PUBLIC objrecon::core PRIVATE Threads::Threads objrecon_warnings)
objrecon_install_library(objrecon_segment segment)
