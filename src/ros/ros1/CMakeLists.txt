# objrecon::ros1 (message conversions), objrecon_node (the pipeline) and objrecon_play: ROS 1
# programs on Debian 12's roscpp, message_filters, sensor_msgs and visualization_msgs through
# pkg-config (no catkin workspace).
add_library(objrecon_ros1 messages.cpp)
add_library(objrecon::ros1 ALIAS objrecon_ros1)
target_include_directories(objrecon_ros1 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(objrecon_ros1 PUBLIC objrecon::ros_bridge PkgConfig::OBJRECON_ROS1 PRIVATE objrecon_warnings)

add_executable(objrecon_node node.cpp)
target_link_libraries(objrecon_node PRIVATE objrecon::ros1 objrecon::segment objrecon::segment_dnn
                      objrecon_opencv_dnn objrecon_warnings)
target_compile_definitions(objrecon_node PRIVATE OBJRECON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# objrecon_play: any recording objrecon reads, published as an RGB-D camera (demos, RViz).
add_executable(objrecon_play play.cpp)
target_link_libraries(objrecon_play PRIVATE objrecon::ros1 objrecon::io objrecon_warnings)

# The build tree is a ROS package: ROS_PACKAGE_PATH=<build>/ros makes `objrecon` findable by
# rospack and roslaunch (package.xml beside the node's executable).
set(OBJRECON_ROS_PACKAGE_DIR ${PROJECT_BINARY_DIR}/ros/objrecon CACHE INTERNAL "")
set_target_properties(objrecon_node objrecon_play PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${OBJRECON_ROS_PACKAGE_DIR})
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/../package.xml.in ${OBJRECON_ROS_PACKAGE_DIR}/package.xml @ONLY)

# Installed in the layout Debian's ROS packages use: <prefix>/lib/objrecon/objrecon_node and
# <prefix>/share/objrecon/{package.xml,launch/}.
include(GNUInstallDirs)
install(TARGETS objrecon_node objrecon_play RUNTIME DESTINATION lib/objrecon)
install(FILES ${OBJRECON_ROS_PACKAGE_DIR}/package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/objrecon)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/../launch DESTINATION ${CMAKE_INSTALL_DATADIR}/objrecon)
# roslaunch finds <prefix>/lib/objrecon/ under /usr, and under other prefixes listed in
# CMAKE_PREFIX_PATH that hold a catkin marker file: install one there (never into /usr).
install(CODE "
  if(NOT \"\${CMAKE_INSTALL_PREFIX}\" STREQUAL \"/usr\")
    file(TOUCH \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/.catkin\")
    message(STATUS \"Installing: \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/.catkin (ROS workspace marker)\")
  endif()")
