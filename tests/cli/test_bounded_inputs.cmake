# test_bounded_inputs writes configurations with overflowing numbers and bad names as JSON.
target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
