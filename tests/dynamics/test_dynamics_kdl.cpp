// Open chains against Orocos KDL's recursive Newton-Euler (KDL::ChainIdSolver_RNE): the driven
// efforts of computeDynamics agree to 1e-10 relative on a 6-joint spatial arm and on the thesis
// robot's open part (links 6, 7, 8 on a fixed base).
//
// The KDL chain is built from the same raw description as the Model (dynamics_models.hpp), not
// from the Model's placements. KDL's conventions, and how each is matched:
// - Segment: pose(q) = joint.pose(q) * joint.pose(0)^-1 * f_tip, where the f_tip passed to the
//   constructor is the tip's pose in the segment's root frame at q = 0 (KDL >= 1.4; the header's
//   "from the end of the joint" is out of date). The tip frame is the child link's frame of
//   mixedloop (DH: the distal frame).
// - RigidBodyInertia(m, cog, Ic) is expressed in the segment's tip frame: cog from the tip origin,
//   Ic about the centre of mass along the tip axes, RotationalInertia(Ixx, Iyy, Izz, Ixy, Ixz, Iyz)
//   taking the tensor's entries (as mixedloop's Inertia, URDF's ixy).
// - Gravity: the constructor's vector is the acceleration of gravity itself (KDL accelerates the
//   base by -g), the same as mixedloop's model.gravity.
// - f_ext[i]: the wrench the environment exerts on segment i (RNE subtracts it from the inertial
//   wrench), force and moment in segment i's tip frame, the moment about the tip frame's origin.
//   mixedloop's loads are (force, moment about the load's point), in the base or the link frame:
//   the test resolves them in the tip frame (rotation from KDL's own forward kinematics) and
//   moves the moment to the tip origin.
// - torques(j) = S_j . f_j: the component along the joint's unit twist of the wrench the parent
//   transmits to the child, the same as mixedloop's effort (a force for a prismatic joint).

#include "catch.hpp"
#include "support/dynamics_reference.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>

#include <array>
#include <random>

using namespace mixedloop;
using namespace mixedloop::test::dyn;

namespace {

KDL::Vector kdl(const Vector3& v) { return KDL::Vector(v.x(), v.y(), v.z()); }
Vector3 eig(const KDL::Vector& v) { return Vector3(v.x(), v.y(), v.z()); }

KDL::Frame kdl(const Transform& t)
{
  const Matrix3& r = t.linear();
  return KDL::Frame(KDL::Rotation(r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)),
                    kdl(Vector3(t.translation())));
}

Matrix3 eig(const KDL::Rotation& r)
{
  Matrix3 m;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) m(i, k) = r(i, k);
  return m;
}

KDL::Frame kdlRpy(const Vector3& xyz, const Vector3& rpy)
{
  return KDL::Frame(KDL::Rotation::RPY(rpy.x(), rpy.y(), rpy.z()), kdl(xyz));
}

/// The KDL chain of an open serial robot given in file order, one segment per joint.
KDL::Chain kdlChain(const Robot& r)
{
  KDL::Chain chain;
  for (std::size_t i = 0; i < r.joints.size(); ++i) {
    const JointSpec& j = r.joints[i];
    const Inertia& in = r.links[static_cast<std::size_t>(r.model.findLink(j.child)) - 1].inertia;
    const Matrix3& I = in.inertia;
    const KDL::RigidBodyInertia kin(in.mass, kdl(in.com),
                                    KDL::RotationalInertia(I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)));
    if (j.dh) {
      // Rz(q) * DH(a, alpha, s, theta) = Rz(theta + q) Tz(s) Tx(a) Rx(alpha); Tz(q) likewise.
      const KDL::Joint kj(j.type == JointType::Prismatic ? KDL::Joint::TransZ : KDL::Joint::RotZ);
      chain.addSegment(KDL::Segment(j.name, kj, KDL::Frame::DH(j.a, j.alpha, j.s, j.theta), kin));
    } else {
      // origin * Motion(axis, q) * child_origin^-1, axis in the joint frame: KDL's axis is in the
      // segment's root frame (the parent's), so it is turned by the origin's rotation.
      const KDL::Frame origin = kdlRpy(j.xyz, j.rpy);
      const KDL::Vector axis = origin.M * kdl(Vector3(j.axis.normalized()));
      const KDL::Joint kj(j.name, origin.p, axis,
                          j.type == JointType::Prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
      const KDL::Frame tip0 = origin * kdlRpy(j.child_xyz, j.child_rpy).Inverse();
      chain.addSegment(KDL::Segment(j.name, kj, tip0, kin));
    }
  }
  return chain;
}

struct Comparison {
  double worst = 0;  // max |effort - kdl| / max |kdl|
  double placement = 0;
};

