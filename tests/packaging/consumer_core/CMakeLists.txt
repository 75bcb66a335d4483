# A project that uses only the header core, mixedloop::core, found by find_package with the
# core component: it must configure and build with nlohmann-json, urdfdom and tinyxml2 hidden
# (check_consumer.sh core passes CMAKE_DISABLE_FIND_PACKAGE_* for them).
cmake_minimum_required(VERSION 3.16)
project(mixedloop_core_consumer LANGUAGES CXX)
find_package(mixedloop 0.1 REQUIRED COMPONENTS core)
if(TARGET mixedloop::io)
  message(FATAL_ERROR "find_package(mixedloop COMPONENTS core) loaded mixedloop::io too")
endif()
add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE mixedloop::core)
