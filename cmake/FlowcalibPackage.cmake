# `cpack -G DEB` in the build folder: a Debian package of what `cmake --install` installs, at the
# same prefix (/usr/local unless configured otherwise, where Debian's python3, man and
# bash-completion look), its dependencies those of the linked libraries (dpkg-shlibdeps) and
# of what is opened at run time (OpenBLAS) or imported (numpy, for the Python module).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME flowcalib)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "finds a LiDAR's rotational miscalibration from the scene flow of static points")
set(CPACK_PACKAGE_CONTACT "FlowCalib maintainers <maintainers@flowcalib.invalid>")
set(CPACK_PACKAGING_INSTALL_PREFIX ${CMAKE_INSTALL_PREFIX})
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(depends libopenblas0)
if(FLOWCALIB_BUILD_PYTHON)  # a native module is built for one Python version
  math(EXPR next_minor "${Python3_VERSION_MINOR} + 1")
  list(APPEND depends "python3 (>= ${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR})"
       "python3 (<< ${Python3_VERSION_MAJOR}.${next_minor})" python3-numpy)
endif()
list(JOIN depends ", " CPACK_DEBIAN_PACKAGE_DEPENDS)
include(CPack)
