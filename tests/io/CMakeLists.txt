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
