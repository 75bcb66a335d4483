// The readers' warning channel (<mixedloop/warnings.hpp>): one stack of collectors per thread.

#include <mixedloop/warnings.hpp>

#include <utility>

namespace mixedloop {
namespace {
thread_local WarningCollector* t_innermost = nullptr;
}  // namespace

WarningCollector::WarningCollector() : outer_(t_innermost) { t_innermost = this; }

WarningCollector::~WarningCollector() { t_innermost = outer_; }

WarningCollector* WarningCollector::current() { return t_innermost; }

namespace detail {
void warn(std::string message)
{
  if (WarningCollector* c = WarningCollector::current()) c->add(std::move(message));
}
}  // namespace detail

}  // namespace mixedloop
