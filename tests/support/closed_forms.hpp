#pragma once
// Closed-form (and independent numerical) solutions of planar mechanisms, derived here without
// the library: every angle is absolute (from the x axis of the mechanism's plane, counter-
// clockwise), lengths are the link lengths. The tests map these to the library's joint variables.

#include <Eigen/Dense>

#include <array>
#include <cmath>
#include <complex>
#include <vector>

namespace mixedloop {
namespace test {

/// Angle, rate and acceleration of one coordinate at one instant.
struct Motion1 {
  double q = 0, qd = 0, qdd = 0;
};

/// Planar four-bar: ground pivots O2 = (0, 0) and O4 = (d, 0), crank O2A = a at angle t2,
/// coupler AB = b at angle t3, rocker O4B = c at angle t4. Loop (complex numbers):
///   a e^{i t2} + b e^{i t3} - c e^{i t4} - d = 0.
struct FourBarDims {
  double a = 1.0, b = 3.5, c = 3.0, d = 4.0;
};

struct FourBarSolution {
  bool assembles = false;
  Motion1 t3, t4;
};

/// Freudenstein's closed form. Moving the crank term to the right and taking |.|^2 of
///   b e^{i t3} = d + c e^{i t4} - a e^{i t2}
/// gives b^2 = a^2 + c^2 + d^2 + 2 c d cos t4 - 2 a d cos t2 - 2 a c cos(t4 - t2), i.e.
///   A cos t4 + B sin t4 = C,  A = 2 c (d - a cos t2), B = -2 a c sin t2,
///                             C = b^2 - a^2 - c^2 - d^2 + 2 a d cos t2,
/// so t4 = atan2(B, A) + branch * acos(C / sqrt(A^2 + B^2)) (branch = +1 or -1, the two
/// assemblies), and t3 = arg(d + c e^{i t4} - a e^{i t2}).
///
/// Rates, by differentiating the loop equation once (w = dt/dt):
///   i a w2 e^{i t2} + i b w3 e^{i t3} - i c w4 e^{i t4} = 0.
/// Multiplying by e^{-i t4} and taking the imaginary part (the t4 term drops out):
///   w3 = -a w2 sin(t2 - t4) / (b sin(t3 - t4)),
/// and by e^{-i t3}:  w4 = a w2 sin(t2 - t3) / (c sin(t4 - t3)).
/// Accelerations, by differentiating twice (al = dw/dt):
///   a (i al2 - w2^2) e^{i t2} + b (i al3 - w3^2) e^{i t3} - c (i al4 - w4^2) e^{i t4} = 0.
/// Multiplying by e^{-i t4} and taking the real part (the al4 term is imaginary there):
///   -a al2 sin(t2-t4) - a w2^2 cos(t2-t4) - b al3 sin(t3-t4) - b w3^2 cos(t3-t4) + c w4^2 = 0,
/// and by e^{-i t3}, real part:
///   -a al2 sin(t2-t3) - a w2^2 cos(t2-t3) - b w3^2 + c al4 sin(t4-t3) + c w4^2 cos(t4-t3) = 0.
inline FourBarSolution fourBarClosedForm(const FourBarDims& m, Motion1 crank, int branch)
{
  FourBarSolution s;
  const double t2 = crank.q, w2 = crank.qd, al2 = crank.qdd;
  const double A = 2 * m.c * (m.d - m.a * std::cos(t2));
  const double B = -2 * m.a * m.c * std::sin(t2);
  const double C = m.b * m.b - m.a * m.a - m.c * m.c - m.d * m.d + 2 * m.a * m.d * std::cos(t2);
  const double u = C / std::sqrt(A * A + B * B);
  if (!(std::abs(u) <= 1)) return s;
  s.assembles = true;
  const double t4 = std::atan2(B, A) + branch * std::acos(u);
  const double t3 = std::atan2(m.c * std::sin(t4) - m.a * std::sin(t2),
                               m.d + m.c * std::cos(t4) - m.a * std::cos(t2));
  const double w3 = -m.a * w2 * std::sin(t2 - t4) / (m.b * std::sin(t3 - t4));
  const double w4 = m.a * w2 * std::sin(t2 - t3) / (m.c * std::sin(t4 - t3));
  const double al3 = (-m.a * al2 * std::sin(t2 - t4) - m.a * w2 * w2 * std::cos(t2 - t4) -
                      m.b * w3 * w3 * std::cos(t3 - t4) + m.c * w4 * w4) /
                     (m.b * std::sin(t3 - t4));
  const double al4 = (m.a * al2 * std::sin(t2 - t3) + m.a * w2 * w2 * std::cos(t2 - t3) +
                      m.b * w3 * w3 - m.c * w4 * w4 * std::cos(t4 - t3)) /
                     (m.c * std::sin(t4 - t3));
  s.t3 = {t3, w3, al3};
  s.t4 = {t4, w4, al4};
  return s;
}

/// Offset slider-crank: crank O A = r at angle th from O = (0, 0), connecting rod A B = l at
/// angle ph, slider B = (x, e) on the line y = e. Loop:
///   r e^{i th} + l e^{i ph} - x - i e = 0.
struct SliderCrankDims {
  double r = 1.0, l = 3.0, e = 0.5;
};

struct SliderCrankSolution {
  bool assembles = false;
  Motion1 th, ph, x;
};

/// Crank driven (th given), slider to the right (cos ph > 0). Imaginary part of the loop:
///   r sin th + l sin ph = e  =>  ph = asin((e - r sin th) / l),  x = r cos th + l cos ph.
/// Once differentiated: imaginary part r w cos th + l ph' cos ph = 0, real part
///   x' = -r w sin th - l ph' sin ph. Twice:
///   r (al cos th - w^2 sin th) + l (ph'' cos ph - ph'^2 sin ph) = 0,
///   x'' = -r (al sin th + w^2 cos th) - l (ph'' sin ph + ph'^2 cos ph).
inline SliderCrankSolution sliderCrankFromCrank(const SliderCrankDims& m, Motion1 crank)
{
  SliderCrankSolution s;
  const double th = crank.q, w = crank.qd, al = crank.qdd;
  const double sp = (m.e - m.r * std::sin(th)) / m.l;
  if (!(std::abs(sp) < 1)) return s;
  s.assembles = true;
  const double ph = std::asin(sp), cp = std::cos(ph);
  const double x = m.r * std::cos(th) + m.l * cp;
  const double phd = -m.r * w * std::cos(th) / (m.l * cp);
  const double xd = -m.r * w * std::sin(th) - m.l * phd * sp;
  const double phdd =
      (-m.r * al * std::cos(th) + m.r * w * w * std::sin(th) + m.l * phd * phd * sp) / (m.l * cp);
  const double xdd = -m.r * (al * std::sin(th) + w * w * std::cos(th)) -
                     m.l * (phdd * sp + phd * phd * cp);
  s.th = crank;
  s.ph = {ph, phd, phdd};
  s.x = {x, xd, xdd};
  return s;
}

/// Slider driven (x given), crank unknown. From l e^{i ph} = x + i e - r e^{i th}, |.|^2:
///   x cos th + e sin th = (x^2 + e^2 + r^2 - l^2) / (2 r) = K
///   => th = atan2(e, x) + branch * acos(K / sqrt(x^2 + e^2)),  ph = arg(x - r cos th + i (e - r sin th)).
/// Once differentiated: i r w e^{i th} + i l ph' e^{i ph} = x'. Times e^{-i ph}, real part:
///   w = -x' cos ph / (r sin(th - ph)); times e^{-i th}, real part: ph' = -x' cos th / (l sin(ph - th)).
/// Twice: r (i al - w^2) e^{i th} + l (i ph'' - ph'^2) e^{i ph} = x''. Times e^{-i ph}, real:
///   -r al sin(th-ph) - r w^2 cos(th-ph) - l ph'^2 = x'' cos ph; times e^{-i th}, real:
///   -r w^2 - l ph'' sin(ph-th) - l ph'^2 cos(ph-th) = x'' cos th.
inline SliderCrankSolution sliderCrankFromSlider(const SliderCrankDims& m, Motion1 slider,
                                                 int branch)
{
  SliderCrankSolution s;
  const double x = slider.q, xd = slider.qd, xdd = slider.qdd;
  const double K = (x * x + m.e * m.e + m.r * m.r - m.l * m.l) / (2 * m.r);
  const double u = K / std::hypot(x, m.e);
  if (!(std::abs(u) <= 1)) return s;
  s.assembles = true;
  const double th = std::atan2(m.e, x) + branch * std::acos(u);
  const double ph = std::atan2(m.e - m.r * std::sin(th), x - m.r * std::cos(th));
  const double w = -xd * std::cos(ph) / (m.r * std::sin(th - ph));
  const double phd = -xd * std::cos(th) / (m.l * std::sin(ph - th));
  const double al =
      -(xdd * std::cos(ph) + m.r * w * w * std::cos(th - ph) + m.l * phd * phd) /
      (m.r * std::sin(th - ph));
  const double phdd =
      -(xdd * std::cos(th) + m.r * w * w + m.l * phd * phd * std::cos(ph - th)) /
      (m.l * std::sin(ph - th));
  s.th = {th, w, al};
  s.ph = {ph, phd, phdd};
  s.x = slider;
  return s;
}

/// Planar vector loops sum_k sign_k * L_k e^{i (t_{angle_k} + offset_k)} + const = 0, solved by
/// Newton on the real and imaginary parts, independently of the library. Angles are absolute;
/// the first `n_driven` entries of the angle vector are driven, the rest unknown.
struct PlanarVectorLoops {
  struct Term {
    double length;
    int angle;  ///< index into the angle vector
    double offset;
    double sign;
  };
  struct Loop {
    std::vector<Term> terms;
    std::complex<double> constant;
  };
  std::vector<Loop> loops;
  int n_driven = 1;
  int n_angles = 0;

