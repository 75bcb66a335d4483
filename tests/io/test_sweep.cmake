# test_sweep edits configurations as JSON to run each variant the way a user would.
target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
