// Files written into an output directory as a transaction (output_files.hpp).

#include "output_files.hpp"

#include <mixedloop/errors.hpp>
#include <mixedloop/io.hpp>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

namespace mixedloop {
namespace detail {

std::string temporaryName(const std::string& name, long pid)
{
  return "." + name + ".tmp-" + std::to_string(pid);
}

void throwOutputError(const std::string& path, const std::string& what, int error)
{
  throw OutputError(path + ": " + what + ": " + std::strerror(error), error);
}

int writeAll(int fd, const char* data, std::size_t n)
{
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (w == 0) return EIO;  // not for regular files; never loop forever
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return 0;
}

OutputDirectory::OutputDirectory(const std::string& path) : path_(path)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(path, ec);
  if (ec || !fs::is_directory(path))
    throw InputError(path + ": cannot create the output directory" + (ec ? ": " + ec.message() : std::string()));
  fd_ = ::open(path.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) throwOutputError(path, "cannot open the output directory", errno);
}

OutputDirectory::~OutputDirectory()
{
  unlock();
  if (fd_ >= 0) ::close(fd_);
}

std::string OutputDirectory::pathOf(const std::string& name) const
{
  return (std::filesystem::path(path_) / name).string();
}

void OutputDirectory::lock()
{
  if (lock_fd_ >= 0) return;
  const std::string name = lockFileName();
  const int fd = ::openat(fd_, name.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) throwOutputError(pathOf(name), "cannot open the lock file", errno);
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int e = errno;
    char text[32] = {};
    const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
    ::close(fd);
    if (e == EWOULDBLOCK) {
      std::string pid = n > 0 ? std::string(text, static_cast<std::size_t>(n)) : std::string();
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      throw OutputError(path_ + ": the output directory is in use by another mlrobot run" +
                            (pid.empty() ? std::string() : " (process " + pid + ")") + ", which holds " +
                            pathOf(name) + ": wait for it to end or choose another output directory",
                        e);
    }
    throwOutputError(pathOf(name), "cannot lock", e);
  }
  // For the message of a run refused; the lock itself is the flock, released when the process ends.
  const std::string pid = std::to_string(static_cast<long>(::getpid())) + "\n";
  if (::ftruncate(fd, 0) != 0 || writeAll(fd, pid.data(), pid.size()) != 0) {
    // The lock holds without the process id; say nothing.
  }
  lock_fd_ = fd;
}

void OutputDirectory::unlock()
{
  if (lock_fd_ < 0) return;
  ::close(lock_fd_);  // releases the flock
  lock_fd_ = -1;
}

void OutputDirectory::removeTemporaries(const std::vector<std::string>& names, bool any_process)
{
  const int dup_fd = ::openat(fd_, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dup_fd < 0) return;
  DIR* d = ::fdopendir(dup_fd);
  if (!d) {
    ::close(dup_fd);
    return;
  }
  std::vector<std::string> stale;
  while (const dirent* e = ::readdir(d)) {
    const std::string entry = e->d_name;
    for (const auto& name : names) {
      const std::string prefix = "." + name + ".tmp-";
      if (entry.size() <= prefix.size() || entry.compare(0, prefix.size(), prefix) != 0) continue;
      const std::string digits = entry.substr(prefix.size());
      if (digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
      const long pid = std::stol(digits);
      if (!any_process && (pid == static_cast<long>(::getpid()) ||
                           !(::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH)))
        continue;  // its process may still be writing it
      stale.push_back(entry);
    }
  }
  ::closedir(d);
  for (const auto& s : stale) {
    struct stat st;
    // Files and symlinks only (a symlink is removed itself, not its target).
    if (::fstatat(fd_, s.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 && !S_ISDIR(st.st_mode))
      ::unlinkat(fd_, s.c_str(), 0);
  }
}

void OutputDirectory::checkReplaceable(const std::string& name) const
{
  struct stat st;
  if (::fstatat(fd_, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) {
    if (errno == ENOENT) return;
    throwOutputError(pathOf(name), "cannot write", errno);
  }
  if (S_ISREG(st.st_mode) || S_ISLNK(st.st_mode)) return;
  const int e = S_ISDIR(st.st_mode) ? EISDIR : EEXIST;
  throw OutputError(pathOf(name) + ": cannot write: " + std::strerror(e) +
                        (S_ISDIR(st.st_mode) ? "" : " (not a regular file)") +
                        ": the name of a table is taken; nothing was written",
                    e);
}

int OutputDirectory::createTemporary(const std::string& name, std::string& temporary)
{
  temporary = temporaryName(name, static_cast<long>(::getpid()));
  const int fd = ::openat(fd_, temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  if (fd < 0) throwOutputError(pathOf(temporary), "cannot create the temporary of " + name, errno);
  return fd;
}

int OutputDirectory::renameInto(const std::string& from, const std::string& to)
{
  return ::renameat(fd_, from.c_str(), fd_, to.c_str()) == 0 ? 0 : errno;
}

int OutputDirectory::remove(const std::string& name)
{
  return ::unlinkat(fd_, name.c_str(), 0) == 0 ? 0 : errno;
}

}  // namespace detail
}  // namespace mixedloop
