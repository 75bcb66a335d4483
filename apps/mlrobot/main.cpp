// mlrobot: a thin command line over the mixedloop library.
#include <mixedloop/mixedloop.hpp>

#include <iostream>

int main()
{
  std::cout << "mlrobot " << MIXEDLOOP_VERSION_STRING << "\n";
  return 0;
}
