# libFuzzer targets (MIXEDLOOP_BUILD_FUZZ, clang only; scripts/fuzz.sh builds and runs them). The
# top-level CMakeLists.txt compiles everything of this build with ASan, UBSan and the fuzzer's
# coverage instrumentation; the targets link libFuzzer's main.
foreach(target fuzz_config_json fuzz_urdf fuzz_run)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE mixedloop::mixedloop nlohmann_json::nlohmann_json)
  target_compile_definitions(${target} PRIVATE
    MIXEDLOOP_FUZZ_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
