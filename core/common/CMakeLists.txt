target_sources(revisit_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/crc32.cpp)