  int unknowns() const { return n_angles - n_driven; }

  Eigen::VectorXd residual(const Eigen::VectorXd& t) const
  {
    Eigen::VectorXd r(2 * loops.size());
    for (std::size_t l = 0; l < loops.size(); ++l) {
      std::complex<double> z = loops[l].constant;
      for (const Term& k : loops[l].terms)
        z += k.sign * k.length * std::polar(1.0, t[k.angle] + k.offset);
      r[2 * l] = z.real();
      r[2 * l + 1] = z.imag();
    }
    return r;
  }

  /// d residual / d angles (all angles), analytic.
  Eigen::MatrixXd jacobian(const Eigen::VectorXd& t) const
  {
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(2 * loops.size(), n_angles);
    for (std::size_t l = 0; l < loops.size(); ++l)
      for (const Term& k : loops[l].terms) {
        const std::complex<double> dz =
            std::complex<double>(0, 1) * k.sign * k.length * std::polar(1.0, t[k.angle] + k.offset);
        j(2 * l, k.angle) += dz.real();
        j(2 * l + 1, k.angle) += dz.imag();
      }
    return j;
  }

  /// Velocity-product term: sum_k -sign_k L_k w_k^2 e^{i (t_k + offset_k)}.
  Eigen::VectorXd quadratic(const Eigen::VectorXd& t, const Eigen::VectorXd& w) const
  {
    Eigen::VectorXd r(2 * loops.size());
    for (std::size_t l = 0; l < loops.size(); ++l) {
      std::complex<double> z = 0;
      for (const Term& k : loops[l].terms)
        z -= k.sign * k.length * w[k.angle] * w[k.angle] * std::polar(1.0, t[k.angle] + k.offset);
      r[2 * l] = z.real();
      r[2 * l + 1] = z.imag();
    }
    return r;
  }

