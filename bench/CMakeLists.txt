# Google Benchmark suites. Speed is measured here, never in unit tests.
find_package(benchmark REQUIRED)

function(objrecon_add_bench name)
  cmake_parse_arguments(B "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${B_SOURCES})
  target_link_libraries(${name} PRIVATE ${B_LIBS} benchmark::benchmark objrecon_warnings)
  target_compile_definitions(${name} PRIVATE OBJRECON_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endfunction()

objrecon_add_bench(bench_bcc_drop SOURCES bench_bcc_drop.cpp LIBS objrecon::core)
objrecon_add_bench(bench_vjtr SOURCES bench_vjtr.cpp LIBS objrecon::core objrecon::io objrecon::segment)
objrecon_add_bench(bench_synth SOURCES bench_synth.cpp LIBS objrecon::synth)
objrecon_add_bench(bench_segment SOURCES bench_segment.cpp LIBS objrecon::segment objrecon::io)
objrecon_add_bench(bench_yolact SOURCES bench_yolact.cpp LIBS objrecon::segment_dnn objrecon::io)
target_compile_definitions(bench_yolact PRIVATE OBJRECON_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           OBJRECON_PARITY_DIR="${PROJECT_BINARY_DIR}/tests/segment_dnn/parity")
objrecon_add_bench(bench_vjtr_learned SOURCES bench_vjtr_learned.cpp LIBS objrecon::vjtr_dnn objrecon::io objrecon::segment)
target_compile_definitions(bench_vjtr_learned PRIVATE OBJRECON_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Heap allocations per frame of the compute stages (replaces global operator new; not a benchmark).
add_executable(alloc_count alloc_count.cpp)
target_link_libraries(alloc_count PRIVATE objrecon::segment objrecon::io objrecon::core objrecon_warnings)
target_compile_definitions(alloc_count PRIVATE OBJRECON_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
objrecon_add_bench(bench_input_limits SOURCES bench_input_limits.cpp LIBS objrecon::io)
objrecon_add_bench(bench_fusion SOURCES bench_fusion.cpp LIBS objrecon::fusion objrecon::segment objrecon::io)
objrecon_add_bench(bench_image_io SOURCES bench_image_io.cpp LIBS objrecon::io)
