// Planar mechanisms against hand-derived Newton-Euler systems: a four-bar (two ways of cutting its
// loop) and a slider-crank, with gravity and loads. The test's own closed-form kinematics give
// every link's angle, rate and acceleration; for each moving link, sum of forces = m a_G and sum of
// moments about G = Izz alpha, with the pin forces and the crank torque as unknowns, solved as one
// linear system with Eigen. Nothing of the library's recursion is used; its crank torque and every
// joint's reaction (force, moment about the joint origin, base frame) must agree to 1e-10.

#include "catch.hpp"
#include "support/dynamics_reference.hpp"

#include <Eigen/Dense>

using namespace mixedloop;
using namespace mixedloop::test::dyn;

namespace {

using Vector2 = Eigen::Vector2d;
using Matrix9 = Eigen::Matrix<double, 9, 9>;
using Vector9 = Eigen::Matrix<double, 9, 1>;

Vector2 dir(double a) { return Vector2(std::cos(a), std::sin(a)); }
Vector2 perp(const Vector2& v) { return Vector2(-v.y(), v.x()); }  // k x v
Vector2 xy(const Vector3& v) { return Vector2(v.x(), v.y()); }
double cross2(const Vector2& a, const Vector2& b) { return a.x() * b.y() - a.y() * b.x(); }
Vector2 rot(double a, const Vector3& v) { return Vector2(std::cos(a) * v.x() - std::sin(a) * v.y(), std::sin(a) * v.x() + std::cos(a) * v.y()); }

/// Angle, rate and acceleration of a body in the plane.
struct Rot2 {
  double phi = 0, w = 0, al = 0;
};

/// Acceleration of point x of a body turning with (w, al) about a point p of acceleration ap.
Vector2 accel(const Vector2& ap, const Rot2& b, const Vector2& p, const Vector2& x)
{
  return ap + b.al * perp(x - p) - b.w * b.w * (x - p);
}

/// Adds the moment equation's coefficients of the force unknowns (fx at column c, fy at c + 1)
/// acting at x, about g: (x - g) x F = -(x - g)_y fx + (x - g)_x fy, times `sign`.
void momentOf(Matrix9& M, int row, int c, const Vector2& x, const Vector2& g, double sign)
{
  M(row, c) += -sign * (x - g).y();
  M(row, c + 1) += sign * (x - g).x();
}

/// Adds a force unknown pair (columns c, c + 1) to the two force rows starting at `row`.
void forceOf(Matrix9& M, int row, int c, double sign)
{
  M(row, c) += sign;
  M(row + 1, c + 1) += sign;
}

double maxAbs(const Vector9& x) { return x.cwiseAbs().maxCoeff(); }

// ---------------------------------------------------------------------------------------------

struct FourBarKinematics {
  Vector2 A, B, C, D;
  Rot2 crank, coupler, rocker;  // absolute angles of A->B, B->C, D->C
};

FourBarKinematics fourBarKinematics(const FourBar& fb, const Rot2& crank)
{
  FourBarKinematics k;
  k.crank = crank;
  k.A = Vector2::Zero();
  k.D = Vector2(fb.d, 0);
  const Vector2 e1 = dir(crank.phi);
  k.B = fb.r1 * e1;
  const Vector2 bd = k.D - k.B;
  const double L = bd.norm();
  const double x = (fb.r2 * fb.r2 - fb.r3 * fb.r3 + L * L) / (2 * L);
  const double h = std::sqrt(fb.r2 * fb.r2 - x * x);
  k.C = k.B + x * bd / L + fb.branch * h * perp(bd / L);
  k.coupler.phi = std::atan2((k.C - k.B).y(), (k.C - k.B).x());
  k.rocker.phi = std::atan2((k.C - k.D).y(), (k.C - k.D).x());
  const Vector2 e2 = dir(k.coupler.phi), e3 = dir(k.rocker.phi);
  // B + r2 e2 = D + r3 e3, differentiated once and twice.
  Eigen::Matrix2d M;
  M.col(0) = fb.r2 * perp(e2);
  M.col(1) = -fb.r3 * perp(e3);
  const Vector2 w = M.lu().solve(-fb.r1 * crank.w * perp(e1));
  k.coupler.w = w[0];
  k.rocker.w = w[1];
  const Vector2 rhs = -fb.r1 * (crank.al * perp(e1) - crank.w * crank.w * e1) +
                      fb.r2 * w[0] * w[0] * e2 - fb.r3 * w[1] * w[1] * e3;
  const Vector2 al = M.lu().solve(rhs);
  k.coupler.al = al[0];
  k.rocker.al = al[1];
  return k;
}

/// Unknowns: F_A (ground on crank) 0-1, F_B (crank on coupler) 2-3, F_C (coupler on rocker) 4-5,
/// F_D (ground on rocker) 6-7, T (ground on crank, the crank torque) 8.
Vector9 fourBarHandSolution(const FourBar& fb, const FourBarKinematics& k, bool cut_at_ground)
{
  const Vector2 g = xy(fb.gravity);
  const Vector2 G1 = k.A + rot(k.crank.phi, fb.g[0]);
  const Vector2 G2 = k.B + rot(k.coupler.phi, fb.g[1]);
  const Vector2 G3 = k.D + rot(k.rocker.phi, fb.g[2]);
  const Vector2 aB = accel(Vector2::Zero(), k.crank, k.A, k.B);
  const Vector2 aG1 = accel(Vector2::Zero(), k.crank, k.A, G1);
  const Vector2 aG2 = accel(aB, k.coupler, k.B, G2);
  const Vector2 aG3 = accel(Vector2::Zero(), k.rocker, k.D, G3);
  // Loads: on the coupler in the base frame at a point of its hand frame; on the rocker in the
  // library's link frame of the rocker (at D, along C -> D when the loop is cut at the ground, a
  // half turn from the hand frame; along D -> C otherwise).
  const Vector2 P = k.B + rot(k.coupler.phi, fb.load_point);
  const Vector2 F = xy(fb.load_force);
  const double lib = k.rocker.phi + (cut_at_ground ? kPi : 0.0);
  const Vector2 Pr = k.D + rot(lib, fb.rocker_load_point_lib);
  const Vector2 Fr = rot(lib, fb.rocker_load_force_lib);

  Matrix9 M = Matrix9::Zero();
  Vector9 b = Vector9::Zero();
  // Crank: F_A - F_B + m1 g = m1 aG1; (A - G1) x F_A - (B - G1) x F_B + T = I1 al1.
  forceOf(M, 0, 0, +1);
  forceOf(M, 0, 2, -1);
  b.segment<2>(0) = fb.m[0] * (aG1 - g);
  momentOf(M, 2, 0, k.A, G1, +1);
  momentOf(M, 2, 2, k.B, G1, -1);
  M(2, 8) = 1;
  b[2] = fb.izz[0] * k.crank.al;
  // Coupler: F_B - F_C + m2 g + F = m2 aG2; moments about G2 with the load's moment.
  forceOf(M, 3, 2, +1);
  forceOf(M, 3, 4, -1);
  b.segment<2>(3) = fb.m[1] * (aG2 - g) - F;
  momentOf(M, 5, 2, k.B, G2, +1);
  momentOf(M, 5, 4, k.C, G2, -1);
  b[5] = fb.izz[1] * k.coupler.al - cross2(P - G2, F) - fb.load_moment;
  // Rocker: F_C + F_D + m3 g + Fr = m3 aG3.
  forceOf(M, 6, 4, +1);
  forceOf(M, 6, 6, +1);
  b.segment<2>(6) = fb.m[2] * (aG3 - g) - Fr;
  momentOf(M, 8, 4, k.C, G3, +1);
  momentOf(M, 8, 6, k.D, G3, +1);
  b[8] = fb.izz[2] * k.rocker.al - cross2(Pr - G3, Fr) - fb.rocker_load_moment;
  const Eigen::FullPivLU<Matrix9> lu(M);
  REQUIRE(lu.isInvertible());
  return lu.solve(b);
}

Vector6 planarWrench(const Vector2& f, double mz) { return (Vector6() << f.x(), f.y(), 0, 0, 0, mz).finished(); }

// ---------------------------------------------------------------------------------------------

struct SliderCrankKinematics {
  Vector2 A, B, C, O;  // O: the prismatic joint's origin (0, e), fixed in the ground
  Rot2 crank, rod;
  double s = 0, sd = 0, sdd = 0;  // slider position, rate, acceleration along x
};

SliderCrankKinematics sliderCrankKinematics(const SliderCrank& sc, const Rot2& crank)
{
  SliderCrankKinematics k;
  k.crank = crank;
  k.A = Vector2::Zero();
  k.O = Vector2(0, sc.e);
  const double c = std::cos(crank.phi), s = std::sin(crank.phi);
  k.B = sc.r * Vector2(c, s);
  const double dy = sc.e - k.B.y();
  k.C = Vector2(k.B.x() + std::sqrt(sc.l * sc.l - dy * dy), sc.e);
  k.rod.phi = std::atan2(dy, k.C.x() - k.B.x());
  const double cp = std::cos(k.rod.phi), sp = std::sin(k.rod.phi);
  // r sin(phi) + l sin(psi) = e, differentiated once and twice.
  k.rod.w = -sc.r * c * crank.w / (sc.l * cp);
  k.rod.al = (-sc.r * (c * crank.al - s * crank.w * crank.w) + sc.l * sp * k.rod.w * k.rod.w) / (sc.l * cp);
  k.s = k.C.x();
  k.sd = -sc.r * s * crank.w - sc.l * sp * k.rod.w;
  k.sdd = -sc.r * (c * crank.w * crank.w + s * crank.al) - sc.l * (cp * k.rod.w * k.rod.w + sp * k.rod.al);
  return k;
}

/// Unknowns: F_A (ground on crank) 0-1, F_B (crank on rod) 2-3, F_C (rod on slider) 4-5, the
/// prismatic joint's normal force N (ground on slider, along y) 6 and its moment about O 7, the
/// crank torque T 8. No force along the slide: the prismatic joint is passive.
Vector9 sliderCrankHandSolution(const SliderCrank& sc, const SliderCrankKinematics& k)
{
  const Vector2 g = xy(sc.gravity);
  const Vector2 G1 = k.A + rot(k.crank.phi, sc.g[0]);
  const Vector2 G2 = k.B + rot(k.rod.phi, sc.g[1]);
  const Vector2 G3 = k.C + xy(sc.g[2]);  // the slider keeps the base's axes
  const Vector2 aB = accel(Vector2::Zero(), k.crank, k.A, k.B);
  const Vector2 aG1 = accel(Vector2::Zero(), k.crank, k.A, G1);
  const Vector2 aG2 = accel(aB, k.rod, k.B, G2);
  const Vector2 aG3(k.sdd, 0);
  const Vector2 P = k.C + xy(sc.load_point);
  const Vector2 F = xy(sc.load_force);

  Matrix9 M = Matrix9::Zero();
  Vector9 b = Vector9::Zero();
  forceOf(M, 0, 0, +1);
  forceOf(M, 0, 2, -1);
  b.segment<2>(0) = sc.m[0] * (aG1 - g);
  momentOf(M, 2, 0, k.A, G1, +1);
  momentOf(M, 2, 2, k.B, G1, -1);
  M(2, 8) = 1;
  b[2] = sc.izz[0] * k.crank.al;
  forceOf(M, 3, 2, +1);
  forceOf(M, 3, 4, -1);
  b.segment<2>(3) = sc.m[1] * (aG2 - g);
  momentOf(M, 5, 2, k.B, G2, +1);
  momentOf(M, 5, 4, k.C, G2, -1);
  b[5] = sc.izz[1] * k.rod.al;
  // Slider: F_C + (0, N) + m3 g + F = m3 aG3; (C - G3) x F_C + M_O + (O - G3) x (0, N) + ... = 0.
  forceOf(M, 6, 4, +1);
  M(7, 6) = 1;
  b.segment<2>(6) = sc.m[2] * (aG3 - g) - F;
  momentOf(M, 8, 4, k.C, G3, +1);
  M(8, 6) = (k.O - G3).x();  // (O - G3) x (0, N) = (O - G3)_x N
  M(8, 7) = 1;
  b[8] = -cross2(P - G3, F) - sc.load_moment;
  const Eigen::FullPivLU<Matrix9> lu(M);
  REQUIRE(lu.isInvertible());
  return lu.solve(b);
}

/// Largest difference between the library's reaction and the hand solution's, over the largest
/// entry of the hand solution.
double reactionError(const Data& data, int joint, const Vector6& expected, double scale)
{
  return (data.reaction[static_cast<std::size_t>(joint)] - expected).cwiseAbs().maxCoeff() / scale;
}

}  // namespace

