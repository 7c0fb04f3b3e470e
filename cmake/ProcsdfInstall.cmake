# `cmake --install`: the procsdf command, the static libraries, their headers and a CMake package,
# so that another project can say find_package(procsdf CONFIG) and link procsdf::procsdf.
# The libraries are static (as the Debian glslang and SPIRV-Cross are), so the package config
# finds their dependencies again (procsdfConfig.cmake.in); header-only private ones (nlohmann-json,
# stb) were only needed to build and are left out of the exported link interfaces.
include(CMakePackageConfigHelpers)

set_target_properties(procsdf_core PROPERTIES EXPORT_NAME core)
set_target_properties(procsdf_vk PROPERTIES EXPORT_NAME vk_backend)
install(TARGETS procsdf_api procsdf_vk procsdf_core EXPORT procsdfTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS procsdf RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
foreach(dir core/include vk_backend/include api/include)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/procsdf DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()

set(PROCSDF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/procsdf)
install(EXPORT procsdfTargets NAMESPACE procsdf:: DESTINATION ${PROCSDF_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/procsdfConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/procsdfConfig.cmake
                              INSTALL_DESTINATION ${PROCSDF_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/procsdfConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/procsdfConfig.cmake ${PROJECT_BINARY_DIR}/procsdfConfigVersion.cmake
        DESTINATION ${PROCSDF_CMAKE_DIR})
