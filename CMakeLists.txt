cmake_minimum_required(VERSION 3.25)
project(revisit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Which parts to build. Presets set these; the defaults are a full host build.
option(REVISIT_BUILD_TESTS "GoogleTest unit, property and integration tests" ON)
option(REVISIT_BUILD_HOST_PORT "ports/linux: simulator, revisit CLI (needs OctoMap)" ON)
option(REVISIT_BUILD_BENCH "Benchmarks against OctoMap and OMPL" ON)
option(REVISIT_BUILD_FUZZ "libFuzzer targets (clang)" OFF)
option(REVISIT_BUILD_FIRMWARE "ports/cortex-m firmware images" OFF)
option(REVISIT_LIBCCD_FROM_SOURCE "Build libccd (single precision) from the Debian source package" OFF)
option(REVISIT_SCENARIO_EQUALITY_TEST "Host: cross-build the scenario and compare host/aarch64/firmware runs" OFF)
set(REVISIT_LIBCCD_SOURCE_DIR "/opt/revisit-deps/libccd" CACHE PATH "Unpacked libccd Debian source")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
# Where `cmake --install` puts the core's headers (cmake/RevisitInstall.cmake).
set(REVISIT_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/revisit)
include(RevisitCompileOptions)
include(RevisitDependencies)

# Before any add_test (firmware images, the scenario equality test, unit tests).
enable_testing()

add_subdirectory(core)
add_subdirectory(hal)
include(RevisitInstall)
add_subdirectory(ports/common)

if(REVISIT_BUILD_FIRMWARE)
  add_subdirectory(ports/cortex-m)
else()
  add_subdirectory(ports/linux)
endif()

if(REVISIT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(REVISIT_BUILD_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

if(REVISIT_BUILD_BENCH)
  add_subdirectory(bench)
endif()
