// Catch2 2.x: the test runner's main. With Catch2 3, Catch2::Catch2WithMain provides it.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
