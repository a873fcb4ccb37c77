# The ROS-free bridge everywhere; the node through roscore and the launch file when ROS is built.
objrecon_add_test(test_ros_bridge SOURCES test_ros_bridge.cpp LIBS objrecon::ros_bridge objrecon::io)

if(OBJRECON_BUILD_ROS)
  if(NOT OBJRECON_PYTHON)
    set(OBJRECON_PYTHON /usr/bin/python3)  # the driver uses the standard library only
  endif()
  add_executable(ros_node_check ros_node_check.cpp)
  target_link_libraries(ros_node_check PRIVATE objrecon::io objrecon::segment objrecon::segment_dnn
                        objrecon_opencv_dnn PkgConfig::OBJRECON_ROS1 GTest::gtest objrecon_warnings)
  target_include_directories(ros_node_check PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(ros_node_check PRIVATE OBJRECON_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
                             OBJRECON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  find_program(OBJRECON_ROSCORE roscore REQUIRED)
  find_program(OBJRECON_ROSLAUNCH roslaunch REQUIRED)
  # The node with each synchroniser policy, and with the shipped YOLACT++ model (class names).
  function(objrecon_ros_node_test name)
    add_test(NAME ros_node_${name}
             COMMAND ${OBJRECON_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/run_ros_test.py
                     --checker $<TARGET_FILE:ros_node_check>
                     --launch ${PROJECT_SOURCE_DIR}/src/ros/launch/objrecon.launch
                     --node $<TARGET_FILE:objrecon_node>
                     --package-path ${PROJECT_BINARY_DIR}/ros
                     --data ${PROJECT_SOURCE_DIR}/../shared/data
                     ${ARGN})
    set_tests_properties(ros_node_${name} PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "objrecon-skip:")
  endfunction()
  objrecon_ros_node_test(approximate --launch-arg sync:=approximate)
  objrecon_ros_node_test(exact --launch-arg sync:=exact)
  objrecon_ros_node_test(yolact --launch-arg segmenter:=yolact)
  # The node's executable must be built for the test (it is started by roslaunch, not linked).
  add_dependencies(ros_node_check objrecon_node)
endif()
