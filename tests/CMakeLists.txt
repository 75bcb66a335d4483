# Every tests/<area>/test_<name>.cpp is one executable and one CTest test.
find_package(Catch2 3 QUIET)
if(Catch2_FOUND)
  set(MIXEDLOOP_CATCH_MAIN Catch2::Catch2WithMain)
else()
  find_package(Catch2 2 REQUIRED)
  add_library(mixedloop_catch_main STATIC catch_main.cpp)
  target_link_libraries(mixedloop_catch_main PUBLIC Catch2::Catch2)
  set(MIXEDLOOP_CATCH_MAIN mixedloop_catch_main)
endif()

add_library(mixedloop_test_support INTERFACE)
target_include_directories(mixedloop_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(mixedloop_test_support INTERFACE
  MIXEDLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  MIXEDLOOP_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  MIXEDLOOP_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}")
if(TARGET mlrobot)
  target_compile_definitions(mixedloop_test_support INTERFACE
    MIXEDLOOP_MLROBOT="$<TARGET_FILE:mlrobot>")
endif()
target_link_libraries(mixedloop_test_support INTERFACE mixedloop::mixedloop ${MIXEDLOOP_CATCH_MAIN})

file(GLOB_RECURSE MIXEDLOOP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src IN LISTS MIXEDLOOP_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(area ${dir} NAME)
  if(area STREQUAL "packaging")
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE mixedloop_test_support)
  if(EXISTS ${dir}/${name}.cmake)  # extra dependencies of one test
    include(${dir}/${name}.cmake)
  endif()
  if(TARGET mlrobot)
    add_dependencies(${name} mlrobot)
  endif()
  add_test(NAME ${area}/${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/packaging/CMakeLists.txt)
  add_subdirectory(packaging)
endif()
