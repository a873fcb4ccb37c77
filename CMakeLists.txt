cmake_minimum_required(VERSION 3.20)
project(objrecon VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(OBJRECON_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OBJRECON_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# Warnings for every target of this project.
add_library(objrecon_warnings INTERFACE)
target_compile_options(objrecon_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                   -Wno-sign-conversion)

add_subdirectory(src/core)
add_subdirectory(src/io)
add_subdirectory(src/synth)
add_subdirectory(src/segment)
add_subdirectory(src/segment_dnn)
add_subdirectory(src/vjtr_dnn)
add_subdirectory(src/pipeline)
add_subdirectory(src/viz)
add_subdirectory(src/eval)
add_subdirectory(apps)

if(OBJRECON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OBJRECON_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
