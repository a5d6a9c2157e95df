# A downstream project: checks that an installed conformod is usable through find_package.
#   -DCOMPONENTS=core: find_package(conformod COMPONENTS core) and a program linking conformod::core alone
#   (run.cmake hides Cairo, SQLite, CGAL and nlohmann-json from this configure);
#   otherwise: find_package(conformod) with every component and the all-in-one conformod::conformod.
cmake_minimum_required(VERSION 3.25)
project(conformod_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
if(COMPONENTS)
  find_package(conformod REQUIRED COMPONENTS ${COMPONENTS})
  add_executable(consumer core_consumer.cpp)
  target_link_libraries(consumer PRIVATE conformod::core)
else()
  find_package(conformod REQUIRED)
  add_executable(consumer main.cpp)
  target_link_libraries(consumer PRIVATE conformod::conformod)
endif()
