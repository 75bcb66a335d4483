# test_fuzz_regressions runs the fuzz targets' checks (fuzz/harness.hpp, which edits JSON).
target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
