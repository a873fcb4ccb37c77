# ctest: installs the build into a temporary prefix, builds tests/consumer against it out of tree,
# runs the installed `objrecon --help` and the consumer on a real frame.
# -D BUILD_DIR, SOURCE_DIR, WORK_DIR, SCENE, MIN_OBJECTS, CXX_FLAGS (the build's sanitizer flags, or
# empty). Prints "SKIP: ..." (ctest's SKIP_REGULAR_EXPRESSION) when the data is missing outside CI.
if(NOT EXISTS "${SCENE}")
  if("$ENV{CI}" STREQUAL "true")
    message(FATAL_ERROR "shared data missing: ${SCENE}")
  endif()
  message("SKIP: shared data missing (${SCENE}); set OBJRECON_DATA_DIR or place ../shared beside the repository")
  return()
endif()

function(step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  set(step_out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
step(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f lib/cmake/objrecon/objrecon-config.cmake lib/cmake/objrecon/objrecon-config-version.cmake
          include/objrecon/core/reconstruct.hpp bin/objrecon share/objrecon/models/yolact-ycbv-r18l.yolact)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()

# The installed tool runs from the prefix (libraries through its RPATH).
step("${prefix}/bin/objrecon" --help)
if(NOT step_out MATCHES "batch")
  message(FATAL_ERROR "objrecon --help lists no batch command:\n${step_out}")
endif()

# The consumer: only the installed package is visible to it (no objrecon build tree).
step(${CMAKE_COMMAND} -S "${SOURCE_DIR}/tests/consumer" -B "${WORK_DIR}/build" -DCMAKE_BUILD_TYPE=Release
     "-DCMAKE_PREFIX_PATH=${prefix}" -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}")
step(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
step("${WORK_DIR}/build/consumer" "${SCENE}" ${MIN_OBJECTS})
message("${step_out}")
