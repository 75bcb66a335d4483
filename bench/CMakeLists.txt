# Benchmarks: built with the project (not run by the tests). Needs Google Benchmark.
find_package(benchmark REQUIRED)

add_executable(mixedloop_bench bench_step.cpp)
target_link_libraries(mixedloop_bench PRIVATE mixedloop::mixedloop benchmark::benchmark)

# Fixed repetitions of one stage, for callgrind (count_instructions.sh).
add_executable(mixedloop_count count_steps.cpp)
target_link_libraries(mixedloop_count PRIVATE mixedloop::mixedloop)
