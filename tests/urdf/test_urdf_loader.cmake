# The loader test installs its own console_bridge handler to check that urdfdom's output is
# captured and the previous handler restored.
if(NOT TARGET console_bridge::console_bridge)
  find_package(console_bridge REQUIRED)
endif()
target_link_libraries(${name} PRIVATE console_bridge::console_bridge)
