#pragma once
// The NumPy .npy format, version 1.0, for the step tables written as arrays (private to
// mixedloop::io): little-endian float64 ('<f8'), C order, shape (rows, columns). The header has a
// fixed size, its dictionary padded with spaces (which the format allows), so that the row count
// can be rewritten in place once the number of complete steps is known.

#include <cstddef>
#include <string>

namespace mixedloop {
namespace detail {

/// Bytes of every header written here: the magic, the version, the length and the padded
/// dictionary (a multiple of 64, as the format asks, so the data is aligned).
constexpr std::size_t kNpyHeaderBytes = 128;

/// The header of a float64 array of `rows` x `columns` in C order, kNpyHeaderBytes long.
std::string npyHeader(long long rows, long long columns);

}  // namespace detail
}  // namespace mixedloop
