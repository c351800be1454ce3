revisit_add_gtest(test_explore SOURCES test_gain.cpp)
