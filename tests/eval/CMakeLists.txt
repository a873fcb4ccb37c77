# tests for eval
find_package(nlohmann_json 3 REQUIRED)
objrecon_add_test(test_distance_transform SOURCES test_distance_transform.cpp LIBS objrecon::eval)
objrecon_add_test(test_metrics SOURCES test_metrics.cpp LIBS objrecon::eval)
objrecon_add_test(test_ground_truth SOURCES test_ground_truth.cpp LIBS objrecon::eval objrecon::io)
objrecon_add_test(test_evaluate SOURCES test_evaluate.cpp LIBS objrecon::eval objrecon::io nlohmann_json::nlohmann_json)
objrecon_add_test(test_plots SOURCES test_plots.cpp LIBS objrecon::eval)
objrecon_add_test(test_segmentation SOURCES test_segmentation.cpp LIBS objrecon::eval nlohmann_json::nlohmann_json)
objrecon_add_test(test_fused_segments SOURCES test_fused_segments.cpp LIBS objrecon::eval)