/// Efforts of computeDynamics and KDL's torques at one state; also compares the tip poses.
Comparison compare(const Robot& r, const KDL::Chain& chain, const VectorX& q, const VectorX& qd,
                   const VectorX& qdd)
{
  Data data(r.model, r.task);
  VectorX qq = q, qqd = qd, qqdd = qdd;
  REQUIRE(analyzeKinematics(r.model, r.task, data, qq, qqd, qqdd));
  computeDynamics(r.model, r.task, data, r.loads);
  const DynamicsReport rep = checkDynamics(r.model, r.task, data, qd, r.loads);
  CHECK(rep.wrench_imbalance < 1e-12);
  CHECK(rep.power_residual < 1e-12);

  const unsigned n = chain.getNrOfJoints();
  REQUIRE(n == static_cast<unsigned>(r.model.nv()));
  KDL::JntArray kq(n), kqd(n), kqdd(n), tau(n);
  for (unsigned i = 0; i < n; ++i) {
    kq(i) = q[i];
    kqd(i) = qd[i];
    kqdd(i) = qdd[i];
  }
  // Segment frames from KDL's own forward kinematics, for the loads and a check of placements.
  KDL::ChainFkSolverPos_recursive fk(chain);
  std::vector<KDL::Frame> frames(chain.getNrOfSegments());
  REQUIRE(fk.JntToCart(kq, frames) >= 0);
  Comparison c;
  for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
    const Transform& T = data.oMi[s + 1];
    c.placement = std::max(c.placement, (eig(frames[s].p) - T.translation()).norm());
    c.placement = std::max(c.placement, (eig(frames[s].M) - T.linear()).norm());
  }
  KDL::Wrenches f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero());
  for (const Load& load : r.loads) {
    const auto s = static_cast<std::size_t>(load.link - 1);
    const Matrix3 R = eig(frames[s].M);
    const Vector3 f = load.in_link_frame ? load.force : Vector3(R.transpose() * load.force);
    const Vector3 m = load.in_link_frame ? load.moment : Vector3(R.transpose() * load.moment);
    f_ext[s] = f_ext[s] + KDL::Wrench(kdl(f), kdl(Vector3(m + load.point.cross(f))));
  }
  KDL::ChainIdSolver_RNE rne(chain, kdl(r.model.gravity));
  REQUIRE(rne.CartToJnt(kq, kqd, kqdd, f_ext, tau) >= 0);
  double big = 0;
  for (unsigned i = 0; i < n; ++i) big = std::max(big, std::abs(tau(i)));
  for (unsigned i = 0; i < n; ++i) {
    const double e = data.effort[i];
    INFO("variable " << i << ": mixedloop " << e << ", KDL " << tau(i));
    c.worst = std::max(c.worst, std::abs(e - tau(i)) / big);
  }
  return c;
}

}  // namespace

TEST_CASE("6-joint spatial arm: driven efforts match KDL's recursive Newton-Euler")
{
  Robot r = spatialArm();
  // An external wrench on the last link, once in the base frame and once in the link frame, at
  // a point off its origin.
  r.load("L6", Vector3(0.07, -0.03, 0.12), Vector3(4.0, -3.0, 7.5), Vector3(0.6, -0.4, 0.9));
  r.load("L6", Vector3(-0.02, 0.05, 0.01), Vector3(-1.5, 2.5, 0.5), Vector3(0.2, 0.3, -0.1), true);
  r.build();
  const KDL::Chain chain = kdlChain(r);
  std::mt19937 rng(1985);
  std::uniform_real_distribution<double> angle(-kPi, kPi), rate(-3.0, 3.0), acc(-8.0, 8.0);
  double worst = 0, placement = 0;
  for (int k = 0; k < 25; ++k) {
    VectorX q(6), qd(6), qdd(6);
    for (int i = 0; i < 6; ++i) {
      q[i] = angle(rng);
      qd[i] = rate(rng);
      qdd[i] = acc(rng);
    }
    q[r.var("J3", true)] *= 0.1;  // the prismatic joint's stroke
    if (k == 0) {  // statics alone: gravity and the loads
      qd.setZero();
      qdd.setZero();
    }
    INFO("state " << k << " q " << q.transpose() << " qd " << qd.transpose() << " qdd " << qdd.transpose());
    const Comparison c = compare(r, chain, q, qd, qdd);
    CHECK(c.worst < 1e-10);
    CHECK(c.placement < 1e-12);
    worst = std::max(worst, c.worst);
    placement = std::max(placement, c.placement);
  }
  WARN("spatial arm vs KDL: worst relative effort difference " << worst << ", placements " << placement);
}

TEST_CASE("The thesis robot's open part (links 6, 7, 8 on a fixed base) matches KDL")
{
  Robot r = thesisOpenChain();
  r.build();
  const KDL::Chain chain = kdlChain(r);
  double worst = 0;
  // The thesis's step-1 joint positions and rates, with and without joint accelerations, and a
  // few other states.
  std::vector<std::array<double, 9>> states = {
      {{40 * kDeg, 64 * kDeg, 72 * kDeg, 6, -4.5, 5, 0, 0, 0}},
      {{40 * kDeg, 64 * kDeg, 72 * kDeg, 6, -4.5, 5, 3, -7, 11}},
      {{-1.2, 2.5, 0.3, -2, 1, 9, 0.5, 4, -6}},
      {{0, 0, 0, 0, 0, 0, 0, 0, 0}},
  };
  for (const auto& s : states) {
    VectorX q(3), qd(3), qdd(3);
    q << s[0], s[1], s[2];
    qd << s[3], s[4], s[5];
    qdd << s[6], s[7], s[8];
    INFO("q " << q.transpose() << " qd " << qd.transpose() << " qdd " << qdd.transpose());
    const Comparison c = compare(r, chain, q, qd, qdd);
    CHECK(c.worst < 1e-10);
    CHECK(c.placement < 1e-12);
    worst = std::max(worst, c.worst);
  }
  WARN("thesis open chain vs KDL: worst relative effort difference " << worst);
}
