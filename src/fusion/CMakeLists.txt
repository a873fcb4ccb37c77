# objrecon::fusion: multi-frame per-object fusion (TSDF volumes, meshing, camera tracking,
# association to stable object IDs). Eigen and objrecon::core only, like core.
add_library(objrecon_fusion
  tsdf_volume.cpp
  surface_mesh.cpp
  icp.cpp
  association.cpp
  fuser.cpp
  tsdf_merge.cpp
)
add_library(objrecon::fusion ALIAS objrecon_fusion)
target_include_directories(objrecon_fusion PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(objrecon_fusion PUBLIC objrecon::core PRIVATE objrecon_warnings)
objrecon_install_library(objrecon_fusion fusion)
