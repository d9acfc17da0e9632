# cmake --install <build> [--prefix P]: the lcpr program, the shared library lcpr::lcpr with its
# public headers and package configuration (find_package(lcpr CONFIG REQUIRED)), and the Python
# module; cpack -G DEB makes a Debian package of the same tree.
include(CMakePackageConfigHelpers)

# Debian's python3 looks for modules in <prefix>/lib/python3/dist-packages.
set(LCPR_INSTALL_PYTHONDIR "lib/python3/dist-packages" CACHE STRING "Where the Python module is installed (relative to the prefix)")

install(TARGETS lcpr RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(LCPR_BUILD_LIBRARY)
  install(TARGETS lcpr_library EXPORT lcprTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} NAMELINK_COMPONENT Unspecified)
  install(DIRECTORY include/lcpr DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
  install(FILES "${CMAKE_BINARY_DIR}/include/lcpr/Version.hpp" DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/lcpr)
  set(_cmakedir ${CMAKE_INSTALL_LIBDIR}/cmake/lcpr)
  install(EXPORT lcprTargets NAMESPACE lcpr:: DESTINATION ${_cmakedir})
  configure_package_config_file(cmake/lcprConfig.cmake.in "${CMAKE_BINARY_DIR}/lcprConfig.cmake"
    INSTALL_DESTINATION ${_cmakedir} PATH_VARS LCPR_INSTALL_PYTHONDIR)
  write_basic_package_version_file("${CMAKE_BINARY_DIR}/lcprConfigVersion.cmake"
    VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
  install(FILES "${CMAKE_BINARY_DIR}/lcprConfig.cmake" "${CMAKE_BINARY_DIR}/lcprConfigVersion.cmake"
    DESTINATION ${_cmakedir})
endif()

if(LCPR_BUILD_PYTHON)
  install(TARGETS lcpr_python LIBRARY DESTINATION ${LCPR_INSTALL_PYTHONDIR})
endif()

# A .deb of the installed tree (cpack -G DEB in the build folder); its dependencies are read from
# the shared objects by dpkg-shlibdeps.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME lcpr)
set(CPACK_PACKAGE_CONTACT "lcpr developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "LCPR multimodal (LiDAR + camera) place recognition: program, C++ library, Python module")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
include(CPack)
