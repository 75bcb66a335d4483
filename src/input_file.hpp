#pragma once
// Bounded reading of the files a run reads (the run configuration, a URDF robot), and the name
// check shared by the JSON and URDF readers: private to mixedloop::io (README "Bounded inputs").

#include <cstddef>
#include <cstdint>
#include <string>

namespace mixedloop {
namespace detail {

/// The default input size limit: 64 MiB, a thousand times the largest robot in data/.
constexpr std::uint64_t kDefaultMaxInputSize = 64ull << 20;
/// The environment variable that sets another limit, in bytes (a positive integer).
constexpr const char* kMaxInputSizeVariable = "MIXEDLOOP_MAX_INPUT_SIZE";
/// The deepest nesting of JSON arrays and objects, and of XML elements, that a reader accepts.
constexpr int kMaxNestingDepth = 64;

/// The input size limit in bytes: $MIXEDLOOP_MAX_INPUT_SIZE, or kDefaultMaxInputSize. Throws
/// InputError for a value that is not a positive integer.
std::uint64_t maxInputSize();

/// The whole text of `path`, which must be a regular file (after symbolic links) of at most
/// maxInputSize() bytes. The type is taken with stat before the file is opened, and the open does
/// not block (O_NONBLOCK), so a FIFO, a directory or a device fails at once. `what` names the file
/// in the open and read errors ("the file", "the URDF file"). Throws InputError "PATH: what".
std::string readInputFile(const std::string& path, const char* what);

/// Empty if `name` is printable (no byte below 0x20 and no DEL; UTF-8 multi-byte characters
/// pass), otherwise what is wrong with it, e.g. "name 'a\x0ab' contains a control character
/// (0x0a at byte 1): names must be printable". `noun` says what the string is ("name", "path").
std::string nameDefect(const std::string& name, const char* noun = "name");

/// `name` as it may be printed in a message whatever it holds: control bytes as \xNN.
std::string printableName(const std::string& name);

}  // namespace detail
}  // namespace mixedloop
