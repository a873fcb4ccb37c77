# tests for vjtr_dnn (learned VJTR): model file, crop builder, parity with PyTorch (shipped model)
find_package(nlohmann_json 3 REQUIRED)
objrecon_add_test(test_vjtr_dnn SOURCES test_model_file.cpp test_crop.cpp test_parity.cpp
                  LIBS objrecon::vjtr_dnn objrecon::io nlohmann_json::nlohmann_json)
target_compile_definitions(test_vjtr_dnn PRIVATE OBJRECON_VJTR_FIXTURE="${CMAKE_CURRENT_SOURCE_DIR}/data/parity-0002.json")
add_test(NAME vjtr_cli_errors
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh $<TARGET_FILE:objrecon> ${PROJECT_SOURCE_DIR}/../shared/data
                 ${CMAKE_CURRENT_BINARY_DIR}/cli_errors_tmp)
set_tests_properties(vjtr_cli_errors PROPERTIES SKIP_REGULAR_EXPRESSION "objrecon-skip:" TIMEOUT 120)
