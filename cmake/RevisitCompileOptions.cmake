# Compiler discipline for the core and the HAL: every warning is an error, and floating point
# is not contracted so that host and ARM compute the same bits.
add_library(revisit_strict_flags INTERFACE)
add_library(revisit::strict_flags ALIAS revisit_strict_flags)
target_compile_options(revisit_strict_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wdouble-promotion -Werror)

# Applied to everything we build (core, ports, tests): identical float semantics everywhere.
add_compile_options(-ffp-contract=off)

# Core code: no exceptions, no RTTI.
add_library(revisit_core_flags INTERFACE)
target_compile_options(revisit_core_flags INTERFACE
  $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti>)
target_link_libraries(revisit_core_flags INTERFACE revisit_strict_flags)

# Warnings for non-core code (ports, tests, tools): strict too, without -Wconversion noise from
# third-party headers being our problem.
add_library(revisit_tool_flags INTERFACE)
target_compile_options(revisit_tool_flags INTERFACE -Wall -Wextra -Werror)

