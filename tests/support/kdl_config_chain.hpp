#pragma once
// An independent open-chain reference for `mlrobot compare`: the serial robot through the named
// joints of a run configuration, built as an Orocos KDL chain from the configuration's JSON text
// itself (its DH or origin / axis numbers, masses, centres of mass, inertia entries and loads), not
// from the library's Model; its joint torques by KDL's recursive Newton-Euler
// (KDL::ChainIdSolver_RNE). The conventions are matched as in tests/dynamics/test_dynamics_kdl.cpp:
// - DH: KDL::Frame::DH(a, alpha, s, theta) = Rz(theta) Tz(s) Tx(a) Rx(alpha) with the joint about
//   (RotZ) or along (TransZ) the segment's root z; the tip frame is the link's distal frame.
// - origin / axis: a joint at `origin` about the axis turned into the parent's frame; the tip at
//   q = 0 is origin * child_origin^-1 (the child link's frame).
// - inertia in the tip frame (the link's frame), RotationalInertia(ixx, iyy, izz, ixy, ixz, iyz).
// - loads: the environment's wrench on the segment, in its tip frame, moment about the tip origin
//   (a base-frame load is turned by KDL's own forward kinematics).

#include <mixedloop/mixedloop.hpp>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainidsolver_recursive_newton_euler.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace mixedloop_test {

struct KdlChainFromConfig {
  KDL::Chain chain;
  std::vector<std::string> joints;  ///< the moving joints, in the chain's joint order
  std::vector<char> prismatic;      ///< per moving joint
  std::vector<std::string> segment_link;  ///< per segment: the link it ends in
  KDL::Vector gravity;
  double to_radians = 1;            ///< the configuration's angle unit
  struct LoadSpec {
    int segment;
    KDL::Vector point, force, moment;
    bool in_link_frame;
  };
  std::vector<LoadSpec> loads;      ///< the loads on the chain's links

  /// KDL's torques (forces for prismatic joints) at q, qd, qdd (radians / lengths, rates in
  /// rad/s), in the order of `joints`.
  std::vector<double> torques(const std::vector<double>& q, const std::vector<double>& qd,
                              const std::vector<double>& qdd) const
  {
    const unsigned n = chain.getNrOfJoints();
    if (q.size() != n || qd.size() != n || qdd.size() != n) throw std::invalid_argument("torques: wrong size");
    KDL::JntArray kq(n), kqd(n), kqdd(n), tau(n);
    for (unsigned i = 0; i < n; ++i) {
      kq(i) = q[i];
      kqd(i) = qd[i];
      kqdd(i) = qdd[i];
    }
    KDL::ChainFkSolverPos_recursive fk(chain);
    std::vector<KDL::Frame> frames(chain.getNrOfSegments());
    if (fk.JntToCart(kq, frames) < 0) throw std::runtime_error("KDL forward kinematics failed");
    KDL::Wrenches f_ext(chain.getNrOfSegments(), KDL::Wrench::Zero());
    for (const auto& l : loads) {
      const KDL::Rotation& R = frames[static_cast<std::size_t>(l.segment)].M;
      const KDL::Vector f = l.in_link_frame ? l.force : R.Inverse(l.force);
      const KDL::Vector m = l.in_link_frame ? l.moment : R.Inverse(l.moment);
      f_ext[static_cast<std::size_t>(l.segment)] = f_ext[static_cast<std::size_t>(l.segment)] + KDL::Wrench(f, m + l.point * f);
    }
    KDL::ChainIdSolver_RNE rne(chain, gravity);
    if (rne.CartToJnt(kq, kqd, kqdd, f_ext, tau) < 0) throw std::runtime_error("KDL RNE failed");
    std::vector<double> out(n);
    for (unsigned i = 0; i < n; ++i) out[i] = tau(i);
    return out;
  }
};

inline KDL::Vector kdlVector(const nlohmann::json& a, double scale = 1)
{
  return KDL::Vector(a.at(0).get<double>() * scale, a.at(1).get<double>() * scale, a.at(2).get<double>() * scale);
}

