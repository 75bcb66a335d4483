#pragma once
// Exceptions thrown at the boundary (model building, file loading) and by the argument checks of
// the public functions (always on, in every build type). Numerical trouble during a run (no
// convergence, dead point) is a status, never an exception.

#include <stdexcept>
#include <string>

namespace mixedloop {

/// What a ModelError is about, so that a loader can name the element in its own terms (a JSON key
/// path, a URDF element).
/// `Driven`: an entry of the list of driven joints given to makeActuation (its index in that list).
enum class Entity { Model, Link, Joint, Point, Load, Loop, Driven };

/// An invalid robot description or task: duplicate or unknown names, a broken tree, a bad value,
/// a joint that a task leaves neither driven, fixed nor in a loop. `index` is the position of the element in the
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

#if defined(__GNUC__) || defined(__clang__)
#define MIXEDLOOP_COLD __attribute__((cold, noinline))
#else
#define MIXEDLOOP_COLD
#endif

[[noreturn]] MIXEDLOOP_COLD inline void throwModelError(Entity e, int index, const std::string& what)
{
  throw ModelError(e, index, what);
}

/// The argument checks of the public functions throw std::invalid_argument "function: what". The
/// messages are built in these cold, non-inlined functions, so that a check on the hot path is a
/// comparison and a call that is never taken.
[[noreturn]] MIXEDLOOP_COLD inline void throwInvalidArgument(const char* function, const char* what)
{
  throw std::invalid_argument(std::string(function) + ": " + what);
}

[[noreturn]] MIXEDLOOP_COLD inline void throwSizeError(const char* function, const char* argument,
                                                       long long got, long long expected)
{
  throw std::invalid_argument(std::string(function) + ": " + argument + " has size " + std::to_string(got) +
                              ", expected " + std::to_string(expected));
}

[[noreturn]] MIXEDLOOP_COLD inline void throwShapeError(const char* function, const char* argument,
                                                        long long rows, long long cols, long long er,
                                                        long long ec)
{
  throw std::invalid_argument(std::string(function) + ": " + argument + " is " + std::to_string(rows) +
                              " x " + std::to_string(cols) + ", expected " + std::to_string(er) + " x " +
                              std::to_string(ec));
}

[[noreturn]] MIXEDLOOP_COLD inline void throwIndexError(const char* function, const char* argument,
                                                        long long index, long long count)
{
  throw std::invalid_argument(std::string(function) + ": " + argument + " " + std::to_string(index) +
                              " is out of range [0, " + std::to_string(count) + ")");
}

/// Throws unless `got == expected`: "function: argument has size G, expected E".
inline void checkSize(const char* function, const char* argument, long long got, long long expected)
{
  if (got != expected) throwSizeError(function, argument, got, expected);
}

/// Throws unless `rows x cols` is `er x ec`.
inline void checkShape(const char* function, const char* argument, long long rows, long long cols,
                       long long er, long long ec)
{
  if (rows != er || cols != ec) throwShapeError(function, argument, rows, cols, er, ec);
}

/// Throws unless 0 <= index < count.
inline void checkIndex(const char* function, const char* argument, long long index, long long count)
{
  if (index < 0 || index >= count) throwIndexError(function, argument, index, count);
}

}  // namespace detail

}  // namespace mixedloop
