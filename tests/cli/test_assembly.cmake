# test_assembly edits configurations as JSON.
target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
