# objrecon::core: value types and algorithms. Eigen only; never links a viewer, a DNN runtime or OpenCV.
add_library(objrecon_core
  types.cpp
  mesh.cpp
  bcc_drop.cpp
  sorted_distances.cpp
  depth_estimate.cpp
  vjtr.cpp
  vjtr_crop.cpp
  reconstruct.cpp
  rasterizer.cpp
  mesh_distance.cpp
)
add_library(objrecon::core ALIAS objrecon_core)
target_include_directories(objrecon_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(objrecon_core PUBLIC Eigen3::Eigen PRIVATE objrecon_warnings)
objrecon_install_library(objrecon_core core)
