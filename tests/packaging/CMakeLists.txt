# The ways a project consumes mixedloop, each built from scratch by a test: find_package after an
# install, add_subdirectory of the source tree, and the header core alone (find_package with the
# core component, on an install without the io component and its packages).
find_program(MIXEDLOOP_BASH bash)
if(NOT MIXEDLOOP_BASH)
  return()
endif()
add_test(NAME packaging/find_package
  COMMAND ${MIXEDLOOP_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/check_consumer.sh find_package
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/find_package)
add_test(NAME packaging/add_subdirectory
  COMMAND ${MIXEDLOOP_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/check_consumer.sh add_subdirectory
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/add_subdirectory)
add_test(NAME packaging/core
  COMMAND ${MIXEDLOOP_BASH} ${CMAKE_CURRENT_SOURCE_DIR}/check_consumer.sh core
          ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/core)
set_tests_properties(packaging/find_package packaging/add_subdirectory packaging/core
                     PROPERTIES TIMEOUT 900)
