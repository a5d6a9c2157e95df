# A downstream project: checks that an installed conformod is usable through find_package.
cmake_minimum_required(VERSION 3.25)
project(conformod_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(conformod REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE conformod::conformod)
