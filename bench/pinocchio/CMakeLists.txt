# Separate project: the same work as one mixedloop step, done with Pinocchio (from its PyPI wheel
# `pin`, found through `python -m cmeel cmake`). Kept apart from the main build because the wheel
# bundles its own urdfdom, which differs from the one mixedloop links. Driven by
# ../compare_pinocchio.sh.
cmake_minimum_required(VERSION 3.16)
project(mixedloop_vs_pinocchio LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(pinocchio REQUIRED)
find_package(benchmark REQUIRED)

# mixedloop's core is header-only over Eigen: the sources are used in place.
set(MIXEDLOOP_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
add_library(mixedloop_core INTERFACE)
target_include_directories(mixedloop_core INTERFACE ${MIXEDLOOP_ROOT}/include ${MIXEDLOOP_ROOT}/bench
                                                   ${MIXEDLOOP_ROOT}/tests/support)
target_link_libraries(mixedloop_core INTERFACE Eigen3::Eigen)

add_executable(pin_compare pin_compare.cpp)
target_link_libraries(pin_compare PRIVATE mixedloop_core pinocchio::pinocchio benchmark::benchmark)
