# Eigen (header-only) and libccd. Cross builds cannot use the host's packages, so Eigen is
# taken as plain headers and libccd is built from Debian's source package.
find_path(REVISIT_EIGEN_INCLUDE_DIR Eigen/Core
  PATHS /usr/include/eigen3 PATH_SUFFIXES eigen3 NO_CMAKE_FIND_ROOT_PATH REQUIRED)
add_library(revisit_eigen INTERFACE)
add_library(revisit::eigen ALIAS revisit_eigen)
target_include_directories(revisit_eigen SYSTEM INTERFACE ${REVISIT_EIGEN_INCLUDE_DIR})
target_compile_definitions(revisit_eigen INTERFACE EIGEN_NO_MALLOC EIGEN_DONT_VECTORIZE
  EIGEN_DONT_ALIGN_STATICALLY EIGEN_MAX_STATIC_ALIGN_BYTES=0 EIGEN_NO_IO)

# revisit_add_source_libccd(TARGET): libccd from the Debian source as a static single-precision
# library. The cross builds use it as revisit::ccd; the host build adds a second copy for the
# scenario that must compute the same bits as the firmware (ports/common).
function(revisit_add_source_libccd target)
  if(NOT EXISTS ${REVISIT_LIBCCD_SOURCE_DIR}/src/ccd.c)
    message(FATAL_ERROR "libccd source not found in ${REVISIT_LIBCCD_SOURCE_DIR}: run tools/install-deps")
  endif()
  set(_ccd ${REVISIT_LIBCCD_SOURCE_DIR}/src)
  set(_ccd_gen ${CMAKE_BINARY_DIR}/libccd-single/include)
  file(MAKE_DIRECTORY ${_ccd_gen}/ccd)
  file(WRITE ${_ccd_gen}/ccd/config.h "#ifndef __CCD_CONFIG_H__\n#define __CCD_CONFIG_H__\n#define CCD_SINGLE\n#endif\n")
  file(WRITE ${_ccd_gen}/ccd/ccd_export.h "#ifndef CCD_EXPORT_H\n#define CCD_EXPORT_H\n#define CCD_EXPORT\n#endif\n")
  add_library(${target} STATIC
    ${_ccd}/ccd.c ${_ccd}/mpr.c ${_ccd}/polytope.c ${_ccd}/support.c ${_ccd}/vec3.c)
  target_include_directories(${target} SYSTEM BEFORE PUBLIC
    $<BUILD_INTERFACE:${_ccd_gen}> $<BUILD_INTERFACE:${_ccd}>
    $<INSTALL_INTERFACE:${REVISIT_INSTALL_INCLUDEDIR}/ccd-single>)
  target_compile_options(${target} PRIVATE -w -O2)
  target_compile_definitions(${target} PUBLIC CCD_STATIC_DEFINE)
  target_link_libraries(${target} PUBLIC m)
endfunction()

if(REVISIT_LIBCCD_FROM_SOURCE)
  revisit_add_source_libccd(revisit_ccd)
  # Installed beside the core (cmake/RevisitInstall.cmake): the public headers, then this build's
  # single-precision config over upstream's.
  install(DIRECTORY ${REVISIT_LIBCCD_SOURCE_DIR}/src/ccd
          DESTINATION ${REVISIT_INSTALL_INCLUDEDIR}/ccd-single FILES_MATCHING PATTERN "*.h")
  install(FILES ${CMAKE_BINARY_DIR}/libccd-single/include/ccd/config.h
                ${CMAKE_BINARY_DIR}/libccd-single/include/ccd/ccd_export.h
          DESTINATION ${REVISIT_INSTALL_INCLUDEDIR}/ccd-single/ccd)
else()
  find_path(REVISIT_CCD_INCLUDE_DIR ccd/ccd.h REQUIRED)
  find_library(REVISIT_CCD_LIBRARY ccd REQUIRED)
  add_library(revisit_ccd INTERFACE)
  target_include_directories(revisit_ccd SYSTEM INTERFACE ${REVISIT_CCD_INCLUDE_DIR})
  target_link_libraries(revisit_ccd INTERFACE ${REVISIT_CCD_LIBRARY})
endif()
add_library(revisit::ccd ALIAS revisit_ccd)
