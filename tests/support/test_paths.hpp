#pragma once
// The paths the tests read and write, defined in the generated tests/generated/test_paths.cpp of
// the build directory (tests/CMakeLists.txt): declared here so that no test's object depends on
// where the checkout or the build is.

namespace mixedloop_test {
const char* sourceDir();    ///< the checkout
const char* testDataDir();  ///< tests/data
const char* binaryDir();    ///< the tests' build directory (their working directory)
const char* mlrobotPath();  ///< the mlrobot executable ("" when the CLI is not built)
}  // namespace mixedloop_test

#define MIXEDLOOP_SOURCE_DIR (::mixedloop_test::sourceDir())
#define MIXEDLOOP_TEST_DATA_DIR (::mixedloop_test::testDataDir())
#define MIXEDLOOP_BINARY_DIR (::mixedloop_test::binaryDir())
#define MIXEDLOOP_MLROBOT (::mixedloop_test::mlrobotPath())
