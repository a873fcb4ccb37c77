# objrecon::ros_bridge: ROS-free conversions between the layouts of ROS messages (images, camera
# info, PointCloud2) and objrecon's frame and result types. Sits above core; no ROS headers, so
# it is built and tested everywhere, and a ROS 1 or ROS 2 wrapper is a thin file on top.
add_library(objrecon_ros_bridge bridge.cpp)
add_library(objrecon::ros_bridge ALIAS objrecon_ros_bridge)
target_include_directories(objrecon_ros_bridge PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(objrecon_ros_bridge PUBLIC objrecon::core PRIVATE objrecon_warnings)

if(OBJRECON_BUILD_ROS)
  add_subdirectory(ros1)
endif()
