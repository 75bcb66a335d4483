// libFuzzer target: the numeric path. The bytes set numbers (motion, lengths, estimates, masses,
// gravity, a load, solver settings) into data/examples/four_bar.json, which is then parsed and run
// in memory (runInMemory); a numerical failure must be reported in the outcome, never thrown, and
// the outcome must agree with the tables (harness.hpp). MIXEDLOOP_FUZZ_CHECK_FINITE=1 also
// requires every number of a complete step to be finite.
#include "harness.hpp"

#include <memory>

namespace {
std::unique_ptr<mixedloop::fuzz::RunHarness> harness;
bool check_finite = false;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  harness = std::make_unique<mixedloop::fuzz::RunHarness>(MIXEDLOOP_FUZZ_DATA_DIR
                                                          "/examples/four_bar.json");
  check_finite = mixedloop::fuzz::checkFiniteFromEnvironment();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string finding = harness->check(data, size, check_finite);
  if (!finding.empty()) mixedloop::fuzz::report("fuzz_run", finding);
  return 0;
}
