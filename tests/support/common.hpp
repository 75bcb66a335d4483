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
/// max(1, |value|)), at an instant where the solver's scaled J_u has smallest singular value
/// `sigma_min` (absolute, not relative to sigma_max).
///
/// double: 1e-10, as the project requires (the solver closes to a scaled residual of 1e-12, and
/// Newton's last step lands near machine precision; measured: below 1e-12).
/// float (eps = 1.19e-7): the solver stops once the scaled residual is below its tolerance
/// tau = 100 eps (SolverSettingsTpl<float>), which may happen just below tau; that residual,
/// plus the rounding of the parameters (eps / 2 each, some 10 eps on the residual), maps to the
/// unknowns through 1 / sigma_min, and on to rates and accelerations (solved on the same J_u at
/// rates of order one) with a factor of the same order: (tau + 10 eps) * 3 / sigma_min. That is
/// 1.6e-4 at sigma_min = 0.25 and 4e-4 at 0.1 (near a dead point): float precision, where a
/// wrong sign or a missing term is of the order of the values themselves.
template <typename S> double closedFormTolerance(double sigma_min)
{
  if (std::is_same<S, double>::value) return 1e-10;
  const double eps = double(std::numeric_limits<S>::epsilon());
  const double tau = double(SolverSettingsTpl<S>{}.tolerance);
  return 3 * (tau + 10 * eps) / sigma_min;
}

/// Smallest singular value of the scaled J_u of every group, as the solver left it.
template <typename S> double smallestSingularValue(const DataTpl<S>& data)
{
  double s = std::numeric_limits<double>::infinity();
  for (const auto& g : data.groups) {
    if (g.Ju.cols() == 0) continue;
    const Eigen::MatrixXd ju = g.Ju.template cast<double>();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(ju);
    s = std::min(s, svd.singularValues()(svd.singularValues().size() - 1));
  }
  return s;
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

/// Final check of a test case whose MaxError holds error / tolerance ratios.
#define MIXEDLOOP_CHECK_MAX_RATIO(max_ratio)                                                   \
  do {                                                                                        \
    INFO("largest error / tolerance " << ::mixedloop::test::sci((max_ratio).value) << " at "  \
                                      << (max_ratio).where);                                  \
    CHECK((max_ratio).value < 1.0);                                                           \
  } while (0)

template <typename S> std::string scalarName()
{
  return std::is_same<S, double>::value ? "double" : "float";
}

}  // namespace test
}  // namespace mixedloop
