#pragma once
// Motion in time (README "Run configurations", motion.time_step and motion.trajectory): each
// driven variable follows a piecewise polynomial of time, given as polynomial segments or as the
// natural cubic spline through the samples of a CSV file; step k is the instant
// start + (k - 1) * time_step, and the driven position, rate and acceleration of the step are the
// polynomial's value and derivatives there. Values are in the file's units (angles in
// units.angle, per second and per second squared); `scale` takes them to the Model's (radians).

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace mixedloop {

/// x(t) = sum_k coefficients[i][k] (t - breaks[i])^k on [breaks[i], breaks[i + 1]].
struct PiecewisePolynomial {
  int variable = -1;                              ///< the driven variable (index into q)
  std::vector<double> breaks;                     ///< increasing, segments + 1 of them
  std::vector<std::vector<double>> coefficients;  ///< per segment, lowest degree first
  double scale = 1.0;                             ///< from the file's unit to the Model's

  double start() const { return breaks.front(); }
  double end() const { return breaks.back(); }

  /// Value, first and second derivative at t (in [start(), end()]; the last segment also takes
  /// an end within 1e-9 of a time step, as rounding of start + (k - 1) * time_step may give).
  void evaluate(double t, double& x, double& xd, double& xdd) const
  {
    std::size_t i = 0;
    while (i + 2 < breaks.size() && t >= breaks[i + 1]) ++i;  // segments are few; a scan is enough
    const double tau = t - breaks[i];
    const std::vector<double>& c = coefficients[i];
    x = xd = xdd = 0.0;
    for (std::size_t k = c.size(); k-- > 0;) {  // Horner, with the derivatives alongside
      xdd = xdd * tau + 2.0 * xd;
      xd = xd * tau + x;
      x = x * tau + c[k];
    }
  }
};

/// The natural cubic spline (second derivative zero at both ends) through (times[i], values[i]),
/// times strictly increasing, at least two samples. Throws std::invalid_argument otherwise.
inline PiecewisePolynomial naturalCubicSpline(const std::vector<double>& times, const std::vector<double>& values)
{
  const std::size_t n = times.size();
  if (n < 2 || values.size() != n) throw std::invalid_argument("naturalCubicSpline: expected at least two samples");
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (!(times[i + 1] > times[i])) throw std::invalid_argument("naturalCubicSpline: times must increase");
  // Second derivatives m[i] at the samples: the tridiagonal system of C2 continuity, m[0] = m[n-1] = 0,
  // solved by elimination (Thomas algorithm; diagonally dominant, so no pivoting).
  std::vector<double> m(n, 0.0), diag(n, 1.0), rhs(n, 0.0), upper(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const double h0 = times[i] - times[i - 1], h1 = times[i + 1] - times[i];
    const double lower = h0 / 6.0;
    diag[i] = (h0 + h1) / 3.0;
    upper[i] = h1 / 6.0;
    rhs[i] = (values[i + 1] - values[i]) / h1 - (values[i] - values[i - 1]) / h0;
    const double w = lower / diag[i - 1];
    diag[i] -= w * upper[i - 1];
    rhs[i] -= w * rhs[i - 1];
  }
  for (std::size_t i = n - 1; i-- > 1;) m[i] = (rhs[i] - upper[i] * m[i + 1]) / diag[i];
  PiecewisePolynomial p;
  p.breaks = times;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double h = times[i + 1] - times[i];
    const double slope = (values[i + 1] - values[i]) / h - h * (2.0 * m[i] + m[i + 1]) / 6.0;
    p.coefficients.push_back({values[i], slope, m[i] / 2.0, (m[i + 1] - m[i]) / (6.0 * h)});
  }
  return p;
}

/// motion.time_step and motion.trajectory of a run: one polynomial per entry of RunConfig::motion,
/// in its order. Empty (time_step 0): the motion is position + (k - 1) increment with constant
/// rates, and the tables have no time column.
struct Trajectory {
  double start_time = 0.0;  ///< the instant of step 1
  double time_step = 0.0;   ///< seconds between steps
  std::vector<PiecewisePolynomial> driven;

  bool active() const { return time_step > 0.0; }
  double timeOf(int step) const { return start_time + double(step - 1) * time_step; }
};

}  // namespace mixedloop
