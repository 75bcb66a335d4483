// URDF robots: not implemented yet.
#include <mixedloop/errors.hpp>
#include <mixedloop/io.hpp>

namespace mixedloop {

ModelBuilder loadUrdfBuilder(const std::string& urdf_path)
{
  throw InputError(urdf_path + ": URDF robots are not supported yet");
}

}  // namespace mixedloop
