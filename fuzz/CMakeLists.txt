# libFuzzer targets, one per reader objrecon writes or wraps (scripts/fuzz builds and runs them).
# Only configured with -DOBJRECON_FUZZ=ON (top-level CMakeLists.txt), under clang, where every
# library is built with -fsanitize=fuzzer-no-link,address,undefined.
find_package(nlohmann_json 3 REQUIRED)

function(objrecon_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${F_LIBS} objrecon_warnings)
endfunction()

objrecon_add_fuzzer(fuzz_ycbv_meta SOURCES fuzz_ycbv_meta.cpp LIBS objrecon::io)
objrecon_add_fuzzer(fuzz_intrinsics SOURCES fuzz_intrinsics.cpp LIBS objrecon::io)
objrecon_add_fuzzer(fuzz_tum_lists SOURCES fuzz_tum_lists.cpp LIBS objrecon::io)
objrecon_add_fuzzer(fuzz_ply SOURCES fuzz_ply.cpp LIBS objrecon::io)
objrecon_add_fuzzer(fuzz_obj SOURCES fuzz_obj.cpp LIBS objrecon::io)
objrecon_add_fuzzer(fuzz_image SOURCES fuzz_image.cpp LIBS objrecon::io)
target_include_directories(fuzz_image PRIVATE ${PROJECT_SOURCE_DIR}/src/io)  # image_header.hpp

# The model containers: their parsers only (pure functions over bytes), not the OpenCV DNN stages.
set(seg ${PROJECT_SOURCE_DIR}/src/segment_dnn)
objrecon_add_fuzzer(fuzz_yolact_model
  SOURCES fuzz_yolact_model.cpp ${seg}/model_file.cpp ${seg}/priors.cpp ${seg}/boxes.cpp ${seg}/fast_nms.cpp
  LIBS objrecon::core nlohmann_json::nlohmann_json)
target_include_directories(fuzz_yolact_model PRIVATE ${seg}/include)
set(vj ${PROJECT_SOURCE_DIR}/src/vjtr_dnn)
objrecon_add_fuzzer(fuzz_vjtr_model SOURCES fuzz_vjtr_model.cpp ${vj}/model_file.cpp
                    LIBS nlohmann_json::nlohmann_json)
target_include_directories(fuzz_vjtr_model PRIVATE ${vj}/include)
