#pragma once
// The mechanisms of the benchmarks, built in code so that the benchmarks need no files: the
// thesis robot (Kulkarni 1985, Appendix B: a five-bar loop that closes into a moving link, and an
// open chain beyond it; its one definition is tests/support/thesis_robot.hpp), a planar four-bar, a spatial RCCC loop, and a generated planar chain of
// 100 links with 10 four-bar loops. Each comes with its driven motion and the unknowns' starting
// values on step 1.

#include "thesis_robot.hpp"

#include <mixedloop/mixedloop.hpp>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mixedloop {
namespace bench {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Case {
  std::string name;
  Model model;
  Actuation task;
  std::vector<Point> points;
  std::vector<Load> loads;
  std::vector<DrivenMotion> motion;
  VectorX q0;  ///< step 1: driven entries from `motion`, unknown entries the estimates
};

/// A case from a built model: the task driving `driven`, points (name, link, position) and loads
/// (link, point, force in the base frame, no moment).
inline Case makeCase(const std::string& name, Model model, const std::vector<std::string>& driven,
                     const std::vector<std::pair<std::string, std::pair<std::string, Vector3>>>& points,
                     const std::vector<std::pair<std::string, std::pair<Vector3, Vector3>>>& loads = {})
{
  Case c;
  c.name = name;
  c.model = std::move(model);
  c.task = makeActuation(c.model, driven);
  for (const auto& p : points) c.points.push_back({p.first, c.model.findLink(p.second.first), p.second.second});
  for (const auto& l : loads) {
    Load load;
    load.link = c.model.findLink(l.first);
    load.point = l.second.first;
    load.force = l.second.second;
    c.loads.push_back(load);
  }
  checkPoints(c.model, c.points);
  checkLoads(c.model, c.loads);
  return c;
}

inline DrivenMotion drive(const Model& m, const std::string& joint, double position,
                          double increment, double velocity, double acceleration = 0.0)
{
  const int j = m.findJoint(joint);
  if (j < 0) throw std::invalid_argument("no joint " + joint);
  return {m.joints[static_cast<std::size_t>(j)].var_theta, position, increment, velocity,
          acceleration};
}

inline void addDh(ModelBuilder& b, const std::string& name, const std::string& parent,
                  const std::string& child, double a, double alpha = 0.0,
                  JointType type = JointType::Revolute)
{
  const auto pl = dhPlacement(a, alpha, 0.0, 0.0);
  b.addJoint(name, type, parent, child, pl.first, pl.second);
}

/// The robot of the thesis's Appendix B (tests/support/thesis_robot.hpp: lengths in inches,
/// gravity 32.2 along y), with two points of interest and an end-effector load. The increments are
/// small (as in a fine-grained trajectory), so that consecutive steps are close and the warm start
/// matters.
inline Case thesisRobot()
{
  Case c = makeCase("thesis", test::thesisMechanism<double>(), test::thesisDrivenJoints(),
                    {{"tool", {"8", Vector3(0, 0, 0)}}, {"elbow", {"4", Vector3(-1, 0.5, 0)}}},
                    {{"8", {Vector3(0, 0, 0), Vector3(0, -5, 0)}}});
  const Model& m = c.model;
  c.motion = {drive(m, "1", 160 * kDeg, 2e-4 * kDeg, 10),   drive(m, "2", 80 * kDeg, 1e-4 * kDeg, 5),
              drive(m, "11", 88 * kDeg, 1.1e-4 * kDeg, 1),  drive(m, "6", 40 * kDeg, .5e-4 * kDeg, 6),
              drive(m, "7", 64 * kDeg, .8e-4 * kDeg, -4.5), drive(m, "8", 72 * kDeg, .9e-4 * kDeg, 5)};
  c.q0 = VectorX::Zero(m.nv());
  c.q0[m.joints[static_cast<std::size_t>(m.findJoint("4"))].var_theta] = 130 * kDeg;
  c.q0[m.joints[static_cast<std::size_t>(m.findJoint("10"))].var_theta] = 60 * kDeg;
  return c;
}

/// Planar four-bar: crank 2, coupler 5, rocker 4, ground 6; the crank driven.
inline Case fourBar()
{
  ModelBuilder b;
  Inertia in;
  in.mass = 1;
  in.com = Vector3(-1, 0, 0);
  in.inertia(2, 2) = 0.2;
  for (const char* n : {"crank", "coupler", "rocker"}) b.addLink(n, in);
  addDh(b, "j1", "ground", "crank", 2);
  addDh(b, "j2", "crank", "coupler", 5);
  addDh(b, "j3", "coupler", "rocker", 4);
  addDh(b, "j4", "rocker", "ground", 6);
  b.setGravity(Vector3(0, -9.81, 0));
  Case c = makeCase("fourbar", b.build(), {"j1"}, {{"P", {"coupler", Vector3(-2, 1, 0)}}});
  const Model& m = c.model;
  c.motion = {drive(m, "j1", 60 * kDeg, 1e-3 * kDeg, 2)};
  c.q0 = VectorX::Zero(m.nv());
  c.q0[m.joints[1].var_theta] = -40 * kDeg;
  c.q0[m.joints[2].var_theta] = -100 * kDeg;
  c.q0[m.joints[3].var_theta] = -140 * kDeg;
  return c;
}

/// Placement of cut joint `name` from `parent` to `child` that closes the loop at configuration q
/// (motion of the cut joint at zero): post = (k_T_0 * 0_T_p * pre)^-1.
inline void closeAt(ModelBuilder& b, const std::string& name, JointType type,
                    const std::string& parent, const std::string& child, const Transform& pre,
                    const VectorX& q_tree)
{
  // Place the tree with q_tree through the model built so far, where the loop is still open.
  const Model pm = b.build();
  Data pd(pm);
  VectorX q = VectorX::Zero(pm.nv());
  for (Eigen::Index i = 0; i < std::min<Eigen::Index>(q.size(), q_tree.size()); ++i) q[i] = q_tree[i];
  updatePlacements(pm, pd, q);
  const Transform o_T_p = pd.oMi[static_cast<std::size_t>(pm.findLink(parent))];
  const Transform o_T_k = pd.oMi[static_cast<std::size_t>(pm.findLink(child))];
  const Transform post = (o_T_k.inverse() * o_T_p * pre).inverse();
  b.addJoint(name, type, parent, child, pre, post);
}

/// Spatial RCCC loop (a revolute joint and three cylindrical ones, twisted axes): one degree of
/// freedom, six unknowns (three angles, three slides), all six rows of the loop independent.
inline Case spatialLoop()
{
  ModelBuilder b;
  Inertia in;
  in.mass = 2;
  in.com = Vector3(-0.5, 0.1, 0.05);
  in.inertia = Matrix3::Identity() * 0.05;
  for (const char* n : {"l1", "l2", "l3"}) b.addLink(n, in);
  addDh(b, "r1", "ground", "l1", 1.0, 30 * kDeg);
  addDh(b, "c2", "l1", "l2", 1.4, -50 * kDeg, JointType::Cylindrical);
  addDh(b, "c3", "l2", "l3", 1.2, 70 * kDeg, JointType::Cylindrical);
  // Tree variables (r1, c2 theta, c2 s, c3 theta, c3 s) at the closed configuration.
  VectorX qt(5);
  qt << 20 * kDeg, 35 * kDeg, 0.2, -25 * kDeg, 0.1;
  Transform pre = Transform::Identity();
  pre.translation() = Vector3(0.8, 0.3, 0);
  pre.linear() = spatial::rotX(40 * kDeg).linear();
  closeAt(b, "c4", JointType::Cylindrical, "l3", "ground", pre, qt);
  b.setGravity(Vector3(0, 0, -9.81));
  Case c = makeCase("spatial", b.build(), {"r1"}, {{"P", {"l2", Vector3(-0.5, 0.2, 0.1)}}});
  const Model& m = c.model;
  c.motion = {drive(m, "r1", 20 * kDeg, 1e-3 * kDeg, 1.5)};
  c.q0 = VectorX::Zero(m.nv());
  for (Eigen::Index i = 1; i < 5; ++i) c.q0[i] = qt[i];
  return c;
}

/// A planar serial chain of n = 0.9 `links` links c1..cn (revolute, length 1) with `links` / 10
/// extra links p0..: p_b hangs from c_k (k = 9 b + 3) and a cut joint pins it to c_{k+2}, so that
/// c_{k+1}, c_{k+2} and p_b form a four-bar on c_k: one loop every ten links (groups of 3
/// unknowns), every other joint driven. chain(100): 100 moving links, 110 joints, 10 loops.
inline Case chain(int links)
{
  ModelBuilder b;
  Inertia in;
  in.mass = 1;
  in.com = Vector3(-0.5, 0, 0);
  in.inertia(2, 2) = 0.1;
  const int n = links / 10 * 9, loops = links / 10;
  for (int i = 1; i <= n; ++i) b.addLink("c" + std::to_string(i), in);
  for (int p = 0; p < loops; ++p) b.addLink("p" + std::to_string(p), in);
  VectorX q = VectorX::Zero(n + loops);  // variables in the order the joints are added
  for (int i = 1; i <= n; ++i) {
    addDh(b, "J" + std::to_string(i), i == 1 ? "ground" : "c" + std::to_string(i - 1),
          "c" + std::to_string(i), 1.0);
    q[i - 1] = (i % 2 ? 12.0 : -8.0) * kDeg;
  }
  for (int p = 0; p < loops; ++p) {
    const int k = 9 * p + 3;
    Transform pre = Transform::Identity();
    pre.translation() = Vector3(-0.3, 0.4, 0);
    const auto post = dhPlacement(1.2, 0.0, 0.0, 0.0).second;
    b.addJoint("P" + std::to_string(p), JointType::Revolute, "c" + std::to_string(k),
               "p" + std::to_string(p), pre, post);
    q[n + p] = 25 * kDeg;
  }
  // Close each loop where it is: the cut joint's pre is identity (p's distal end).
  for (int p = 0; p < loops; ++p) {
    const int k = 9 * p + 3;
    closeAt(b, "K" + std::to_string(p), JointType::Revolute, "p" + std::to_string(p),
            "c" + std::to_string(k + 2), Transform::Identity(), q);
  }
  std::vector<std::string> driven;
  for (int i = 1; i <= n; ++i) {
    const bool unknown = (i - 3) % 9 == 2 && (i - 3) / 9 < loops && i >= 5;
    if (!unknown) driven.push_back("J" + std::to_string(i));
  }
  b.setGravity(Vector3(0, -9.81, 0));
  Case c = makeCase("chain" + std::to_string(links), b.build(), driven, {{"tip", {"c" + std::to_string(n), Vector3(0, 0, 0)}}});
  const Model& m = c.model;
  c.q0 = VectorX::Zero(m.nv());
  for (const auto& j : m.joints) {
    if (j.var_theta < 0) continue;
    double v = 0;
    if (j.name[0] == 'J') v = q[std::stoi(j.name.substr(1)) - 1];
    if (j.name[0] == 'P') v = q[n + std::stoi(j.name.substr(1))];
    if (c.task.isDriven(j.var_theta))
      c.motion.push_back({j.var_theta, v, 1e-4 * kDeg, 0.5, 0.1});
    else
      c.q0[j.var_theta] = v;
  }
  return c;
}

inline Case chain100() { return chain(100); }

/// The cases of mixedloop_bench (the longer chains are for the instruction counts).
inline std::vector<Case> allCases() { return {thesisRobot(), fourBar(), spatialLoop(), chain100()}; }

/// One case by name (only that one is built): thesis, fourbar, spatial, chain100, chain300, chain1000.
inline Case caseByName(const std::string& name)
{
  if (name == "thesis") return thesisRobot();
  if (name == "fourbar") return fourBar();
  if (name == "spatial") return spatialLoop();
  if (name == "chain100") return chain(100);
  if (name == "chain300") return chain(300);
  if (name == "chain1000") return chain(1000);
  throw std::invalid_argument("unknown case '" + name + "' (thesis, fourbar, spatial, chain100, chain300, chain1000)");
}

}  // namespace bench
}  // namespace mixedloop