TEST_CASE("Four-bar with gravity and loads: crank torque and all four reactions match a hand-derived Newton-Euler system")
{
  const FourBar fb;
  for (bool cut_at_ground : {true, false}) {
    Robot r = fourBarRobot(fb, cut_at_ground);
    r.build();
    const Model& m = r.model;
    const int jA = m.findJoint("A"), jB = m.findJoint("B"), jC = m.findJoint("C"), jD = m.findJoint("D");
    Data data(m, r.task);
    VectorX q = VectorX::Zero(m.nv()), qd = q, qdd = q;
    const Rot2 drive{20 * kDeg, 3.0, 2.0};  // crank angle on step 1, rate, acceleration
    const double increment = 20 * kDeg;
    {
      // Step-1 estimates: the closed form, off by a few degrees so that the loop must close.
      const FourBarKinematics k = fourBarKinematics(fb, drive);
      if (cut_at_ground) {
        q[r.var("B")] = k.coupler.phi - k.crank.phi + 0.05;
        q[r.var("C")] = k.rocker.phi + kPi - k.coupler.phi - 0.04;
        q[r.var("D")] = -(k.rocker.phi + kPi) + 0.03;
      } else {
        q[r.var("B")] = k.coupler.phi - k.crank.phi + 0.05;
        q[r.var("D")] = k.rocker.phi - 0.04;
        q[r.var("C")] = k.rocker.phi - k.coupler.phi + 0.03;
      }
    }
    const std::vector<DrivenMotion> motion{{r.var("A"), drive.phi, increment, drive.w, drive.al}};
    double worst = 0;
    for (int step = 1; step <= 18; ++step) {
      setDrivenState(motion, step, q, qd, qdd);
      REQUIRE(analyzeKinematics(m, r.task, data, q, qd, qdd));
      computeDynamics(m, r.task, data, r.loads);
      const FourBarKinematics k = fourBarKinematics(fb, Rot2{q[r.var("A")], drive.w, drive.al});
      // The closed form and the library describe the same motion.
      REQUIRE(std::abs(data.v[static_cast<std::size_t>(m.findLink("rocker"))][5] - k.rocker.w) < 1e-10);
      REQUIRE(std::abs(data.a[static_cast<std::size_t>(m.findLink("coupler"))][5] - k.coupler.al) < 1e-9);
      const Vector9 x = fourBarHandSolution(fb, k, cut_at_ground);
      const double scale = maxAbs(x);
      INFO((cut_at_ground ? "cut at D (rocker -> ground)" : "cut at C (coupler -> rocker)")
           << ", step " << step << ", hand solution " << x.transpose());
      const Vector2 FA = x.segment<2>(0), FB = x.segment<2>(2), FC = x.segment<2>(4), FD = x.segment<2>(6);
      const double T = x[8];
      const double eA = reactionError(data, jA, planarWrench(FA, T), scale);
      const double eB = reactionError(data, jB, planarWrench(FB, 0), scale);
      const double eC = reactionError(data, jC, planarWrench(FC, 0), scale);
      // D's reaction is the wrench of its parent on its child: the rocker on the ground when the
      // loop is cut there.
      const double eD = reactionError(data, jD, cut_at_ground ? planarWrench(-FD, 0) : planarWrench(FD, 0), scale);
      const double eT = std::abs(data.effort[r.var("A")] - T) / scale;
      CHECK(eA < 1e-10);
      CHECK(eB < 1e-10);
      CHECK(eC < 1e-10);
      CHECK(eD < 1e-10);
      CHECK(eT < 1e-10);
      for (const char* passive : {"B", "C", "D"}) CHECK(std::abs(data.effort[r.var(passive)]) < 1e-12 * scale);
      worst = std::max({worst, eA, eB, eC, eD, eT});
    }
    WARN("four-bar (" << (cut_at_ground ? "cut at D" : "cut at C") << "): worst relative difference " << worst);
  }
}

