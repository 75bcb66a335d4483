# test_output_options writes configurations and reads run.json.
target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
