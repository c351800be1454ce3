# revisit::hal — the port boundary: interfaces only.
add_library(revisit_hal INTERFACE)
add_library(revisit::hal ALIAS revisit_hal)
target_include_directories(revisit_hal INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                                $<INSTALL_INTERFACE:${REVISIT_INSTALL_INCLUDEDIR}>)
target_link_libraries(revisit_hal INTERFACE revisit::core)
