find_package(nlohmann_json 3 REQUIRED)
objrecon_add_test(test_runner SOURCES test_runner.cpp LIBS objrecon::pipeline nlohmann_json::nlohmann_json)
objrecon_add_test(test_batch SOURCES test_batch.cpp LIBS objrecon::pipeline nlohmann_json::nlohmann_json)
objrecon_add_test(test_fusion_run SOURCES test_fusion_run.cpp LIBS objrecon::pipeline objrecon::eval objrecon::synth objrecon::segment nlohmann_json::nlohmann_json)
