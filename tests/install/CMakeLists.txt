# The installed package, used from outside the tree: a consumer project is configured against
# the installed prefix with this build's compilers (and toolchain), built and run (under the
# cross emulator in cross builds).
add_test(NAME install_and_link
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install-and-link
                 -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
                 -DC=${CMAKE_C_COMPILER} "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}" "-DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE}"
                 "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_link.cmake)
set_tests_properties(install_and_link PROPERTIES TIMEOUT 300)
