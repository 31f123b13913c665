# install() + exported targets so that another project can find_package(fastfrenet) and link fastfrenet::kernels.
include(CMakePackageConfigHelpers)
include(GNUInstallDirs)
install(EXPORT fastfrenetTargets NAMESPACE fastfrenet:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fastfrenet)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/fastfrenetConfig.cmake.in
  ${PROJECT_BINARY_DIR}/fastfrenetConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fastfrenet)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/fastfrenetConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/fastfrenetConfig.cmake ${PROJECT_BINARY_DIR}/fastfrenetConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/fastfrenet)
