# test_cli_compare checks `mlrobot compare` against Orocos KDL's recursive Newton-Euler (a
# test-only dependency, as for test_dynamics_kdl), built from the configuration's JSON.
find_package(orocos_kdl REQUIRED)
target_include_directories(${name} PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(${name} PRIVATE ${orocos_kdl_LIBRARIES} nlohmann_json::nlohmann_json)
