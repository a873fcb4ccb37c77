# tests for viz. The golden image is rendered with OSMesa (software, no display needed).
objrecon_add_test(test_viz_render SOURCES test_render.cpp LIBS objrecon::viz objrecon::io)
target_compile_definitions(test_viz_render PRIVATE OBJRECON_VIZ_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")
objrecon_add_test(test_viz_live SOURCES test_live.cpp LIBS objrecon::viz objrecon::io_live)
objrecon_add_test(test_viz_record SOURCES test_record.cpp ${PROJECT_SOURCE_DIR}/apps/cmd_record.cpp
                  LIBS objrecon::io_live)
target_include_directories(test_viz_record PRIVATE ${PROJECT_SOURCE_DIR}/apps)
