# revisit::core — the portable library. Each layer folder adds its own sources.
add_library(revisit_core STATIC)
add_library(revisit::core ALIAS revisit_core)
target_include_directories(revisit_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                              $<INSTALL_INTERFACE:${REVISIT_INSTALL_INCLUDEDIR}>)
target_link_libraries(revisit_core PUBLIC revisit::eigen revisit::ccd PRIVATE revisit_core_flags)
# Consumers compile core headers with the same rules (no exceptions are needed to use them).
target_compile_options(revisit_core INTERFACE -ffp-contract=off)

add_subdirectory(common)
add_subdirectory(map)
add_subdirectory(plan)
add_subdirectory(explore)
