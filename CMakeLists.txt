cmake_minimum_required(VERSION 3.16)
project(mixedloop VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Kinematic and dynamic analysis of mixed-loop robots")

if(NOT DEFINED PROJECT_IS_TOP_LEVEL)  # CMake < 3.21
  string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" PROJECT_IS_TOP_LEVEL)
endif()

option(MIXEDLOOP_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(MIXEDLOOP_BUILD_APPS "Build the mlrobot command" ${PROJECT_IS_TOP_LEVEL})
set(_mixedloop_bench_default OFF)
if(PROJECT_IS_TOP_LEVEL)
  find_package(benchmark QUIET)
  set(_mixedloop_bench_default ${benchmark_FOUND})
endif()
option(MIXEDLOOP_BUILD_BENCH "Build the benchmarks (Google Benchmark; not run by the tests)"
       ${_mixedloop_bench_default})
option(MIXEDLOOP_INSTALL "Generate the install rules" ${PROJECT_IS_TOP_LEVEL})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES AND PROJECT_IS_TOP_LEVEL)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# libFuzzer targets in fuzz/ (scripts/fuzz.sh): clang only, in a build directory of their own,
# since every translation unit of that build gets ASan, UBSan and the fuzzer's instrumentation.
option(MIXEDLOOP_BUILD_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments the whole build)" OFF)
if(MIXEDLOOP_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MIXEDLOOP_BUILD_FUZZ needs clang (-fsanitize=fuzzer), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# mixedloop::core: the header-only core, the whole per-step path; Eigen is its only dependency.
add_library(mixedloop_core INTERFACE)
add_library(mixedloop::core ALIAS mixedloop_core)
set_target_properties(mixedloop_core PROPERTIES EXPORT_NAME core)
target_compile_features(mixedloop_core INTERFACE cxx_std_17)
target_include_directories(mixedloop_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(mixedloop_core INTERFACE Eigen3::Eigen)

# mixedloop::io: run configurations (JSON), URDF, the step tables and the run loop, compiled;
# mixedloop::mixedloop: both.
option(MIXEDLOOP_BUILD_IO "Build mixedloop::io (needs nlohmann-json, urdfdom, tinyxml2)" ON)
if(MIXEDLOOP_BUILD_IO)
  find_package(nlohmann_json 3 REQUIRED)
  find_package(urdfdom REQUIRED)
  find_package(tinyxml2 REQUIRED)
  file(GLOB MIXEDLOOP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
  # The HTML report's page and the vendored three.js and uPlot (report/), compiled in as arrays.
  set(MIXEDLOOP_REPORT_FILES
    report.html report.css report.js
    vendor/three/three.core.min.js vendor/three/three.module.min.js vendor/three/OrbitControls.js
    vendor/three/LICENSE vendor/uplot/uPlot.iife.min.js vendor/uplot/uPlot.min.css vendor/uplot/LICENSE)
  set(_report_deps "")
  foreach(_f IN LISTS MIXEDLOOP_REPORT_FILES)
    list(APPEND _report_deps ${CMAKE_CURRENT_SOURCE_DIR}/report/${_f})
  endforeach()
  string(REPLACE ";" "|" _report_files_arg "${MIXEDLOOP_REPORT_FILES}")
  add_custom_command(
    OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.cpp
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.cpp
            -DBASE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/report "-DFILES=${_report_files_arg}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
    DEPENDS ${_report_deps} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
    COMMENT "Embedding the report's page and libraries (report/)"
    VERBATIM)
  add_library(mixedloop_io STATIC ${MIXEDLOOP_SOURCES} ${CMAKE_CURRENT_BINARY_DIR}/generated/report_assets.cpp)
  target_include_directories(mixedloop_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  add_library(mixedloop::io ALIAS mixedloop_io)
  set_target_properties(mixedloop_io PROPERTIES EXPORT_NAME io OUTPUT_NAME mixedloop_io
                                                POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(mixedloop_io
    PUBLIC mixedloop_core
    PRIVATE nlohmann_json::nlohmann_json urdfdom::urdfdom_model tinyxml2::tinyxml2)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(mixedloop_io PRIVATE -Wall -Wextra -Wpedantic)
  endif()
  add_library(mixedloop INTERFACE)
  add_library(mixedloop::mixedloop ALIAS mixedloop)
  set_target_properties(mixedloop PROPERTIES EXPORT_NAME mixedloop)
  target_link_libraries(mixedloop INTERFACE mixedloop_core mixedloop_io)
else()
  set(MIXEDLOOP_BUILD_APPS OFF)
  set(MIXEDLOOP_BUILD_TESTS OFF)
  set(MIXEDLOOP_BUILD_BENCH OFF)
endif()

if(MIXEDLOOP_BUILD_APPS)
  add_subdirectory(apps/mlrobot)
endif()

if(MIXEDLOOP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(MIXEDLOOP_BUILD_FUZZ)
  if(NOT MIXEDLOOP_BUILD_IO)
    message(FATAL_ERROR "MIXEDLOOP_BUILD_FUZZ needs MIXEDLOOP_BUILD_IO")
  endif()
  add_subdirectory(fuzz)
endif()

if(MIXEDLOOP_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# The Python package's extension module (pip install . sets this; see pyproject.toml).
option(MIXEDLOOP_BUILD_PYTHON "Build the Python extension module mixedloop._core (nanobind)" OFF)
if(MIXEDLOOP_BUILD_PYTHON)
  if(NOT MIXEDLOOP_BUILD_IO)
    message(FATAL_ERROR "MIXEDLOOP_BUILD_PYTHON needs MIXEDLOOP_BUILD_IO")
  endif()
  add_subdirectory(python)
endif()

if(MIXEDLOOP_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS mixedloop_core EXPORT mixedloopCoreTargets)
  install(DIRECTORY include/mixedloop DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT mixedloopCoreTargets NAMESPACE mixedloop::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mixedloop)
  if(MIXEDLOOP_BUILD_IO)
    install(TARGETS mixedloop_io mixedloop EXPORT mixedloopIoTargets
            ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(EXPORT mixedloopIoTargets NAMESPACE mixedloop::
            DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mixedloop)
  endif()
  configure_package_config_file(cmake/mixedloopConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/mixedloopConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mixedloop)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/mixedloopConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/mixedloopConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/mixedloopConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mixedloop)
  if(MIXEDLOOP_BUILD_APPS)
    install(TARGETS mlrobot RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endif()
