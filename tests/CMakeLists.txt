# GoogleTest from Debian's source (/usr/src/googletest) so that cross builds get it too.
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
set(BUILD_GMOCK ON CACHE BOOL "" FORCE)
add_subdirectory(/usr/src/googletest ${CMAKE_BINARY_DIR}/googletest EXCLUDE_FROM_ALL)

add_library(revisit_test_support STATIC support/alloc_counter.cpp)
target_include_directories(revisit_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(revisit_test_support PUBLIC GTest::gtest GTest::gmock)

# revisit_add_gtest(NAME SOURCES a.cpp b.cpp LIBS x y): one test executable, one ctest entry.
# Tests run under CMAKE_CROSSCOMPILING_EMULATOR (qemu-aarch64) in cross builds.
function(revisit_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE revisit::core revisit_test_support GTest::gtest_main
                                        revisit_tool_flags ${ARG_LIBS})
  add_test(NAME ${name} COMMAND ${name} --gtest_color=no)
  set_tests_properties(${name} PROPERTIES TIMEOUT 900)
endfunction()

revisit_add_gtest(test_common SOURCES common/test_crc32.cpp common/test_rng.cpp
                  common/test_memory_arena.cpp common/test_alloc_counter.cpp)

# Layer test folders add their own executables.
foreach(dir map persist limits plan explore hal sim io scenario install)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
