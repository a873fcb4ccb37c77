# The Python side of YOLACT++ (training/: model, DCN, post-processing, export, conversion of
# official checkpoints, data, losses, training loop) under pytest, as one ctest test.
set(OBJRECON_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with torch, torchvision, onnx, cv2 and pytest")
add_test(NAME python_training
         COMMAND ${CMAKE_COMMAND} -DPYTHON=${OBJRECON_PYTHON} -DTESTS=${PROJECT_SOURCE_DIR}/training/tests
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.cmake
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/training)
set_tests_properties(python_training PROPERTIES TIMEOUT 900 SKIP_REGULAR_EXPRESSION "objrecon-skip:")

# The Python bindings (python/) under pytest with the module from the build tree; the CLI is the
# oracle of its parity tests.
if(OBJRECON_BUILD_PYTHON)
  add_test(NAME python_bindings
           COMMAND ${CMAKE_COMMAND} -DPYTHON=${OBJRECON_PYTHON} -DTESTS=${PROJECT_SOURCE_DIR}/python/tests
                   "-DIMPORTS=numpy, pytest, cv2, objrecon" "-DPRELOAD=${OBJRECON_SANITIZE_PRELOAD}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.cmake
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/python/tests)
  set_tests_properties(python_bindings PROPERTIES TIMEOUT 900 SKIP_REGULAR_EXPRESSION "objrecon-skip:"
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;OBJRECON_CLI=$<TARGET_FILE:objrecon>")
  # Under ASan the interpreter is not instrumented and does not free its own objects at exit, so
  # LeakSanitizer cannot tell a leak of the bindings from CPython's: leak checking is off for this
  # test only (memory errors and UB are still checked; the libraries' leaks are checked by the
  # C++ tests).
  if(OBJRECON_SANITIZE MATCHES "address")
    set_tests_properties(python_bindings PROPERTIES ENVIRONMENT_MODIFICATION "ASAN_OPTIONS=string_append::detect_leaks=0")
  endif()
endif()
