# tests for vjtr_dnn (learned VJTR): model file, crop builder, parity with PyTorch (shipped model)
find_package(nlohmann_json 3 REQUIRED)
objrecon_add_test(test_vjtr_dnn SOURCES test_model_file.cpp test_crop.cpp test_parity.cpp
                  LIBS objrecon::vjtr_dnn objrecon::io nlohmann_json::nlohmann_json)
target_compile_definitions(test_vjtr_dnn PRIVATE OBJRECON_VJTR_FIXTURE="${CMAKE_CURRENT_SOURCE_DIR}/data/parity-0002.json")
