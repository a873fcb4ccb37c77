# objrecon::io: frame sources and writers. Sits above core.
find_package(nlohmann_json 3 REQUIRED)

# OpenCV as interface targets. objrecon_io_opencv: core, imgproc and imgcodecs (the tests' fixtures
# use imgcodecs directly). objrecon_io_opencv_core: core and imgproc, all that libobjrecon_io links;
# the codecs are a module loaded on first use (codecs_module.cpp). Uses OpenCVConfig.cmake when
# installed (libopencv-dev); otherwise falls back to the headers and libraries of the -dev
# component packages, which ship no CMake config.
add_library(objrecon_io_opencv INTERFACE)
add_library(objrecon_io_opencv_core INTERFACE)
add_library(objrecon_io_opencv_imgcodecs INTERFACE)
find_package(OpenCV 4 QUIET COMPONENTS core imgproc imgcodecs)
if(OpenCV_FOUND)
  target_include_directories(objrecon_io_opencv_core SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
  target_link_libraries(objrecon_io_opencv_core INTERFACE opencv_core opencv_imgproc)
  target_link_libraries(objrecon_io_opencv_imgcodecs INTERFACE objrecon_io_opencv_core opencv_imgcodecs)
else()
  find_path(OBJRECON_OPENCV_INCLUDE_DIR NAMES opencv2/imgcodecs.hpp PATH_SUFFIXES opencv4 REQUIRED)
  target_include_directories(objrecon_io_opencv_core SYSTEM INTERFACE ${OBJRECON_OPENCV_INCLUDE_DIR})
  foreach(c imgcodecs imgproc core)
    find_library(OBJRECON_OPENCV_${c}_LIBRARY NAMES opencv_${c} REQUIRED)
  endforeach()
  target_link_libraries(objrecon_io_opencv_core INTERFACE ${OBJRECON_OPENCV_imgproc_LIBRARY} ${OBJRECON_OPENCV_core_LIBRARY})
  target_link_libraries(objrecon_io_opencv_imgcodecs INTERFACE objrecon_io_opencv_core ${OBJRECON_OPENCV_imgcodecs_LIBRARY})
  message(STATUS "objrecon::io: OpenCVConfig.cmake not found, using ${OBJRECON_OPENCV_INCLUDE_DIR}")
endif()
target_link_libraries(objrecon_io_opencv INTERFACE objrecon_io_opencv_imgcodecs)

# The image codecs module (see codecs.hpp): a MODULE library next to libobjrecon_io, in the build
# folder and once installed.
add_library(objrecon_io_codecs MODULE codecs_module.cpp)
set_target_properties(objrecon_io_codecs PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(objrecon_io_codecs PRIVATE objrecon_io_opencv_imgcodecs objrecon_warnings)
install(TARGETS objrecon_io_codecs LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# libmatio: io and synth only need its header, since io opens the library on the first .mat
# file (matio_library.cpp); tests link it to write .mat fixtures.
find_library(MATIO_LIBRARY NAMES matio REQUIRED)
find_path(MATIO_INCLUDE_DIR NAMES matio.h REQUIRED)
add_library(objrecon_io_matio_headers INTERFACE)
target_include_directories(objrecon_io_matio_headers SYSTEM INTERFACE ${MATIO_INCLUDE_DIR})
add_library(objrecon_io_matio INTERFACE)
target_link_libraries(objrecon_io_matio INTERFACE objrecon_io_matio_headers ${MATIO_LIBRARY})

add_library(objrecon_io
  atomic_file.cpp
  cloud_io.cpp
  codecs.cpp
  dynamic_library.cpp
  folder_source.cpp
  frame_source.cpp
  image_header.cpp
  image_io.cpp
  png_codec.cpp
  input_limits.cpp
  intrinsics_io.cpp
  repeat_source.cpp
  mat_check.cpp
  matio_library.cpp
  mesh_io.cpp
  tum_source.cpp
  ycbv_meta.cpp
  ycbv_source.cpp
)
add_library(objrecon::io ALIAS objrecon_io)
target_include_directories(objrecon_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
find_package(ZLIB REQUIRED)  # mat_check.cpp inflates the headers of compressed .mat variables
target_link_libraries(objrecon_io PUBLIC objrecon::core
                      PRIVATE objrecon_io_opencv_core objrecon_io_matio_headers nlohmann_json::nlohmann_json ZLIB::ZLIB
                              ${CMAKE_DL_LIBS} objrecon_warnings)
# Built whenever io is; codecs.cpp also looks in the module's build folder (a static io, tests).
add_dependencies(objrecon_io objrecon_io_codecs)
target_compile_definitions(objrecon_io PRIVATE OBJRECON_IO_CODECS_BUILD_DIR="$<TARGET_FILE_DIR:objrecon_io_codecs>"
                                              OBJRECON_IO_CODECS_INSTALL_DIR="${CMAKE_INSTALL_FULL_LIBDIR}")

# Live sources (owned by the viz work): a fake device that replays a recording at 30 Hz, and a
# Kinect v1 source through libfreenect when that is installed. objrecon::io_live carries their
# headers (src/io/*.hpp) for the apps and tests that use them.
target_sources(objrecon_io PRIVATE fake_live_source.cpp live_guard.cpp)
add_library(objrecon_io_live INTERFACE)
add_library(objrecon::io_live ALIAS objrecon_io_live)
target_include_directories(objrecon_io_live INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(objrecon_io_live INTERFACE objrecon_io)
find_path(OBJRECON_FREENECT_INCLUDE_DIR NAMES libfreenect.h PATH_SUFFIXES libfreenect)
find_library(OBJRECON_FREENECT_LIBRARY NAMES freenect)
if(OBJRECON_FREENECT_INCLUDE_DIR AND OBJRECON_FREENECT_LIBRARY)
  target_sources(objrecon_io PRIVATE freenect_source.cpp)
  target_include_directories(objrecon_io SYSTEM PRIVATE ${OBJRECON_FREENECT_INCLUDE_DIR})
  target_link_libraries(objrecon_io PRIVATE ${OBJRECON_FREENECT_LIBRARY})
  target_compile_definitions(objrecon_io_live INTERFACE OBJRECON_HAVE_FREENECT)
  message(STATUS "objrecon::io: Kinect v1 source through ${OBJRECON_FREENECT_LIBRARY}")
else()
  message(STATUS "objrecon::io: libfreenect not found, no Kinect v1 source (`--input live` reports that)")
endif()
objrecon_install_library(objrecon_io io)
