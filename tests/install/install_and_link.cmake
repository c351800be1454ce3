# ctest script: installs this build into a fresh prefix, then configures, builds and runs the
# consumer project against it. Any failing step fails the test.
# -D BUILD_DIR, SOURCE_DIR (the consumer), WORK_DIR, GENERATOR, CXX, C; the build's CXX_FLAGS and
# LINKER_FLAGS (a sanitizer build's library needs them in its users too); TOOLCHAIN and EMULATOR
# for cross builds (empty otherwise).
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix}
                COMMAND_ERROR_IS_FATAL ANY)
foreach(f include/revisit/core/map/dynamic_map.hpp include/revisit/hal/motion.hpp
          lib/cmake/Revisit/RevisitConfig.cmake lib/cmake/Revisit/RevisitConfigVersion.cmake)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
if(EXISTS ${prefix}/include/revisit/core/map/dynamic_map_detail.hpp)
  message(FATAL_ERROR "an internal header was installed")
endif()
set(toolchain_arg "")
if(TOOLCHAIN)
  set(toolchain_arg -DCMAKE_TOOLCHAIN_FILE=${TOOLCHAIN})
endif()
# Revisit_DIR rather than a prefix path: a cross toolchain re-roots package searches.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/build -G ${GENERATOR}
                        ${toolchain_arg} -DRevisit_DIR=${prefix}/lib/cmake/Revisit
                        -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_C_COMPILER=${C}
                        -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
                        "-DCMAKE_EXE_LINKER_FLAGS=${LINKER_FLAGS}"
                COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build COMMAND_ERROR_IS_FATAL ANY)
execute_process(COMMAND ${EMULATOR} ${WORK_DIR}/build/consumer COMMAND_ERROR_IS_FATAL ANY)
