// The Jacobians of jacobians.hpp against central finite differences (validation: the differences
// come from closing the loops, or placing the tree, at perturbed configurations, never from a
// Jacobian): the loop Jacobian, S (every variable's rate from the driven rates), and the point
// and frame Jacobians, over the tree variables and over the driven ones, in the base and link
// frames. Cases: support/fd_cases.hpp (four-bars, slider-cranks, the spatial RCCC loop, the Watt
// II six-bar whose two loops are solved together, and the thesis robot).
//
// Error model (support/finite_difference.hpp): |D(h) - f'| <= M3 h^2 / 6 + delta / h, with M3 =
// 100 bounding the third derivative of these quantities in any variable (lengths of order one to
// four; the loop FD tests measure about 5), delta = 1e-13 the accuracy of a position (closed to
// 1e-14 on the scaled residual over sigma_min >= 0.1; placements without closure are exact to
// rounding), h = 1e-4: 1.7e-7. A wrong column, sign or frame is of the order of the values.

#include "catch.hpp"
#include "support/compare.hpp"
#include "support/fd_cases.hpp"

#include <string>
#include <vector>

using namespace mixedloop;
using namespace mixedloop::test;

namespace {

constexpr double kH = 1e-4;
const double kTol = centralDifferenceBound(kH, 100, 1e-13);

/// A configuration closed from `start` with driven variable `var` moved by `delta` (a new Data:
/// a cold start from `start`).
struct Closed {
  VectorX q;
  Data data;
};

Closed closeWith(const FdCase& c, const VectorX& start, int var, double delta)
{
  Closed out{start, Data(c.model, c.task)};
  if (var >= 0) out.q[var] += delta;
  const auto r = solveLoopClosure(c.model, c.task, out.data, out.q, fdSettings());
  REQUIRE(r.status == SolveStatus::Ok);
  return out;
}

/// (translation, rotation vector) of every loop transform E = 0_T_k^-1 0_T_p pre Motion(q) post,
/// from the placements alone.
VectorX loopResiduals(const Model& m, const Data& data, const VectorX& q)
{
  VectorX r(6 * m.nloops());
  for (int l = 0; l < m.nloops(); ++l) {
    const auto& loop = m.loops[static_cast<std::size_t>(l)];
    const auto& cut = m.joints[static_cast<std::size_t>(loop.cut_joint)];
    const Transform e = data.oMi[static_cast<std::size_t>(loop.child_link)].inverse() *
                        data.oMi[static_cast<std::size_t>(loop.parent_link)] * cut.pre *
                        jointMotion(cut, q) * cut.post;
    r.segment<3>(6 * l) = e.translation();
    r.segment<3>(6 * l + 3) = spatial::logSO3<double>(e.linear());
  }
  return r;
}

/// The frame of a link at a configuration: origin and orientation.
struct Frame {
  Vector3 origin;
  Matrix3 rotation;
};

/// Finite-difference rate of a frame: origin velocity, angular velocity (base axes).
Vector6 frameRate(const Frame& m, const Frame& z, const Frame& p, double h)
{
  Vector6 out;
  out.head<3>() = (p.origin - m.origin) / (2 * h);
  out.tail<3>() = angularVelocityDifference<double>(m.rotation, z.rotation, p.rotation, h);
  return out;
}

/// The larger error of a column of the base-frame and of the link-frame Jacobian against the
/// finite-difference rate fd (base axes) of a link whose base-to-link rotation is r0t.
double frameColumnError(const Vector6& fd, const Matrix3& r0t, const Eigen::MatrixXd& base,
                        const Eigen::MatrixXd& link, int column)
{
  Vector6 fd_link;
  fd_link << r0t * fd.head<3>(), r0t * fd.tail<3>();
  return std::max(maxAbs(fd - base.col(column)), maxAbs(fd_link - link.col(column)));
}

Frame frameOf(const Data& d, int link)
{
  const Transform& t = d.oMi[static_cast<std::size_t>(link)];
  return {t.translation(), t.linear()};
}

/// The configuration the checks start from, closed.
VectorX closedStart(const FdCase& c)
{
  Closed s = closeWith(c, c.start, -1, 0);
  return s.q;
}

}  // namespace

