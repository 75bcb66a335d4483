// The NumPy .npy header (npy_format.hpp).

#include "npy_format.hpp"

#include <stdexcept>

namespace mixedloop {
namespace detail {

std::string npyHeader(long long rows, long long columns)
{
  static_assert(kNpyHeaderBytes % 64 == 0 && kNpyHeaderBytes < 65536, "npy 1.0: a 16-bit header length");
  constexpr std::size_t prelude = 10;  // "\x93NUMPY", version 1.0, the header length (little-endian)
  std::string dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (" + std::to_string(rows) + ", " +
                     std::to_string(columns) + "), }";
  if (dict.size() + 1 > kNpyHeaderBytes - prelude)
    throw std::length_error("npyHeader: the shape does not fit the fixed header");
  dict.resize(kNpyHeaderBytes - prelude - 1, ' ');
  dict += '\n';
  const std::size_t n = dict.size();
  std::string h = "\x93NUMPY";
  h += '\x01';
  h += '\x00';
  h += static_cast<char>(n & 0xff);
  h += static_cast<char>((n >> 8) & 0xff);
  return h + dict;
}

}  // namespace detail
}  // namespace mixedloop
