#pragma once
// The robot of the thesis's Appendix B (reference/appendix_b/README.md), defined once in code for
// the tests and the benchmarks (header core only, so that bench/pinocchio can use it too): a
// planar DH chain whose five-bar loop A2 A3 A4 A10 A11 = I closes into the moving link 1, with the
// open chain 5 (fixed), 6, 7, 8 beyond it; lengths in inches, gravity 32.2 along y. The inertial
// data are those of data/kulkarni1985/config.json (links 6, 7, 8 identified from the printed
// dynamics, the loop's links presumed); tests/io/test_config_json checks that the two agree.

#include <mixedloop/mixedloop.hpp>

#include <string>
#include <vector>

namespace mixedloop {
namespace test {

/// One DH joint of the thesis robot (alpha, theta and s are zero for all of them).
struct ThesisJointSpec {
  const char* name;
  JointType type;
  const char* parent;
  const char* child;
  double a;
};

/// The joints in the order the tests and benchmarks add them (the cut joint is "11").
inline const std::vector<ThesisJointSpec>& thesisJointSpecs()
{
  static const std::vector<ThesisJointSpec> joints = {
      {"1", JointType::Revolute, "ground", "1", 3.0},  {"2", JointType::Revolute, "1", "2", 2.0},
      {"3", JointType::Revolute, "2", "3", 4.0},       {"4", JointType::Revolute, "3", "4", 4.0},
      {"10", JointType::Revolute, "4", "10", 4.0},     {"11", JointType::Revolute, "10", "1", 2.0},
      {"5", JointType::Fixed, "4", "5", 2.75},         {"6", JointType::Revolute, "5", "6", 3.45},
      {"7", JointType::Revolute, "6", "7", 2.0},       {"8", JointType::Revolute, "7", "8", 2.5}};
  return joints;
}

/// The links, in order: mass 10, centre of mass (-2, 0, 0), Izz 1, except link 8 (Izz 0).
inline const std::vector<std::string>& thesisLinkNames()
{
  static const std::vector<std::string> links = {"1", "2", "3", "4", "10", "5", "6", "7", "8"};
  return links;
}

template <typename S> InertiaTpl<S> thesisInertia(const std::string& link)
{
  InertiaTpl<S> in;
  in.mass = S(10);
  in.com = Vector3Tpl<S>(S(-2), S(0), S(0));
  in.inertia(2, 2) = link == "8" ? S(0) : S(1);
  return in;
}

inline const Vector3& thesisGravity()
{
  static const Vector3 g(0, 32.2, 0);
  return g;
}

/// The joints the thesis drives: its "inputs" 1, 2, 11 (the cut joint) and the open chain 6, 7, 8.
inline const std::vector<std::string>& thesisDrivenJoints()
{
  static const std::vector<std::string> driven = {"1", "2", "11", "6", "7", "8"};
  return driven;
}

/// The mechanism, built.
template <typename S> ModelTpl<S> thesisMechanism()
{
  ModelBuilderTpl<S> b;
  b.setName("thesis appendix B");
  for (const auto& n : thesisLinkNames()) b.addLink(n, thesisInertia<S>(n));
  for (const auto& j : thesisJointSpecs()) {
    const auto pl = dhPlacement<S>(S(j.a), S(0), S(0), S(0));
    b.addJoint(j.name, j.type, j.parent, j.child, pl.first, pl.second);
  }
  b.setGravity(thesisGravity().cast<S>());
  return b.build();
}

}  // namespace test
}  // namespace mixedloop
