# test_cli_sweep writes each variant as a configuration file to run it alone.
target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
