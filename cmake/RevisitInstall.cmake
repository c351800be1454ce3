# `cmake --install` gives a prefix that another CMake project uses with
# `find_package(Revisit CONFIG)`: revisit::core (the static library and its headers),
# revisit::hal (headers) and what they link (Eigen's headers, libccd), plus the `revisit` tool
# in host builds. The headers keep their paths: `#include "core/map/dynamic_map.hpp"`.
include(CMakePackageConfigHelpers)

set(REVISIT_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/Revisit)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/core ${PROJECT_SOURCE_DIR}/hal
        DESTINATION ${REVISIT_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp" PATTERN "*_detail.hpp" EXCLUDE)

set_target_properties(revisit_core PROPERTIES EXPORT_NAME core)
set_target_properties(revisit_hal PROPERTIES EXPORT_NAME hal)
set_target_properties(revisit_eigen PROPERTIES EXPORT_NAME eigen)
set_target_properties(revisit_ccd PROPERTIES EXPORT_NAME ccd)
# Only link-time entries of the static library's private flags; they carry no options outward.
set_target_properties(revisit_core_flags PROPERTIES EXPORT_NAME core_flags)
set_target_properties(revisit_strict_flags PROPERTIES EXPORT_NAME strict_flags)

install(TARGETS revisit_core revisit_hal revisit_eigen revisit_ccd revisit_core_flags
                revisit_strict_flags
        EXPORT RevisitTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT RevisitTargets NAMESPACE revisit:: DESTINATION ${REVISIT_INSTALL_CMAKEDIR})

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/RevisitConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/RevisitConfig.cmake INSTALL_DESTINATION ${REVISIT_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/RevisitConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/RevisitConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/RevisitConfigVersion.cmake
        DESTINATION ${REVISIT_INSTALL_CMAKEDIR})