TEST_CASE("Slider-crank with gravity and a load: crank torque and every reaction match a hand-derived Newton-Euler system; the prismatic joint carries a normal force and a moment, no force along the slide")
{
  const SliderCrank sc;
  Robot r = sliderCrankRobot(sc);
  r.build();
  const Model& m = r.model;
  const int jA = m.findJoint("A"), jB = m.findJoint("B"), jC = m.findJoint("C"), jP = m.findJoint("P");
  Data data(m, r.task);
  VectorX q = VectorX::Zero(m.nv()), qd = q, qdd = q;
  const Rot2 drive{30 * kDeg, 3.0, -2.0};
  {
    const SliderCrankKinematics k = sliderCrankKinematics(sc, drive);
    q[r.var("B")] = k.rod.phi - k.crank.phi + 0.05;
    q[r.var("P", true)] = k.s - 0.1;
    q[r.var("C")] = -k.rod.phi + 0.04;
  }
  const std::vector<DrivenMotion> motion{{r.var("A"), drive.phi, 25 * kDeg, drive.w, drive.al}};
  double worst = 0;
  for (int step = 1; step <= 15; ++step) {
    setDrivenState(motion, step, q, qd, qdd);
    REQUIRE(analyzeKinematics(m, r.task, data, q, qd, qdd));
    computeDynamics(m, r.task, data, r.loads);
    const SliderCrankKinematics k = sliderCrankKinematics(sc, Rot2{q[r.var("A")], drive.w, drive.al});
    REQUIRE(std::abs(q[r.var("P", true)] - k.s) < 1e-10);
    REQUIRE(std::abs(qd[r.var("P", true)] - k.sd) < 1e-10);
    REQUIRE(std::abs(qdd[r.var("P", true)] - k.sdd) < 1e-9);
    const Vector9 x = sliderCrankHandSolution(sc, k);
    const double scale = maxAbs(x);
    INFO("step " << step << ", hand solution " << x.transpose());
    const double eA = reactionError(data, jA, planarWrench(x.segment<2>(0), x[8]), scale);
    const double eB = reactionError(data, jB, planarWrench(x.segment<2>(2), 0), scale);
    const double eC = reactionError(data, jC, planarWrench(x.segment<2>(4), 0), scale);
    const double eP = reactionError(data, jP, planarWrench(Vector2(0, x[6]), x[7]), scale);
    CHECK(eA < 1e-10);
    CHECK(eB < 1e-10);
    CHECK(eC < 1e-10);
    CHECK(eP < 1e-10);
    CHECK(std::abs(data.effort[r.var("A")] - x[8]) / scale < 1e-10);
    // The prismatic joint: zero force along the slide (its effort), a normal force and a moment.
    CHECK(std::abs(data.reaction[static_cast<std::size_t>(jP)][0]) < 1e-12 * scale);
    CHECK(std::abs(data.effort[r.var("P", true)]) < 1e-12 * scale);
    CHECK(std::abs(data.reaction[static_cast<std::size_t>(jP)][1]) > 1e-3 * scale);
    CHECK(std::abs(data.reaction[static_cast<std::size_t>(jP)][5]) > 1e-3 * scale);
    for (const char* passive : {"B", "C"}) CHECK(std::abs(data.effort[r.var(passive)]) < 1e-12 * scale);
    worst = std::max({worst, eA, eB, eC, eP});
  }
  WARN("slider-crank: worst relative difference " << worst);
}
