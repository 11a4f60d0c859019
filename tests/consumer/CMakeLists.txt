# A project that uses an installed stallflutter (tests/install_test.cmake builds it against a
# fresh `cmake --install` prefix): find_package and the exported targets alone.
cmake_minimum_required(VERSION 3.22)
project(stallflutter_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(stallflutter CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE stallflutter::stallflutter)
