// When solveLoopClosure places what (ActuationTpl::place_first, LoopGroupTpl::place_tree,
// place_start, place_after): each joint once a step in its final place, and a group's Newton
// evaluations re-place only what its unknowns move.
//
// The hard case: a four-bar A mounted on the coupler of a four-bar B (A's fourth joint on a
// fixed mount), with A's cut joint listed first, so that A's group is solved first although B's unknowns move A's ancestor (its joints
// above are then stale while A closes; A's equations are relative, so that must not matter), and
// A's joints are placed once more, finally, after B has closed. The same mechanism with B's cut
// joint first is solved in tree order. Checks (consistency checks of the placement schedule against
// the plain placement of the whole tree, and of the two solve orders against each other):
// - every link's and joint's placement after the closure equals updatePlacements at the solved q
//   (1e-14 of the mechanism's size), and both loops are closed there (1e-12);
// - both orders give the same unknowns (1e-12 rad), step by step.

#include "catch.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/mixedloop.hpp>

#include <algorithm>
#include <map>
#include <string>

using namespace mixedloop;

namespace {

/// Joints of the two four-bars; `a_first` lists A's cut joint before B's.
std::string stackedFourBars(bool a_first)
{
  const std::string b_cut =
      R"({"name": "B3", "type": "revolute", "parent": "b_coupler", "child": "b_rocker", "origin": {"xyz": [3, 0, 0]}, "child_origin": {"xyz": [2, 0, 0]}, "axis": [0, 0, 1]})";
  const std::string a_cut =
      R"({"name": "A3", "type": "revolute", "parent": "a_coupler", "child": "a_rocker", "origin": {"xyz": [1.5, 0, 0]}, "child_origin": {"xyz": [1, 0, 0]}, "axis": [0, 0, 1]})";
  return R"({
  "mlrobot": 1,
  "name": "four-bar A on the coupler of four-bar B",
  "units": {"length": "m", "angle": "deg"},
  "links": [{"name": "b_crank"}, {"name": "b_coupler"}, {"name": "b_rocker"},
            {"name": "a_crank"}, {"name": "a_coupler"}, {"name": "a_rocker"}, {"name": "a_mount"}],
  "joints": [
    {"name": "B1", "type": "revolute", "parent": "ground", "child": "b_crank", "origin": {"xyz": [0, 0, 0]}, "axis": [0, 0, 1]},
    {"name": "B2", "type": "revolute", "parent": "b_crank", "child": "b_coupler", "origin": {"xyz": [1, 0, 0]}, "axis": [0, 0, 1]},
    {"name": "B4", "type": "revolute", "parent": "ground", "child": "b_rocker", "origin": {"xyz": [3, 0, 0]}, "axis": [0, 0, 1]},
    {"name": "A1", "type": "revolute", "parent": "b_coupler", "child": "a_crank", "origin": {"xyz": [0.5, 0.5, 0]}, "axis": [0, 0, 1]},
    {"name": "A2", "type": "revolute", "parent": "a_crank", "child": "a_coupler", "origin": {"xyz": [0.5, 0, 0]}, "axis": [0, 0, 1]},
    {"name": "A0", "type": "fixed", "parent": "b_coupler", "child": "a_mount", "origin": {"xyz": [2, 0.5, 0]}},
    {"name": "A4", "type": "revolute", "parent": "a_mount", "child": "a_rocker", "origin": {"xyz": [0, 0, 0]}, "axis": [0, 0, 1]},
    )" + (a_first ? a_cut + ",\n    " + b_cut : b_cut + ",\n    " + a_cut) +
         R"(
  ],
  "motion": {
    "steps": 12,
    "driven": [{"joint": "B1", "position": 60, "increment": 4},
               {"joint": "A1", "position": 60, "increment": -3}],
    "estimates": {"B2": -38, "B3": 60, "B4": 82, "A2": -38, "A3": 60, "A4": 82}
  }
})";
}

struct Solved {
  std::vector<std::map<std::string, double>> q;  ///< per step, by joint name
};