TEST_CASE("the loop Jacobian is the derivative of the loop residuals", "[jacobians][finite-differences]")
{
  MaxError worst;
  for (const FdCase& c : fdCases()) {
    const VectorX q0 = closedStart(c);
    Data data(c.model);  // the tree only: placements at any q
    updatePlacements(c.model, data, q0);
    Eigen::MatrixXd J(6 * c.model.nloops(), c.model.nv());
    computeLoopJacobian(c.model, data, J);
    for (int j = 0; j < c.model.nv(); ++j) {
      VectorX qp = q0, qm = q0;
      qp[j] += kH;
      qm[j] -= kH;
      updatePlacements(c.model, data, qp);
      const VectorX rp = loopResiduals(c.model, data, qp);
      updatePlacements(c.model, data, qm);
      const VectorX rm = loopResiduals(c.model, data, qm);
      const double e = maxAbs((rp - rm) / (2 * kH) - J.col(j));
      INFO(c.name << ": variable " << j << ": error " << sci(e));
      CHECK(e < kTol);
      worst.add(e, c.name + ", column " + std::to_string(j));
    }
  }
  MIXEDLOOP_CHECK_MAX(worst, kTol);
}

TEST_CASE("S gives every variable's rate from the driven rates: finite differences of closed configurations",
          "[jacobians][finite-differences]")
{
  MaxError worst;
  for (const FdCase& c : fdCases()) {
    const VectorX q0 = closedStart(c);
    Closed z = closeWith(c, q0, -1, 0);
    Eigen::MatrixXd S(c.model.nv(), c.task.nd());
    computeDrivenJacobian(c.model, c.task, z.data, S);
    // Consistency: S lies in the null space of the loop Jacobian, and is the identity on the
    // driven rows.
    Eigen::MatrixXd J(6 * c.model.nloops(), c.model.nv());
    computeLoopJacobian(c.model, z.data, J);
    CHECK((J * S).cwiseAbs().maxCoeff() < 1e-12);
    for (int i = 0; i < c.task.nd(); ++i) {
      const int var = c.task.driven_variables[static_cast<std::size_t>(i)];
      const Closed p = closeWith(c, q0, var, kH), m = closeWith(c, q0, var, -kH);
      const double e = maxAbs((p.q - m.q) / (2 * kH) - S.col(i));
      INFO(c.name << ": driven variable " << var << ": error " << sci(e));
      CHECK(e < kTol);
      worst.add(e, c.name + ", driven variable " + std::to_string(var));
    }
    // The rates of a velocity solve are S qd_d.
    VectorX qd = VectorX::Zero(c.model.nv());
    for (int v : c.task.driven_variables) qd[v] = c.qd0[v];
    solveLoopVelocity(c.model, c.task, z.data, qd);
    VectorX qd_d(c.task.nd());
    for (int i = 0; i < c.task.nd(); ++i) qd_d[i] = qd[c.task.driven_variables[static_cast<std::size_t>(i)]];
    CHECK(maxAbs(S * qd_d - qd) < 1e-12);
  }
  MIXEDLOOP_CHECK_MAX(worst, kTol);
}