  /// Newton from t (driven entries fixed) to a residual below 1e-14; false if, after 50
  /// iterations, it is not even below 1e-13.
  bool solvePosition(Eigen::VectorXd& t) const
  {
    const int nu = unknowns();
    for (int it = 0; it < 50; ++it) {
      const Eigen::VectorXd r = residual(t);
      if (r.norm() < 1e-14) return true;
      const Eigen::MatrixXd ju = jacobian(t).rightCols(nu);
      t.tail(nu) -= ju.colPivHouseholderQr().solve(r);
    }
    return residual(t).norm() < 1e-13;
  }

  /// Rates of the unknowns from those of the driven angles: J_u w_u = -J_d w_d.
  void solveVelocity(const Eigen::VectorXd& t, Eigen::VectorXd& w) const
  {
    const int nu = unknowns();
    const Eigen::MatrixXd j = jacobian(t);
    w.tail(nu) = j.rightCols(nu).colPivHouseholderQr().solve(-j.leftCols(n_driven) * w.head(n_driven));
  }

  /// Accelerations: J_u al_u = -J_d al_d - quadratic(t, w).
  void solveAcceleration(const Eigen::VectorXd& t, const Eigen::VectorXd& w, Eigen::VectorXd& al) const
  {
    const int nu = unknowns();
    const Eigen::MatrixXd j = jacobian(t);
    al.tail(nu) = j.rightCols(nu).colPivHouseholderQr().solve(
        -j.leftCols(n_driven) * al.head(n_driven) - quadratic(t, w));
  }
};

}  // namespace test
}  // namespace mixedloop