/// The chain of `config` (a run configuration's JSON with inline links and joints) through
/// `chain_joints`, in order from the ground; each joint's parent must be the previous one's child.
inline KdlChainFromConfig kdlChainFromConfig(const nlohmann::json& config, const std::vector<std::string>& chain_joints)
{
  KdlChainFromConfig out;
  const bool deg = config.contains("units") && config["units"].value("angle", "rad") == "deg";
  out.to_radians = deg ? 3.14159265358979323846 / 180.0 : 1.0;
  const double k = out.to_radians;
  out.gravity = config.contains("gravity") ? kdlVector(config["gravity"]) : KDL::Vector::Zero();
  std::map<std::string, nlohmann::json> links, joints;
  for (const auto& l : config.at("links")) links[l.at("name").get<std::string>()] = l;
  for (const auto& j : config.at("joints")) joints[j.at("name").get<std::string>()] = j;
  std::string previous = "ground";
  for (const auto& name : chain_joints) {
    const nlohmann::json& j = joints.at(name);
    if (j.at("parent").get<std::string>() != previous) throw std::invalid_argument(name + ": not the next joint of the chain");
    const std::string child = j.at("child").get<std::string>();
    previous = child;
    const nlohmann::json& l = links.at(child);
    const double mass = l.value("mass", 0.0);
    const KDL::Vector com = l.contains("com") ? kdlVector(l["com"]) : KDL::Vector::Zero();
    KDL::RotationalInertia I(0, 0, 0, 0, 0, 0);
    if (l.contains("inertia")) {
      const auto& in = l["inertia"];
      I = KDL::RotationalInertia(in.value("ixx", 0.0), in.value("iyy", 0.0), in.value("izz", 0.0),
                                 in.value("ixy", 0.0), in.value("ixz", 0.0), in.value("iyz", 0.0));
    }
    const KDL::RigidBodyInertia inertia(mass, com, I);
    const std::string type = j.at("type").get<std::string>();
    if (type != "revolute" && type != "prismatic" && type != "fixed")
      throw std::invalid_argument(name + ": joint type " + type + " is not handled by the reference");
    if (j.contains("dh")) {
      const auto& dh = j["dh"];
      const KDL::Joint kj(type == "fixed" ? KDL::Joint::None : type == "prismatic" ? KDL::Joint::TransZ : KDL::Joint::RotZ);
      out.chain.addSegment(KDL::Segment(name, kj,
                                        KDL::Frame::DH(dh.value("a", 0.0), dh.value("alpha", 0.0) * k,
                                                       dh.value("s", 0.0), dh.value("theta", 0.0) * k),
                                        inertia));
    } else {
      const auto& o = j.at("origin");
      const KDL::Vector rpy = kdlVector(o.at("rpy"), k);
      const KDL::Frame origin(KDL::Rotation::RPY(rpy.x(), rpy.y(), rpy.z()), kdlVector(o.at("xyz")));
      KDL::Frame child_origin = KDL::Frame::Identity();
      if (j.contains("child_origin")) {
        const auto& c = j["child_origin"];
        const KDL::Vector crpy = kdlVector(c.at("rpy"), k);
        child_origin = KDL::Frame(KDL::Rotation::RPY(crpy.x(), crpy.y(), crpy.z()), kdlVector(c.at("xyz")));
      }
      KDL::Vector axis = j.contains("axis") ? kdlVector(j["axis"]) : KDL::Vector(1, 0, 0);
      axis.Normalize();
      const KDL::Joint kj = type == "fixed"
                                ? KDL::Joint(name, KDL::Joint::None)
                                : KDL::Joint(name, origin.p, origin.M * axis,
                                             type == "prismatic" ? KDL::Joint::TransAxis : KDL::Joint::RotAxis);
      out.chain.addSegment(KDL::Segment(name, kj, origin * child_origin.Inverse(), inertia));
    }
    out.segment_link.push_back(child);
    if (type != "fixed") {
      out.joints.push_back(name);
      out.prismatic.push_back(type == "prismatic");
    }
  }
  if (config.contains("loads"))
    for (const auto& load : config["loads"]) {
      const std::string link = load.at("link").get<std::string>();
      int segment = -1;
      for (std::size_t s = 0; s < out.segment_link.size(); ++s)
        if (out.segment_link[s] == link) segment = static_cast<int>(s);
      if (segment < 0) throw std::invalid_argument("load on link " + link + ", which is not on the chain");
      KdlChainFromConfig::LoadSpec spec;
      spec.segment = segment;
      spec.point = load.contains("point") ? kdlVector(load["point"]) : KDL::Vector::Zero();
      spec.force = load.contains("force") ? kdlVector(load["force"]) : KDL::Vector::Zero();
      spec.moment = load.contains("moment") ? kdlVector(load["moment"]) : KDL::Vector::Zero();
      spec.in_link_frame = load.value("frame", "base") == "link";
      out.loads.push_back(spec);
    }
  return out;
}

}  // namespace mixedloop_test
