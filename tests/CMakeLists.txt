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

# The paths the tests read are compiled into one generated source (test_paths.cpp), not into
# every test: tests/support/test_paths.hpp only declares them, so the tests' objects do not depend
# on where the checkout is, and ccache (scripts/test.sh) reuses them from another clone. Only the
# small generated file is compiled again.
set(_mixedloop_mlrobot_path "")
if(TARGET mlrobot)
  set(_mixedloop_mlrobot_path "$<TARGET_FILE:mlrobot>")
endif()
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/test_paths.cpp CONTENT
"#include \"test_paths.hpp\"
namespace mixedloop_test {
const char* sourceDir() { return \"${PROJECT_SOURCE_DIR}\"; }
const char* testDataDir() { return \"${CMAKE_CURRENT_SOURCE_DIR}/data\"; }
const char* binaryDir() { return \"${CMAKE_CURRENT_BINARY_DIR}\"; }
const char* mlrobotPath() { return \"${_mixedloop_mlrobot_path}\"; }
}
")
add_library(mixedloop_test_paths STATIC ${CMAKE_CURRENT_BINARY_DIR}/generated/test_paths.cpp)
target_include_directories(mixedloop_test_paths PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)

add_library(mixedloop_test_support INTERFACE)
target_include_directories(mixedloop_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mixedloop_test_support INTERFACE mixedloop::mixedloop ${MIXEDLOOP_CATCH_MAIN}
                      mixedloop_test_paths)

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

# The README's "Using the library" example, taken from README.md at configure time, compiled and
# run as a test: the code a new user copies is the code that is tested.
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/README.md)
file(READ ${PROJECT_SOURCE_DIR}/README.md _mixedloop_readme)
string(REGEX MATCH "<!-- example: test_readme_example -->\n```cpp\n(.*)\n```\n<!-- end of example -->"
       _mixedloop_example "${_mixedloop_readme}")
if(NOT _mixedloop_example)
  message(FATAL_ERROR "README.md: no C++ block between <!-- example: test_readme_example --> and <!-- end of example -->")
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp.new "${CMAKE_MATCH_1}\n")
configure_file(${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp.new
               ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp COPYONLY)
add_executable(test_readme_example ${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp)
target_link_libraries(test_readme_example PRIVATE mixedloop::core)
add_test(NAME docs/test_readme_example COMMAND test_readme_example)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/packaging/CMakeLists.txt)
  add_subdirectory(packaging)
endif()
