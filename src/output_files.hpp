#pragma once
// Files written into an output directory as a transaction (private to mixedloop::io): the
// directory is opened once and every name is resolved in it (openat, renameat, unlinkat), a
// temporary is created exclusively and never through a symlink (O_CREAT | O_EXCL | O_NOFOLLOW),
// and a finished file is renamed over its final name, which replaces a symlink there, never its
// target. A lock file (flock) keeps a second run out of a directory in use.

#include <cstddef>
#include <string>
#include <vector>

namespace mixedloop {
namespace detail {

/// The name of the lock file in an output directory.
inline const char* lockFileName() { return ".mlrobot.lock"; }

/// The temporary of `name` written by process `pid`: ".NAME.tmp-PID".
std::string temporaryName(const std::string& name, long pid);

/// "PATH: WHAT: the system's reason for errno `error`", thrown as OutputError.
[[noreturn]] void throwOutputError(const std::string& path, const std::string& what, int error);

/// Writes all `n` bytes to `fd` (over short writes and EINTR). Returns 0, or the errno of the
/// failed write (ENOSPC, EFBIG, EIO, ...); how much of the data reached the file is then unknown.
int writeAll(int fd, const char* data, std::size_t n);

/// An output directory, open for the names in it.
class OutputDirectory {
 public:
  /// Creates `path` (and its parents) if missing and opens it. Throws InputError if it cannot be
  /// created or is not a directory (exit 3, as an unusable -o argument), OutputError if it cannot
  /// be opened.
  explicit OutputDirectory(const std::string& path);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  const std::string& path() const { return path_; }
  /// "DIR/name", for messages.
  std::string pathOf(const std::string& name) const;

  /// Takes the exclusive lock on `.mlrobot.lock` without waiting (the file is created if missing,
  /// never through a symlink, and receives this process's id). Throws OutputError naming the
  /// process that holds it. The lock is released by unlock(), the destructor, or the process's end.
  void lock();
  void unlock();

  /// Removes the temporaries ".NAME.tmp-PID" of the given names: every one if `any_process` (under
  /// the lock, no other run can be writing them), otherwise those whose process is gone.
  void removeTemporaries(const std::vector<std::string>& names, bool any_process);

  /// Throws OutputError unless `name` is missing, a regular file or a symlink (which a rename
  /// replaces): a directory, say, would refuse the rename at the end of the run.
  void checkReplaceable(const std::string& name) const;

  /// Creates this process's temporary of `name`, exclusively and without following a symlink,
  /// and returns its descriptor; `temporary` receives its name. Throws OutputError.
  int createTemporary(const std::string& name, std::string& temporary);

  /// rename(2) of `from` over `to`, both in this directory. Returns 0 or the errno.
  int renameInto(const std::string& from, const std::string& to);
  /// unlink(2) of `name` in this directory. Returns 0 or the errno (ENOENT included).
  int remove(const std::string& name);

 private:
  std::string path_;
  int fd_ = -1;
  int lock_fd_ = -1;
};

}  // namespace detail
}  // namespace mixedloop
