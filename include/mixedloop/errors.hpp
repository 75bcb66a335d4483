#pragma once
// Exceptions thrown at the boundary (model building, file loading). Numerical trouble during a run
// (no convergence, dead point) is a status, never an exception.

#include <stdexcept>
#include <string>

namespace mixedloop {

/// What a ModelError is about, so that a loader can name the element in its own terms (a JSON key
/// path, a URDF element).
enum class Entity { Model, Link, Joint, Point, Load, Loop };

/// An invalid robot description: duplicate or unknown names, a broken tree, a joint that is
/// neither driven, fixed nor in a loop, a bad value. `index` is the position of the element in the
/// order it was added to the builder (-1 where no single element is to blame).
class ModelError : public std::invalid_argument {
 public:
  ModelError(Entity entity, int index, const std::string& what)
      : std::invalid_argument(what), entity_(entity), index_(index)
  {
  }
  Entity entity() const noexcept { return entity_; }
  int index() const noexcept { return index_; }

 private:
  Entity entity_;
  int index_;
};

/// Invalid input read from a file: the message names the file and the element.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

namespace detail {
[[noreturn]] inline void throwModelError(Entity e, int index, const std::string& what)
{
  throw ModelError(e, index, what);
}
}  // namespace detail

}  // namespace mixedloop