TEST_CASE("tree point and frame Jacobians: finite differences of the placements", "[jacobians][finite-differences]")
{
  MaxError worst;
  for (const FdCase& c : fdCases()) {
    const VectorX q0 = closedStart(c);
    Data d0(c.model), dp(c.model), dm(c.model);
    updatePlacements(c.model, d0, q0);
    Eigen::MatrixXd Jp(3, c.model.nv()), Jf(6, c.model.nv()), Jl(6, c.model.nv());
    for (const auto& pt : c.points) {
      computeTreePointJacobian(c.model, d0, pt.link, pt.position, Jp);
      for (int j = 0; j < c.model.nv(); ++j) {
        VectorX qp = q0, qm = q0;
        qp[j] += kH;
        qm[j] -= kH;
        updatePlacements(c.model, dp, qp);
        updatePlacements(c.model, dm, qm);
        const Vector3 fd = (dp.oMi[static_cast<std::size_t>(pt.link)] * pt.position -
                            dm.oMi[static_cast<std::size_t>(pt.link)] * pt.position) / (2 * kH);
        const double e = maxAbs(fd - Jp.col(j));
        INFO(c.name << ": point " << pt.name << ", variable " << j << ": error " << sci(e));
        CHECK(e < kTol);
        worst.add(e, c.name + ", point " + pt.name);
      }
    }
    for (int l = 1; l < c.model.nlinks(); ++l) {
      computeTreeFrameJacobian(c.model, d0, l, Jf, ReferenceFrame::Base);
      computeTreeFrameJacobian(c.model, d0, l, Jl, ReferenceFrame::Link);
      const Matrix3 r0t = d0.oMi[static_cast<std::size_t>(l)].linear().transpose();
      for (int j = 0; j < c.model.nv(); ++j) {
        VectorX qp = q0, qm = q0;
        qp[j] += kH;
        qm[j] -= kH;
        updatePlacements(c.model, dp, qp);
        updatePlacements(c.model, dm, qm);
        const Vector6 fd = frameRate(frameOf(dm, l), frameOf(d0, l), frameOf(dp, l), kH);
        const double e = frameColumnError(fd, r0t, Jf, Jl, j);
        INFO(c.name << ": link " << c.model.links[static_cast<std::size_t>(l)].name << ", variable " << j
                    << ": error " << sci(e));
        CHECK(e < kTol);
        worst.add(e, c.name + ", link " + c.model.links[static_cast<std::size_t>(l)].name);
      }
    }
  }
  MIXEDLOOP_CHECK_MAX(worst, kTol);
}

TEST_CASE("point and frame Jacobians with respect to the driven variables: finite differences of closed "
          "configurations",
          "[jacobians][finite-differences]")
{
  MaxError worst;
  for (const FdCase& c : fdCases()) {
    const VectorX q0 = closedStart(c);
    Closed z = closeWith(c, q0, -1, 0);
    std::vector<Closed> plus, minus;
    for (int v : c.task.driven_variables) {
      plus.push_back(closeWith(c, q0, v, kH));
      minus.push_back(closeWith(c, q0, v, -kH));
    }
    Eigen::MatrixXd Jp(3, c.task.nd()), Jf(6, c.task.nd()), Jl(6, c.task.nd());
    for (const auto& pt : c.points) {
      computePointJacobian(c.model, c.task, z.data, pt.link, pt.position, Jp);
      for (int i = 0; i < c.task.nd(); ++i) {
        const auto k = static_cast<std::size_t>(i);
        const auto l = static_cast<std::size_t>(pt.link);
        const Vector3 fd = (plus[k].data.oMi[l] * pt.position - minus[k].data.oMi[l] * pt.position) / (2 * kH);
        const double e = maxAbs(fd - Jp.col(i));
        INFO(c.name << ": point " << pt.name << ", driven " << i << ": error " << sci(e));
        CHECK(e < kTol);
        worst.add(e, c.name + ", point " + pt.name);
      }
    }
    for (int l = 1; l < c.model.nlinks(); ++l) {
      computeFrameJacobian(c.model, c.task, z.data, l, Jf, ReferenceFrame::Base);
      computeFrameJacobian(c.model, c.task, z.data, l, Jl, ReferenceFrame::Link);
      const Matrix3 r0t = z.data.oMi[static_cast<std::size_t>(l)].linear().transpose();
      for (int i = 0; i < c.task.nd(); ++i) {
        const auto k = static_cast<std::size_t>(i);
        const Vector6 fd = frameRate(frameOf(minus[k].data, l), frameOf(z.data, l), frameOf(plus[k].data, l), kH);
        const double e = frameColumnError(fd, r0t, Jf, Jl, i);
        INFO(c.name << ": link " << c.model.links[static_cast<std::size_t>(l)].name << ", driven " << i
                    << ": error " << sci(e));
        CHECK(e < kTol);
        worst.add(e, c.name + ", link " + c.model.links[static_cast<std::size_t>(l)].name);
      }
    }
  }
  MIXEDLOOP_CHECK_MAX(worst, kTol);
}
