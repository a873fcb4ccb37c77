cmake_minimum_required(VERSION 3.20)
project(objrecon VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(OBJRECON_BUILD_TESTS "Build the GoogleTest suite" ON)
option(OBJRECON_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
# The ROS 1 node (src/ros/ros1): ON by default when Debian's ROS 1 packages are installed.
find_package(PkgConfig QUIET)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(OBJRECON_ROS1 QUIET IMPORTED_TARGET roscpp message_filters sensor_msgs visualization_msgs)
endif()
if(OBJRECON_ROS1_FOUND)
  option(OBJRECON_BUILD_ROS "Build the ROS 1 node and its test" ON)
else()
  option(OBJRECON_BUILD_ROS "Build the ROS 1 node and its test" OFF)
endif()
if(OBJRECON_BUILD_ROS AND NOT OBJRECON_ROS1_FOUND)
  message(FATAL_ERROR "OBJRECON_BUILD_ROS: roscpp, message_filters, sensor_msgs or visualization_msgs not found "
                      "by pkg-config (Debian 12: libroscpp-dev libmessage-filters-dev libsensor-msgs-dev "
                      "libvisualization-msgs-dev)")
endif()
# The installed CMake package and the .deb are made of shared libraries (see cmake/ObjreconInstall.cmake).
option(BUILD_SHARED_LIBS "Build the objrecon libraries as shared libraries" ON)

include(GNUInstallDirs)
# Installed programs and libraries find the objrecon libraries relative to themselves, so an
# install prefix can be moved (cmake --install --prefix, the .deb's /usr).
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
include(cmake/ObjreconInstall.cmake)
# `cmake --install` / cpack install what is built and do not build everything first (tests and
# benchmarks are not installed); scripts/package builds the installed targets.
set(CMAKE_SKIP_INSTALL_ALL_DEPENDENCY ON)

# Python bindings (python/): built for OBJRECON_PYTHON (Debian's python3, which has numpy), on by
# default when pybind11 (pybind11-dev) is found. The static libraries are then position
# independent, since the module links them into a shared object.
set(OBJRECON_PYTHON /usr/bin/python3 CACHE FILEPATH "Python that the tests run and the bindings are built for")
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${OBJRECON_PYTHON})
find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
option(OBJRECON_BUILD_PYTHON "Build the Python module objrecon (needs pybind11)" ${pybind11_FOUND})
if(OBJRECON_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "OBJRECON_BUILD_PYTHON needs pybind11 for ${OBJRECON_PYTHON} (apt-get install pybind11-dev python3-dev)")
  endif()
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)

# Warnings for every target of this project.
add_library(objrecon_warnings INTERFACE)
target_compile_options(objrecon_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                   -Wno-sign-conversion)

# Shared libraries: a library's calls to its own exported functions may be inlined, as in a
# static build (objrecon does not support interposing its own symbols).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-fno-semantic-interposition)
endif()

# libFuzzer targets (fuzz/, scripts/fuzz): their own build folder, clang only; builds core, io and
# the fuzz targets with -fsanitize=fuzzer-no-link,address,undefined, and nothing else.
option(OBJRECON_FUZZ "Build only the libFuzzer targets of fuzz/ (clang)" OFF)
if(OBJRECON_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "OBJRECON_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++-14), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(src/core)
  add_subdirectory(src/io)
  add_subdirectory(fuzz)
  return()
endif()

# Sanitizer builds (OBJRECON_SANITIZE, scripts/test-sanitizers): before the first target.
include(cmake/ObjreconSanitize.cmake)
objrecon_enable_sanitizers()

add_subdirectory(src/core)
add_subdirectory(src/fusion)
add_subdirectory(src/io)
add_subdirectory(src/synth)
add_subdirectory(src/segment)
add_subdirectory(src/segment_dnn)
add_subdirectory(src/vjtr_dnn)
add_subdirectory(src/pipeline)
add_subdirectory(src/viz)
add_subdirectory(src/eval)
add_subdirectory(src/ros)
add_subdirectory(apps)
if(OBJRECON_BUILD_PYTHON)
  add_subdirectory(python)
endif()
objrecon_install_package()
include(cmake/ObjreconCPack.cmake)

if(OBJRECON_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OBJRECON_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
