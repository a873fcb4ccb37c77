# The Debian package: `cpack -G DEB` in the build folder (scripts/package) writes
# objrecon_<version>_amd64.deb with the tool, the shared libraries, the headers, the CMake package
# and the shipped model, installed under /usr.
set(CPACK_PACKAGE_NAME objrecon)
set(CPACK_PACKAGE_VENDOR "objrecon")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "clean, labelled, metric 3D point clouds of the objects an RGB-D camera sees")
set(CPACK_PACKAGE_DESCRIPTION
    "objrecon turns RGB-D recordings (YCB-Video, TUM RGB-D, plain folders) into labelled metric object\n"
    "point clouds: instance segmentation, VJTR depth recovery and BCC-Drop outlier removal, on a CPU.\n"
    "Contains the objrecon tool, its shared libraries, headers and CMake package (find_package(objrecon)).")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # objrecon_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "objrecon team <objrecon@users.noreply.github.com>")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
# Runtime dependencies from the ELF files (dpkg-shlibdeps); the package's own libraries get a
# shlibs file so that they resolve among themselves.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# libobjrecon_viz opens OSMesa and GLFW at run time (src/viz/gl_libraries.cpp), and
# libobjrecon_io opens libmatio (src/io/matio_library.cpp), so dpkg-shlibdeps cannot see them;
# the shlibdeps list is appended to this one.
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libosmesa6, libglfw3, libmatio11")
set(CPACK_DEBIAN_PACKAGE_GENERATE_SHLIBS ON)
# Building against the headers needs Eigen (find_dependency in objrecon-config.cmake).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libeigen3-dev, cmake, g++")
include(CPack)
