# Benchmarks: built with the project (not run by the tests). Needs Google Benchmark.
find_package(benchmark REQUIRED)

# The cases use the one definition of the thesis robot, tests/support/thesis_robot.hpp.
add_executable(mixedloop_bench bench_step.cpp)
target_link_libraries(mixedloop_bench PRIVATE mixedloop::core benchmark::benchmark)
target_include_directories(mixedloop_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# Fixed repetitions of one stage, for callgrind (count_instructions.sh).
add_executable(mixedloop_count count_steps.cpp)
target_link_libraries(mixedloop_count PRIVATE mixedloop::core)
target_include_directories(mixedloop_count PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# The CLI end to end against the std::to_chars floor (needs mlrobot).
if(TARGET mlrobot)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(mixedloop_bench_cli bench_cli.cpp)
  target_link_libraries(mixedloop_bench_cli PRIVATE benchmark::benchmark nlohmann_json::nlohmann_json)
  target_compile_features(mixedloop_bench_cli PRIVATE cxx_std_17)
  target_compile_definitions(mixedloop_bench_cli PRIVATE
    MIXEDLOOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MIXEDLOOP_MLROBOT="$<TARGET_FILE:mlrobot>")
  add_dependencies(mixedloop_bench_cli mlrobot)
endif()
