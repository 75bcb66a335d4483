// libFuzzer target: the numeric path. The bytes set numbers (motion, lengths, estimates, masses,
// gravity, a load, solver settings) into data/examples/four_bar.json, which is then parsed and run
// in memory (runInMemory); a numerical failure must be reported in the outcome, never thrown, and
// the outcome must agree with the tables, and every number of a complete step must be finite
// (harness.hpp).
#include "harness.hpp"

#include <memory>

namespace {
std::unique_ptr<mixedloop::fuzz::RunHarness> harness;
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***)
{
  harness = std::make_unique<mixedloop::fuzz::RunHarness>(MIXEDLOOP_FUZZ_DATA_DIR
                                                          "/examples/four_bar.json");
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string finding = harness->check(data, size);
  if (!finding.empty()) mixedloop::fuzz::report("fuzz_run", finding);
  return 0;
}
