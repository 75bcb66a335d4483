#pragma once
// Shared helpers of the core tests: Catch2 (2.13 or 3) with its template test cases, angle
// wrapping, and the accuracy that a scalar type can promise.

#include "catch.hpp"
#if __has_include(<catch2/catch_template_test_macros.hpp>)
#include <catch2/catch_template_test_macros.hpp>
#endif

#include <mixedloop/mixedloop.hpp>

#include <cmath>
#include <iomanip>
#include <sstream>
#include <limits>
#include <string>
#include <type_traits>

namespace mixedloop {
namespace test {

constexpr double kPi = 3.14159265358979323846;

/// a - b wrapped into (-pi, pi]: joint angles are not wrapped by the solver.
inline double angleDiff(double a, double b)
{
  double d = std::fmod(a - b, 2 * kPi);
  if (d > kPi) d -= 2 * kPi;
  if (d <= -kPi) d += 2 * kPi;
  return d;
}

/// Accuracy of the closed-form comparisons for scalar type S, on q, qd and qdd alike (relative to
/// max(1, |value|)).
///
/// double: 1e-10, as the project requires (the solver closes to a scaled residual of 1e-12, and
/// Newton's last step lands near machine precision; measured: below 1e-12).
/// float (eps = 1.19e-7): every parameter carries a rounding of eps / 2 and the solver stops at a
/// scaled residual of 100 eps; an error of the loop equation maps to the joint variables through
/// 1 / sigma_min of J_u (below 5 for the mechanisms here), and on to rates and accelerations
/// through products of a few more such factors. So 500 eps (6.0e-5): far above what float
/// rounding produces (measured: about 120 eps) and far below any error of the method (a wrong
/// sign or a missing term is of the order of the values themselves).
template <typename S> double closedFormTolerance()
{
  if (std::is_same<S, double>::value) return 1e-10;
  return 500.0 * double(std::numeric_limits<S>::epsilon());
}

/// A number in scientific notation, for messages (Catch prints doubles in fixed notation).
inline std::string sci(double x)
{
  std::ostringstream os;
  os << std::scientific << std::setprecision(2) << x;
  return os.str();
}

/// The largest of several errors and where it was seen; reported by `-s` through a final check.
struct MaxError {
  double value = 0;
  std::string where;
  void add(double e, const std::string& w)
  {
    if (!(e <= value)) {  // NaN counts as the largest
      value = e;
      where = w;
    }
  }
};

/// Final check of a test case: largest error below the tolerance (run the test with -s to see it).
#define MIXEDLOOP_CHECK_MAX(max_error, tolerance)                                             \
  do {                                                                                        \
    INFO("largest error " << ::mixedloop::test::sci((max_error).value) << " at "              \
                          << (max_error).where << "; tolerance "                              \
                          << ::mixedloop::test::sci(tolerance));                              \
    CHECK((max_error).value < (tolerance));                                                   \
  } while (0)

template <typename S> std::string scalarName()
{
  return std::is_same<S, double>::value ? "double" : "float";
}

}  // namespace test
}  // namespace mixedloop
