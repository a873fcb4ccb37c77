# Install rules and the exported CMake package (objrecon-config.cmake, objrecon::<name> targets).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(OBJRECON_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/objrecon")
set(OBJRECON_INSTALL_MODELSDIR "${CMAKE_INSTALL_DATADIR}/objrecon/models")

# objrecon_install_library(<target> <export name>): installs the library and its include/ tree,
# exported as objrecon::<export name>.
function(objrecon_install_library target name)
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} VERSION ${PROJECT_VERSION}
                                             SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  install(TARGETS ${target} EXPORT objrecon-targets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
          INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# Called once at the end of the top-level CMakeLists.txt, after every library is declared.
function(objrecon_install_package)
  if(NOT BUILD_SHARED_LIBS)
    # Static libraries would carry their private dependencies (OpenCV, matio, OSMesa, ...) into
    # the link interface; the package is made of shared libraries only.
    message(STATUS "objrecon: BUILD_SHARED_LIBS is OFF: `cmake --install` installs the tool only, no CMake package")
    return()
  endif()
  install(EXPORT objrecon-targets NAMESPACE objrecon:: FILE objrecon-targets.cmake
          DESTINATION ${OBJRECON_INSTALL_CMAKEDIR})
  configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/objrecon-config.cmake.in
                                ${PROJECT_BINARY_DIR}/objrecon-config.cmake
                                INSTALL_DESTINATION ${OBJRECON_INSTALL_CMAKEDIR}
                                PATH_VARS CMAKE_INSTALL_INCLUDEDIR CMAKE_INSTALL_BINDIR OBJRECON_INSTALL_MODELSDIR)
  # 0.x: only the same minor version is compatible.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/objrecon-config-version.cmake
                                   VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/objrecon-config.cmake ${PROJECT_BINARY_DIR}/objrecon-config-version.cmake
          DESTINATION ${OBJRECON_INSTALL_CMAKEDIR})
endfunction()
