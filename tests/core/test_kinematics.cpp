// Tree kinematics (kinematics.hpp): placements against products written here, and the angular
// velocities and accelerations of the links and the velocities and accelerations of points
// against finite differences of the link orientations and point positions.

#include "support/common.hpp"
#include "support/fd_cases.hpp"
#include "support/finite_difference.hpp"
#include "support/mechanisms.hpp"

using namespace mixedloop;
using namespace mixedloop::test;

TEST_CASE("placements of a DH chain are the products of the thesis's A matrices", "[kinematics]")
{
  // Thesis eq. 1: A_i = Rz(theta_i) Tz(s_i) Tx(a_i) Rx(alpha_i), written out by hand; the
  // thesis robot's open chain 1-2-3-4-5-6-7-8 (joint 5 fixed) at arbitrary joint values.
  const ThesisRobot<double> r = thesisRobot<double>();
  const Model& m = r.model;
  Data data(m);
  VectorX q = VectorX::Zero(m.nv());
  for (int v = 0; v < m.nv(); ++v) q[v] = 0.3 + 0.17 * v;
  updatePlacements(m, data, q);
  const auto A = [](double theta, double a) {
    Eigen::Matrix4d t;
    t << std::cos(theta), -std::sin(theta), 0, a * std::cos(theta),  //
        std::sin(theta), std::cos(theta), 0, a * std::sin(theta),    //
        0, 0, 1, 0,                                                  //
        0, 0, 0, 1;
    return t;
  };
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  const std::vector<std::pair<const char*, double>> chain{{"1", 3},  {"2", 2},    {"3", 4}, {"4", 4},
                                                          {"5", 2.75}, {"6", 3.45}, {"7", 2}, {"8", 2.5}};
  for (const auto& [j, a] : chain) {
    const int ji = m.findJoint(j);
    const auto& jt = m.joints[static_cast<std::size_t>(ji)];
    t = t * A(jt.var_theta >= 0 ? q[jt.var_theta] : 0.0, a);
    INFO("link " << j);
    CHECK((data.oMi[static_cast<std::size_t>(jt.child)].matrix() - t).cwiseAbs().maxCoeff() < 1e-13);
  }
  // Joint 10 (4 -> 10) and the cut joint 11 (10 -> 1): oMj is 0_T_parent * pre * Motion(q).
  const auto& j11 = m.joints[static_cast<std::size_t>(m.findJoint("11"))];
  const Eigen::Matrix4d expect11 = data.oMi[static_cast<std::size_t>(j11.parent)].matrix() *
                                   A(q[j11.var_theta], 0);
  CHECK((data.oMj[static_cast<std::size_t>(m.findJoint("11"))].matrix() - expect11).cwiseAbs().maxCoeff() < 1e-13);
  // The axis twist of a revolute joint: (p x z, z) at the joint frame's origin p.
  const Vector3 p = data.oMj[static_cast<std::size_t>(m.findJoint("11"))].translation();
  Vector6 xi;
  xi << p.cross(Vector3::UnitZ()), Vector3::UnitZ();
  CHECK((data.axis[static_cast<std::size_t>(j11.var_theta)] - xi).norm() < 1e-13);
}

TEST_CASE("the short cuts for DH-shaped pre and post give the full products", "[kinematics]")
{
  // Every DH joint kind with non-zero offsets and twists, then a joint by origin/axis.
  ModelBuilder b;
  for (const char* n : {"l1", "l2", "l3", "l4", "l5"}) b.addLink(n);
  addDh(b, "r", JointType::Revolute, "ground", "l1", 0.7, 0.4, 0.2, 0.3);
  addDh(b, "c", JointType::Cylindrical, "l1", "l2", 0.5, -1.1, 2.9, -0.6);
  addDh(b, "p", JointType::Prismatic, "l2", "l3", -0.3, 0.8, -2.2, 0.15);
  addDh(b, "f", JointType::Fixed, "l3", "l4", 1.2, 2.5, 0.9, 0.4);
  addOriginAxis(b, "o", JointType::Revolute, "l4", "l5", xyzRpy<double>({0.1, 0.2, 0.3}, {0.3, -0.2, 0.1}),
                Vector3(0.2, 0.5, 0.8));
  const Model m = b.build();
  for (const char* n : {"r", "c", "p", "f"}) {
    const auto& j = m.joints[static_cast<std::size_t>(m.findJoint(n))];
    INFO("joint " << n);
    CHECK(j.shape.pre_z);
    CHECK(j.shape.post_x);
  }
  CHECK_FALSE(m.joints[static_cast<std::size_t>(m.findJoint("o"))].shape.pre_z);
  Model general = m;  // the same joints without the short cuts
  for (auto& j : general.joints) j.shape = JointShapeTpl<double>{};
  Data fast(m), full(general);
  VectorX q(m.nv());
  for (int v = 0; v < m.nv(); ++v) q[v] = 0.4 - 0.37 * v;
  updatePlacements(m, fast, q);
  updatePlacements(general, full, q);
  for (int l = 0; l < m.nlinks(); ++l)
    CHECK((fast.oMi[static_cast<std::size_t>(l)].matrix() - full.oMi[static_cast<std::size_t>(l)].matrix())
              .cwiseAbs().maxCoeff() < 1e-14);
  for (int j = 0; j < m.njoints(); ++j)
    CHECK((fast.oMj[static_cast<std::size_t>(j)].matrix() - full.oMj[static_cast<std::size_t>(j)].matrix())
              .cwiseAbs().maxCoeff() < 1e-14);
  for (int v = 0; v < m.nv(); ++v)
    CHECK((fast.axis[static_cast<std::size_t>(v)] - full.axis[static_cast<std::size_t>(v)]).norm() < 1e-14);
  // The shapes survive a cast.
  const ModelTpl<float> mf = m.cast<float>();
  CHECK(mf.joints[static_cast<std::size_t>(m.findJoint("c"))].shape.pre_z);
}

