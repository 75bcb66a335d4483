// Bounded reading of input files (src/input_file.hpp).

#include "input_file.hpp"

#include <mixedloop/errors.hpp>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace mixedloop {
namespace detail {
namespace {

const char* fileKind(mode_t mode)
{
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a file";
}

[[noreturn]] void notRegular(const std::string& path, mode_t mode)
{
  throw InputError(path + ": not a regular file (" + fileKind(mode) + ")");
}

[[noreturn]] void tooLarge(const std::string& path, const std::string& size, std::uint64_t limit)
{
  throw InputError(path + ": the file is " + size + " bytes, more than the input size limit of " +
                   std::to_string(limit) + " bytes (set " + kMaxInputSizeVariable +
                   " to change it)");
}

/// Closes the descriptor on every path out.
struct Fd {
  int fd;
  ~Fd()
  {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::uint64_t maxInputSize()
{
  const char* v = std::getenv(kMaxInputSizeVariable);
  if (!v || !*v) return kDefaultMaxInputSize;
  char* end = nullptr;
  errno = 0;
  const unsigned long long n = std::strtoull(v, &end, 10);
  if (*v < '0' || *v > '9' || *end != '\0' || errno == ERANGE || n == 0)
    throw InputError(std::string(kMaxInputSizeVariable) + ": expected a positive number of bytes, got '" +
                     printableName(v) + "'");
  return n;
}

std::string readInputFile(const std::string& path, const char* what)
{
  const std::uint64_t limit = maxInputSize();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(path + ": cannot open " + what + (errno == ENOENT ? std::string() : std::string(": ") + std::strerror(errno)));
  if (!S_ISREG(st.st_mode)) notRegular(path, st.st_mode);
  if (static_cast<std::uint64_t>(st.st_size) > limit) tooLarge(path, std::to_string(st.st_size), limit);
  // O_NONBLOCK: if the path was replaced by a FIFO after the stat, the open must not wait for a
  // writer; the fstat below then refuses it.
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
  if (f.fd < 0) throw InputError(path + ": cannot open " + what + ": " + std::strerror(errno));
  if (::fstat(f.fd, &st) != 0) throw InputError(path + ": cannot read " + what + ": " + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) notRegular(path, st.st_mode);
  std::string text;
  text.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[65536];
  while (true) {
    const ssize_t n = ::read(f.fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(path + ": cannot read " + what + ": " + std::strerror(errno));
    }
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    // The file may grow while it is read: the limit holds for what is read, not for the stat.
    if (text.size() > limit) tooLarge(path, "more than " + std::to_string(limit), limit);
  }
  return text;
}

std::string nameDefect(const std::string& name, const char* noun)
{
  for (std::size_t i = 0; i < name.size(); ++i) {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c >= 0x20 && c != 0x7f) continue;
    const std::string quoted = std::string(noun) + " '" + printableName(name) + "'";
    const std::string tail = std::string(": ") + noun + "s must be printable";
    if (c == 0) return quoted + " contains NUL (at byte " + std::to_string(i) + ")" + tail;
    char hex[8];
    std::snprintf(hex, sizeof hex, "0x%02x", c);
    return quoted + " contains a control character (" + hex + " at byte " + std::to_string(i) + ")" + tail;
  }
  return {};
}

std::string printableName(const std::string& name)
{
  std::string out;
  for (char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    } else {
      out += ch;
    }
  }
  return out;
}

}  // namespace detail
}  // namespace mixedloop
