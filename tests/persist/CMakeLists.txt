revisit_add_gtest(test_persist SOURCES test_map_file_roundtrip.cpp test_map_file_damage.cpp test_map_file_v1.cpp
                  test_map_file_faults.cpp test_file_storage.cpp LIBS revisit::file_storage)
