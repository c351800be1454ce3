# The HAL must compile under the core's rules (no exceptions, no RTTI, every warning an error).
revisit_add_gtest(test_hal SOURCES test_null_port.cpp test_storage_names.cpp
                  LIBS revisit::hal revisit_core_flags)
