# Orocos KDL is a test-only dependency: its recursive Newton-Euler solver is the reference for the
# driven efforts of open chains (test_dynamics_kdl.cpp).
find_package(orocos_kdl REQUIRED)
target_include_directories(test_dynamics_kdl PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(test_dynamics_kdl PRIVATE ${orocos_kdl_LIBRARIES})
