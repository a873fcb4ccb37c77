# tests for segment_dnn (YOLACT++ inference)
objrecon_add_test(test_segment_dnn SOURCES test_priors_boxes.cpp test_fast_nms.cpp test_masks.cpp test_model_file.cpp
                  test_deform_conv.cpp LIBS objrecon::segment_dnn)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(test_segment_dnn PRIVATE nlohmann_json::nlohmann_json)
objrecon_add_test(test_segment_dnn_layer SOURCES test_dnn_layer.cpp LIBS objrecon::segment_dnn objrecon_opencv_dnn)

# Parity with PyTorch. The fixture is made once per ctest run by the setup test below.
set(OBJRECON_PARITY_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with torch, torchvision and onnx for the YOLACT parity fixture")
set(parity_dir ${CMAKE_CURRENT_BINARY_DIR}/parity)
add_test(NAME segment_dnn_parity_fixture
         COMMAND ${CMAKE_COMMAND} -DPYTHON=${OBJRECON_PARITY_PYTHON}
                 -DSCRIPT=${PROJECT_SOURCE_DIR}/training/make_parity_fixture.py -DOUT=${parity_dir}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/make_parity_fixture.cmake
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(segment_dnn_parity_fixture PROPERTIES FIXTURES_SETUP yolact_parity TIMEOUT 900)
add_executable(test_segment_dnn_parity test_parity.cpp)
target_link_libraries(test_segment_dnn_parity PRIVATE objrecon::segment_dnn objrecon::io nlohmann_json::nlohmann_json
                      GTest::gtest GTest::gtest_main Threads::Threads objrecon_warnings)
target_include_directories(test_segment_dnn_parity PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(test_segment_dnn_parity PRIVATE OBJRECON_PARITY_DIR="${parity_dir}"
                           OBJRECON_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
gtest_discover_tests(test_segment_dnn_parity DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED yolact_parity)