Solved solveSteps(bool a_first)
{
  const RunConfig c = parseRunConfig(stackedFourBars(a_first), "stacked.json", "");
  const Model& m = c.model;
  const Actuation& task = c.actuation;
  REQUIRE(m.loops.size() == 2);
  REQUIRE(task.groups.size() == 2);
  const std::string first_cut = m.joints[static_cast<std::size_t>(m.loops[static_cast<std::size_t>(task.groups[0].loops[0])].cut_joint)].name;
  REQUIRE(first_cut == (a_first ? "A3" : "B3"));
  const auto names = [&](const std::vector<int>& joints) {
    std::vector<std::string> out;
    for (int j : joints) out.push_back(m.joints[static_cast<std::size_t>(j)].name);
    std::sort(out.begin(), out.end());
    return out;
  };
  // What B's group places once after its step: in the inverted order A's joints and cut joint
  // (B's unknown B2 moves them after A closed); in tree order the fixed joint A0, which B moves
  // and A only reads. What A's group places when its turn starts: in the inverted order A0,
  // which carries no variable of A's (A reads it relative to its ancestor b_coupler, at step 1
  // before anything else has placed it); in tree order nothing. A's own joints are placed by its
  // evaluations (place_tree) in tree order, and nothing is placed after A there.
  CHECK(task.groups[1].place_start.empty());
  if (a_first) {
    CHECK(task.groups[0].place_after.empty());
    CHECK(names(task.groups[1].place_after) == std::vector<std::string>{"A0", "A1", "A2", "A3", "A4"});
    CHECK(names(task.groups[0].place_start) == std::vector<std::string>{"A0"});
  } else {
    CHECK(names(task.groups[0].place_after) == std::vector<std::string>{"A0"});
    CHECK(task.groups[1].place_after.empty());
    CHECK(task.groups[0].place_start.empty());
  }
  Data data(m, task), fresh(m);
  VectorX q = c.q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
  Solved out;
  for (int step = 1; step <= c.steps; ++step) {
    setDrivenState(c.motion, step, q, qd, qdd);
    INFO((a_first ? "A first" : "B first") << ", step " << step);
    REQUIRE(solveLoopClosure(m, task, data, q));
    updatePlacements(m, fresh, q);
    for (int l = 0; l < m.nlinks(); ++l) {
      INFO("link " << m.links[static_cast<std::size_t>(l)].name);
      CHECK((data.oMi[static_cast<std::size_t>(l)].matrix() - fresh.oMi[static_cast<std::size_t>(l)].matrix()).norm() < 1e-14 * 3);
    }
    for (int j = 0; j < m.njoints(); ++j) {
      INFO("joint " << m.joints[static_cast<std::size_t>(j)].name);
      CHECK((data.oMj[static_cast<std::size_t>(j)].matrix() - fresh.oMj[static_cast<std::size_t>(j)].matrix()).norm() < 1e-14 * 3);
    }
    for (const auto& loop : m.loops) {
      const auto& cut = m.joints[static_cast<std::size_t>(loop.cut_joint)];
      const Transform closing = fresh.oMj[static_cast<std::size_t>(loop.cut_joint)] * cut.post;
      INFO("loop " << loop.name);
      CHECK((closing.matrix() - fresh.oMi[static_cast<std::size_t>(loop.child_link)].matrix()).norm() < 1e-12);
    }
    std::map<std::string, double> byName;
    for (const auto& jt : m.joints)
      if (jt.var_theta >= 0) byName[jt.name] = q[jt.var_theta];
    out.q.push_back(byName);
  }
  return out;
}

}  // namespace

TEST_CASE("A loop on a loop solved first: each joint placed once in its final place, the same solution as in tree order")
{
  const Solved inverted = solveSteps(true);
  const Solved natural = solveSteps(false);
  REQUIRE(inverted.q.size() == natural.q.size());
  for (std::size_t k = 0; k < inverted.q.size(); ++k)
    for (const auto& [name, value] : inverted.q[k]) {
      INFO("step " << k + 1 << " joint " << name);
      CHECK(std::abs(value - natural.q[k].at(name)) < 1e-12);
    }
}
