revisit_add_gtest(test_limits SOURCES test_limits.cpp)
