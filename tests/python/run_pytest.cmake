# Runs pytest on -DTESTS with -DPYTHON. When the modules of -DIMPORTS (comma-separated; default
# torch, torchvision, onnx, cv2, numpy, pytest) cannot be imported it fails under CI=true and is
# skipped elsewhere, with the reason.
# -DPRELOAD: a sanitizer runtime that python must load first, when the module it imports is
# instrumented (OBJRECON_SANITIZE builds).
set(python "${PYTHON}")
if(PRELOAD)
  set(python ${CMAKE_COMMAND} -E env "LD_PRELOAD=${PRELOAD}" "${PYTHON}")
endif()
if(NOT DEFINED IMPORTS)
  set(IMPORTS "torch, torchvision, onnx, cv2, numpy, pytest")
endif()
execute_process(COMMAND ${python} -c "import ${IMPORTS}"
                RESULT_VARIABLE rc OUTPUT_QUIET ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  string(STRIP "${err}" err)
  set(reason "${PYTHON} cannot import ${IMPORTS} (scripts/deps installs them): ${err}")
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "${reason}")
  endif()
  message("objrecon-skip: ${reason}")
  return()
endif()
execute_process(COMMAND ${python} -m pytest -q -p no:cacheprovider "${TESTS}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "pytest ${TESTS} failed (exit ${rc})")
endif()
