#pragma once
// The warnings of the file readers: what a reader skipped or defaulted because the analysis does
// not use it ("robot.urdf: line 12: <limit> of joint 'j1' has no velocity; not used by the
// analysis"). The library never prints: a caller that wants them holds a WarningCollector while
// it loads (mlrobot prints each as "mlrobot: warning: ...").
// Part of mixedloop::io (the readers are); <mixedloop/mixedloop.hpp> includes it.

#include <string>
#include <vector>

namespace mixedloop {

/// Collects the readers' warnings given on the calling thread while it lives, in the order given.
/// Collectors nest: the innermost one receives them. Where none is alive, warnings are dropped
/// (the worker threads of a sweep, which re-read a configuration the caller has read once).
class WarningCollector {
 public:
  WarningCollector();
  ~WarningCollector();
  WarningCollector(const WarningCollector&) = delete;
  WarningCollector& operator=(const WarningCollector&) = delete;

  const std::vector<std::string>& warnings() const { return warnings_; }
  void add(std::string message) { warnings_.push_back(std::move(message)); }

  /// The calling thread's innermost collector (nullptr if none).
  static WarningCollector* current();

 private:
  std::vector<std::string> warnings_;
  WarningCollector* outer_;
};

namespace detail {
/// Gives `message` to the calling thread's innermost WarningCollector; dropped if there is none.
void warn(std::string message);
}  // namespace detail

}  // namespace mixedloop
