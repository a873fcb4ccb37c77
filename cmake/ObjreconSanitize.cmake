# OBJRECON_SANITIZE: build every objrecon target (libraries, the tool, the Python module, the ROS
# node, tests, benchmarks) with GCC's or Clang's sanitizers. Included before any target is made,
# so the flags reach all of them; the build type stays the user's choice.
#   -DOBJRECON_SANITIZE=address,undefined   ASan + LSan + UBSan (scripts/test-sanitizers asan)
#   -DOBJRECON_SANITIZE=thread              TSan (scripts/test-sanitizers tsan)
# Findings are fatal: -fno-sanitize-recover=all makes UBSan abort like ASan does, so a report
# fails its test. OBJRECON_SANITIZE_FLAGS (default -O1 -g1: line tables for the reports, a
# quarter of the compile time of -O2 -g) come after the build type's flags and so override them.
set(OBJRECON_SANITIZE "" CACHE STRING
    "Comma-separated sanitizers for every objrecon target: address, undefined, leak, thread (empty: none)")
set_property(CACHE OBJRECON_SANITIZE PROPERTY STRINGS "" "address,undefined" "address" "undefined" "thread")
set(OBJRECON_SANITIZE_FLAGS "-O1 -g1" CACHE STRING
    "Optimisation and debug-info flags of a sanitizer build (after the build type's own flags)")

function(objrecon_enable_sanitizers)
  if(NOT OBJRECON_SANITIZE)
    return()
  endif()
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "^(GNU|Clang)$")
    message(FATAL_ERROR "OBJRECON_SANITIZE needs GCC or Clang, not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  string(REPLACE "," ";" names "${OBJRECON_SANITIZE}")
  foreach(name IN LISTS names)
    if(NOT name MATCHES "^(address|undefined|leak|thread)$")
      message(FATAL_ERROR "OBJRECON_SANITIZE: unknown sanitizer '${name}' (address, undefined, leak or thread)")
    endif()
  endforeach()
  if("thread" IN_LIST names AND ("address" IN_LIST names OR "leak" IN_LIST names))
    message(FATAL_ERROR "OBJRECON_SANITIZE: thread cannot be combined with address or leak")
  endif()
  separate_arguments(extra UNIX_COMMAND "${OBJRECON_SANITIZE_FLAGS}")
  set(flags -fsanitize=${OBJRECON_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_compile_options(${flags} ${extra})
  add_link_options(-fsanitize=${OBJRECON_SANITIZE})
  # For builds outside this tree that link the sanitized libraries (tests/package: the consumer).
  string(REPLACE ";" " " joined "${flags}")
  set(OBJRECON_SANITIZE_CXX_FLAGS "${joined}" PARENT_SCOPE)
  # The sanitizer runtime, for the tests that load instrumented code into a program that is not
  # instrumented (/usr/bin/python3 importing the objrecon module): they LD_PRELOAD it.
  if("thread" IN_LIST names)
    set(runtime libtsan.so)
  elseif("address" IN_LIST names)
    set(runtime libasan.so)
  else()
    set(runtime libubsan.so)
  endif()
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=${runtime} OUTPUT_VARIABLE path
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  get_filename_component(path "${path}" REALPATH)
  if(NOT EXISTS "${path}")
    message(FATAL_ERROR "OBJRECON_SANITIZE: ${CMAKE_CXX_COMPILER} has no ${runtime}")
  endif()
  # libstdc++ is preloaded too: the runtime's __cxa_throw interceptor finds the real one only if
  # libstdc++ is already loaded when the runtime starts (else "real___cxa_throw != 0" aborts
  # python at the module's first C++ exception).
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so OUTPUT_VARIABLE stdcxx
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  get_filename_component(stdcxx "${stdcxx}" REALPATH)
  if(EXISTS "${stdcxx}")
    string(APPEND path ":${stdcxx}")
  endif()
  set(OBJRECON_SANITIZE_PRELOAD "${path}" PARENT_SCOPE)
  message(STATUS "objrecon: sanitizers ${OBJRECON_SANITIZE} (${joined} ${OBJRECON_SANITIZE_FLAGS})")
endfunction()