TEST_CASE("cylindrical and prismatic joints by DH and by origin/axis move as documented", "[kinematics]")
{
  // DH cylindrical: A = Rz(theta0 + theta) Tz(s0 + s) Tx(a) Rx(alpha).
  ModelBuilder b;
  b.addLink("l1");
  b.addLink("l2");
  addDh(b, "c", JointType::Cylindrical, "ground", "l1", 0.7, 0.4, 0.2, 0.3);
  addOriginAxis(b, "p", JointType::Prismatic, "l1", "l2", xyzRpy<double>({0.1, 0.2, 0.3}, {0.3, -0.2, 0.1}),
                Vector3(1, 2, 2), translationXyz(0, 0.5, 0));
  const Model m = b.build();
  Data d(m);
  VectorX q(m.nv());
  q[var(m, "c")] = 0.5;
  q[var(m, "c", true)] = -0.8;
  q[var(m, "p", true)] = 1.5;
  updatePlacements(m, d, q);
  const Transform a1 = Eigen::Translation3d(0, 0, 0) * Eigen::AngleAxisd(0.2 + 0.5, Vector3::UnitZ()) *
                       Eigen::Translation3d(0, 0, 0.3 - 0.8) * Eigen::Translation3d(0.7, 0, 0) *
                       Eigen::AngleAxisd(0.4, Vector3::UnitX());
  CHECK(d.oMi[1].isApprox(a1, 1e-14));
  // Origin/axis prismatic: origin * Translation(axis_unit * s) * child_origin^-1.
  const Transform a2 = xyzRpy<double>({0.1, 0.2, 0.3}, {0.3, -0.2, 0.1}) *
                       Eigen::Translation3d(Vector3(1, 2, 2).normalized() * 1.5) *
                       translationXyz(0, 0.5, 0).inverse();
  CHECK(d.oMi[2].isApprox(a1 * a2, 1e-14));
}

TEST_CASE("link and point velocities and accelerations agree with central differences",
          "[kinematics][finite-differences]")
{
  // Angular velocity from orientations: (R(h) - R(-h)) / 2h R(0)^T = hat(w) + O(h^2); angular
  // acceleration and point accelerations from the velocities at +-h along the quadratic drive;
  // point velocities from positions. Error model as for the loops (support/finite_difference.hpp):
  //   first differences  M3 h^2 / 6 + delta / h,     h  = 1e-4, M3 = 100, delta = 1e-13,
  //   second differences M4 h^2 / 12 + 4 delta / h^2, h2 = 1e-3, M4 = 100:  8.3e-6 + 4e-7.
  // (measured: third and fourth time derivatives up to about 35, at the tip of the thesis arm,
  // 15 length units out, at rates of order one.)
  // The h^2 law is checked with H = 1e-2, where truncation dominates.
  const double h = 1e-4, h2 = 1e-3, delta = 1e-13, big = 1e-2;
  const double tol1 = centralDifferenceBound(h, 100, delta);
  const double tol2 = secondDifferenceBound(h2, 100, delta);
  MaxError worst1, worst2;
  int ratios = 0;
  for (const FdCase& c : fdCases()) {
    for (const FdSample& s : treeDifferences(c, h, h2)) {
      INFO(s.what << ": error " << sci(s.at_h));
      CHECK(std::abs(s.at_h) < (s.second ? tol2 : tol1));
      (s.second ? worst2 : worst1).add(std::abs(s.at_h), s.what);
    }
    for (const FdSample& s : treeDifferences(c, big, big)) {
      if (std::abs(s.at_h) < 1e-7) continue;  // exact for this coordinate (e.g. a fixed axis)
      ++ratios;
      INFO(s.what << ": error " << sci(s.at_h) << " at H, " << sci(s.at_half) << " at H / 2");
      CHECK(s.at_h / s.at_half == Approx(4).epsilon(0.05));
    }
  }
  CHECK(ratios > 50);
  MIXEDLOOP_CHECK_MAX(worst1, tol1);
  MIXEDLOOP_CHECK_MAX(worst2, tol2);
}
