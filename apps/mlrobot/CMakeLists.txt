find_package(CLI11 REQUIRED)
add_executable(mlrobot main.cpp)
target_link_libraries(mlrobot PRIVATE mixedloop::mixedloop CLI11::CLI11)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(mlrobot PRIVATE -Wall -Wextra -Wpedantic)
endif()
# build/mlrobot, as the README and scripts/run-example.sh say.
set_target_properties(mlrobot PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
