find_package(nlohmann_json 3 REQUIRED)
objrecon_add_test(test_runner SOURCES test_runner.cpp LIBS objrecon::pipeline nlohmann_json::nlohmann_json)
objrecon_add_test(test_resume SOURCES test_resume.cpp LIBS objrecon::pipeline nlohmann_json::nlohmann_json)
objrecon_add_test(test_batch SOURCES test_batch.cpp LIBS objrecon::pipeline nlohmann_json::nlohmann_json)

# objrecon run killed with SIGKILL at 20 random points (fixed seed), each folder finished with
# --resume and compared with an uninterrupted run (tests/pipeline/kill_resume.py; Python stdlib only).
set(OBJRECON_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with torch, torchvision, onnx, cv2 and pytest")
# Sanitizer builds (OBJRECON_SANITIZE) kill at the first 5 of those points: 20 took > 600 s under
# TSan (70 s normally).
if(OBJRECON_SANITIZE)
  set(kill_points 5)
else()
  set(kill_points 20)
endif()
if(TARGET objrecon)
  add_test(NAME run_kill_resume
           COMMAND ${OBJRECON_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.py $<TARGET_FILE:objrecon>
                   ${CMAKE_CURRENT_BINARY_DIR}/kill_resume --kills ${kill_points} --seed 10 --frames 8)
  set_tests_properties(run_kill_resume PROPERTIES TIMEOUT 600 LABELS crash)
endif()

# The 1,000-frame soak (scripts/soak): resident memory sampled during objrecon run, growth after
# warm-up < 1 %. Label soak: `ctest -L soak` alone, `ctest -LE soak` without it.
# Sanitizer builds soak 100 frames (warm-up the first 30), to stay within the 900 s, with a 25 %
# limit: their RSS is the sanitizer's allocator, shadow and metadata (over the last 70 frames
# TSan +2.4 and +3.7 %, ASan +1.45 %), so only a gross growth fails; LeakSanitizer checks leaks.
if(OBJRECON_SANITIZE)
  set(soak_frames --frames 100 --warmup-frames 30 --max-growth 25)
else()
  set(soak_frames --frames 1000)
endif()
if(TARGET objrecon)
  add_test(NAME soak_1000
           COMMAND ${OBJRECON_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/soak ${soak_frames} --objrecon $<TARGET_FILE:objrecon>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/soak)
  set_tests_properties(soak_1000 PROPERTIES TIMEOUT 900 LABELS soak)
  # The --fuse options misused or out of range: one error line, exit 1, nothing written.
  add_test(NAME run_option_errors COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_option_errors.sh
                                          $<TARGET_FILE:objrecon> ${CMAKE_CURRENT_BINARY_DIR}/run_option_errors)
  set_tests_properties(run_option_errors PROPERTIES TIMEOUT 300)
endif()
objrecon_add_test(test_fusion_run SOURCES test_fusion_run.cpp LIBS objrecon::pipeline objrecon::eval objrecon::synth objrecon::segment nlohmann_json::nlohmann_json)
objrecon_add_test(test_segment_every SOURCES test_segment_every.cpp LIBS objrecon::pipeline objrecon::eval objrecon::synth objrecon::segment nlohmann_json::nlohmann_json)
# Steady-state frames of run allocate no large heap blocks (a counting operator new of its own).
objrecon_add_test(test_steady_alloc SOURCES test_steady_alloc.cpp LIBS objrecon::pipeline objrecon::synth objrecon::segment)
