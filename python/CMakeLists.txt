# The Python module `objrecon` (pybind11): a package folder build/python/objrecon/ holding the
# compiled extension _objrecon and the pure-Python __init__.py. Put build/python on PYTHONPATH
# to import it from the build tree (the ctest test python_bindings does).
pybind11_add_module(objrecon_python MODULE NO_EXTRAS
  src/module.cpp
  src/arrays.cpp
  src/params.cpp
  src/bind_frame.cpp
  src/bind_stages.cpp
  src/bind_result.cpp
  src/bind_eval.cpp
)
set(OBJRECON_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/objrecon)
set_target_properties(objrecon_python PROPERTIES
  OUTPUT_NAME _objrecon
  LIBRARY_OUTPUT_DIRECTORY ${OBJRECON_PYTHON_PACKAGE_DIR}
  CXX_VISIBILITY_PRESET hidden)
target_link_libraries(objrecon_python PRIVATE
  objrecon::core objrecon::io objrecon::segment objrecon::segment_dnn objrecon::pipeline objrecon::eval
  objrecon_opencv_dnn objrecon_warnings)
# The pure-Python part of the package, copied next to the extension whenever it changes.
set(OBJRECON_PYTHON_COPIES)
foreach(f objrecon/__init__.py objrecon/open3d_helpers.py)
  add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/python/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/${f} ${CMAKE_BINARY_DIR}/python/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
  list(APPEND OBJRECON_PYTHON_COPIES ${CMAKE_BINARY_DIR}/python/${f})
endforeach()
add_custom_target(objrecon_python_files ALL DEPENDS ${OBJRECON_PYTHON_COPIES})
add_dependencies(objrecon_python objrecon_python_files)

# `cmake --install`: the package folder under <prefix>/lib/python3/dist-packages (Debian's path for
# /usr; elsewhere put <prefix>/lib/python3/dist-packages on PYTHONPATH), finding the objrecon
# libraries through a relative RUNPATH.
set(OBJRECON_INSTALL_PYTHONDIR "lib/python3/dist-packages/objrecon")
set_target_properties(objrecon_python PROPERTIES INSTALL_RPATH "$ORIGIN/../../../../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS objrecon_python LIBRARY DESTINATION ${OBJRECON_INSTALL_PYTHONDIR})
install(FILES objrecon/__init__.py objrecon/open3d_helpers.py DESTINATION ${OBJRECON_INSTALL_PYTHONDIR})
