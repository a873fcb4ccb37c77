# tests for io. OpenCV and matio (through the interface targets of src/io) write fixtures.
objrecon_add_test(test_io_image SOURCES test_image_io.cpp
                  LIBS objrecon::io objrecon_io_opencv objrecon_io_matio)
objrecon_add_test(test_io_cloud SOURCES test_cloud_io.cpp LIBS objrecon::io objrecon_io_opencv objrecon_io_matio)
objrecon_add_test(test_io_mesh SOURCES test_mesh_io.cpp LIBS objrecon::io objrecon_io_opencv objrecon_io_matio)
objrecon_add_test(test_io_intrinsics SOURCES test_intrinsics_io.cpp
                  LIBS objrecon::io objrecon_io_opencv objrecon_io_matio)
objrecon_add_test(test_io_ycbv SOURCES test_ycbv_source.cpp LIBS objrecon::io objrecon_io_opencv objrecon_io_matio)
objrecon_add_test(test_io_tum_folder SOURCES test_tum_folder_source.cpp
                  LIBS objrecon::io objrecon_io_opencv objrecon_io_matio)
objrecon_add_test(test_live_faults SOURCES test_live_faults.cpp LIBS objrecon::io_live)
# The same faults through the app: `objrecon record --fake-faults`, one warning line per event.
if(TARGET objrecon)
  add_test(NAME live_faults_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/live_faults_cli.sh $<TARGET_FILE:objrecon>
                                        ${CMAKE_CURRENT_BINARY_DIR}/live_faults_cli)
  set_tests_properties(live_faults_cli PROPERTIES TIMEOUT 300)
endif()
objrecon_add_test(test_io_limits SOURCES test_input_limits.cpp
                  LIBS objrecon::io objrecon_io_opencv objrecon_io_matio)
target_include_directories(test_io_limits PRIVATE ${PROJECT_SOURCE_DIR}/src/io)  # image_header.hpp
# Oversized inputs through the objrecon CLI, under an address-space cap (limits_cli.sh).
add_test(NAME io_limits_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/limits_cli.sh $<TARGET_FILE:objrecon> ${PROJECT_SOURCE_DIR}/../shared/data
                 ${CMAKE_CURRENT_BINARY_DIR}/limits_cli_tmp)
set_tests_properties(io_limits_cli PROPERTIES SKIP_REGULAR_EXPRESSION "objrecon-skip:" TIMEOUT 300)
# io::DynamicLibrary and the codecs module loaded on first use (this binary does not link imgcodecs).
objrecon_add_test(test_io_dynamic_library SOURCES test_dynamic_library.cpp LIBS objrecon::io)
if(TARGET objrecon)
  add_test(NAME cli_startup_libs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/startup_libs.sh $<TARGET_FILE:objrecon>
                                          ${PROJECT_SOURCE_DIR}/../shared/data ${CMAKE_CURRENT_BINARY_DIR}/startup_libs)
  set_tests_properties(cli_startup_libs PROPERTIES SKIP_REGULAR_EXPRESSION "objrecon-skip:" TIMEOUT 300)
endif()
# The zlib-only PNG codec (src/io/png_codec.hpp) against OpenCV's imgcodecs.
find_package(ZLIB REQUIRED)
objrecon_add_test(test_io_png_codec SOURCES test_png_codec.cpp
                  LIBS objrecon::io objrecon_io_opencv objrecon_io_matio ZLIB::ZLIB)
target_include_directories(test_io_png_codec PRIVATE ${PROJECT_SOURCE_DIR}/src/io)  # png_codec.hpp
