find_package(GTest REQUIRED)
include(GoogleTest)

# objrecon_add_test(NAME SOURCES... LIBS ...)
function(objrecon_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main objrecon_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
  target_compile_definitions(${name} PRIVATE
    OBJRECON_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    OBJRECON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(segment)
add_subdirectory(segment_dnn)
add_subdirectory(eval)
add_subdirectory(synth)
add_subdirectory(pipeline)
add_subdirectory(integration)
add_subdirectory(viz)
