# tests for core
objrecon_add_test(test_bcc_drop SOURCES test_bcc_drop.cpp LIBS objrecon::core)
objrecon_add_test(test_rasterizer SOURCES test_rasterizer.cpp LIBS objrecon::core)
objrecon_add_test(test_mesh_distance SOURCES test_mesh_distance.cpp LIBS objrecon::core)
objrecon_add_test(test_vjtr SOURCES test_vjtr.cpp LIBS objrecon::core)
