# A project outside Revisit's tree that links the installed core, as a user's would.
cmake_minimum_required(VERSION 3.25)
project(revisit_consumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(Revisit 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE revisit::core revisit::hal)
