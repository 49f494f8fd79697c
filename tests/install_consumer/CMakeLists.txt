# Another C++ project that uses an installed furrow through find_package (tests/CMakeLists.txt
# installs furrow into a scratch prefix, then configures, builds and runs this).
cmake_minimum_required(VERSION 3.25)
project(furrow_consumer LANGUAGES CXX)
find_package(furrow REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE furrow::furrow)
