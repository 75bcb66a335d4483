// libFuzzer target: the JSON run-configuration reader (parseRunConfig) on any bytes. InputError is
// the expected outcome for bad input; another exception or a crash is a finding (harness.hpp).
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  // `robot` paths resolve in data/urdf, so that the seeds from there load their URDF.
  const std::string finding =
      mixedloop::fuzz::checkConfigJson(data, size, MIXEDLOOP_FUZZ_DATA_DIR "/urdf");
  if (!finding.empty()) mixedloop::fuzz::report("fuzz_config_json", finding);
  return 0;
}
