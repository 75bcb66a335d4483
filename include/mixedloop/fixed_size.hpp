#pragma once
// Compile-time sizes for the small dense kernels of the step loop. A loop group's unknowns are a
// handful (three for a planar loop, up to six for a spatial one); at a size the compiler knows,
// Eigen's fixed-size matrices unroll the loops and stay on the stack, several times cheaper than
// the same arithmetic at a run-time size. withFixedSize calls a kernel at the size it is given
// (1 to kMaxFixedSize) and at Eigen::Dynamic beyond, so that one kernel serves both.

#include <Eigen/Core>

#include <type_traits>
#include <utility>

namespace mixedloop {
namespace detail {

/// Largest size at which withFixedSize instantiates a fixed-size kernel: a spatial loop's unknowns.
constexpr int kMaxFixedSize = 6;

/// f(std::integral_constant<int, N>{}) with N = n for 1 <= n <= kMaxFixedSize, otherwise with
/// N = Eigen::Dynamic. Every branch must return the same type.
template <typename F> decltype(auto) withFixedSize(Eigen::Index n, F&& f)
{
  switch (n) {
    case 1: return std::forward<F>(f)(std::integral_constant<int, 1>{});
    case 2: return std::forward<F>(f)(std::integral_constant<int, 2>{});
    case 3: return std::forward<F>(f)(std::integral_constant<int, 3>{});
    case 4: return std::forward<F>(f)(std::integral_constant<int, 4>{});
    case 5: return std::forward<F>(f)(std::integral_constant<int, 5>{});
    case 6: return std::forward<F>(f)(std::integral_constant<int, 6>{});
    default: return std::forward<F>(f)(std::integral_constant<int, Eigen::Dynamic>{});
  }
}

}  // namespace detail
}  // namespace mixedloop
