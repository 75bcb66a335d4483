// libFuzzer target: the URDF reader (parseUrdfModel: tinyxml2, urdfdom, the URDF+ <loop>
// elements) on any bytes. InputError is the expected outcome for bad input; another exception or
// a crash is a finding (harness.hpp).
#include "harness.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  const std::string finding = mixedloop::fuzz::checkUrdf(data, size);
  if (!finding.empty()) mixedloop::fuzz::report("fuzz_urdf", finding);
  return 0;
}
