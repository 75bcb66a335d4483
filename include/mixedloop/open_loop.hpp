#pragma once
// The open-loop equivalent of a mixed-loop robot: the "conventional open-loop robot" with which
// the thesis (Kulkarni 1985, "Present Study") sets out to compare the mixed-loop robot. It is the
// serial robot (a tree) that performs the same motion of the same links with a motor at every
// joint, and none of the loop's own links:
//
// - the cut joints are removed (every loop is opened where the project's topology opens it:
//   the spanning tree of DESIGN.md section 2, whose tree joints are the first in file order);
// - a link is a *loop link* when its tree joint lies on a loop, or when it is welded (a fixed tree
//   joint) to a loop link: the links that exist to close a loop (a parallelogram's crank and rod,
//   the thesis's link 10);
// - a loop link is dropped, with its mass, when neither it nor any link it carries in the tree is
//   needed: every link that is not a loop link is needed, and so is a loop link that carries a
//   load (or is named in `keep_links`). What the loop carried (the outboard links, their loads) is
//   kept where it was; points of interest have no mass and no force and do not count, so that
//   observing a point never changes the robot compared;
// - every moving joint of the kept links is driven, with the mixed-loop run's q, qd, qdd (the
//   joints that the loop drove are actuated directly).
//
// Because the kept links are placed by the same tree joints at the same values, their placements,
// twists and accelerations are those of the mixed-loop run: only the loops' links and the way the
// joints are driven differ.
//
// Which actuators correspond (actuatorCorrespondence): a joint driven in both robots is its own
// counterpart; the other actuators of either robot are compared by loop: the mixed-loop robot's
// actuators that drive a set of connected loops (cut joints, joints of dropped links) against the
// open-loop robot's actuators at those loops' former unknowns (one-to-one for a parallelogram
// driven from the base: the base crank's motor against the elbow's).

#include <mixedloop/actuation.hpp>
#include <mixedloop/dynamics.hpp>
#include <mixedloop/errors.hpp>
#include <mixedloop/model_builder.hpp>

#include <algorithm>
#include <numeric>
#include <string>
#include <vector>

namespace mixedloop {

/// The open-loop equivalent of a Model (and its loads), with the maps between the two robots.
template <typename S> struct OpenLoopEquivalentTpl {
  ModelTpl<S> model;               ///< the open-loop robot: the kept links and tree joints, no loop
  ActuationTpl<S> task;            ///< every moving joint of `model` driven
  std::vector<LoadTpl<S>> loads;   ///< the mixed-loop loads, on the links of `model`
  std::vector<int> link_of;        ///< per link of `model`: the mixed-loop link (0: ground)
  std::vector<int> joint_of;       ///< per joint of `model`: the mixed-loop joint
  std::vector<int> variable_of;    ///< per variable of `model`: the mixed-loop variable
  std::vector<int> link_in;        ///< per mixed-loop link: its index in `model`, or -1 (dropped)
  std::vector<int> joint_in;       ///< per mixed-loop joint: its index in `model`, or -1
  std::vector<int> variable_in;    ///< per mixed-loop variable: its index in `model`, or -1
  std::vector<int> dropped_links;  ///< mixed-loop links dropped (loop links that carry nothing)
  std::vector<int> dropped_joints; ///< mixed-loop joints dropped: the cut joints and the tree joints of dropped links
  S dropped_mass = S(0);           ///< the mass of the dropped links
};

using OpenLoopEquivalent = OpenLoopEquivalentTpl<double>;

/// Builds the open-loop equivalent of `model` carrying `loads` (the definition is at the top of
/// this file). `keep_links` names loop links to keep although they carry nothing (with the tree
/// path to them); an unknown name throws ModelError(Entity::Link, -1, ...). Loads are checked
/// as checkLoads does.
template <typename S>
OpenLoopEquivalentTpl<S> makeOpenLoopEquivalent(const ModelTpl<S>& model, const std::vector<LoadTpl<S>>& loads,
                                                const std::vector<std::string>& keep_links = {})
{
  checkLoads(model, loads);
  const auto nl = static_cast<std::size_t>(model.nlinks());
  std::vector<char> loop_link(nl, 0), kept(nl, 0);
  for (int ji : model.tree_order) {  // parents before children
    const auto& j = model.joints[static_cast<std::size_t>(ji)];
    const auto c = static_cast<std::size_t>(j.child);
    loop_link[c] = !j.loops.empty() || (j.type == JointType::Fixed && loop_link[static_cast<std::size_t>(j.parent)]);
  }
  kept[0] = 1;
  for (std::size_t l = 1; l < nl; ++l) kept[l] = !loop_link[l];
  for (const auto& load : loads) kept[static_cast<std::size_t>(load.link)] = 1;
  for (const auto& name : keep_links) {
    const int l = model.findLink(name);
    if (l < 0) detail::throwModelError(Entity::Link, -1, "no link '" + name + "' to keep in the open-loop equivalent");
    kept[static_cast<std::size_t>(l)] = 1;
  }
  for (auto it = model.tree_order.rbegin(); it != model.tree_order.rend(); ++it) {  // children first
    const auto& j = model.joints[static_cast<std::size_t>(*it)];
    if (kept[static_cast<std::size_t>(j.child)]) kept[static_cast<std::size_t>(j.parent)] = 1;
  }

  OpenLoopEquivalentTpl<S> eq;
  ModelBuilderTpl<S> builder(model.links[0].name);
  builder.setName(model.name);
  builder.setGravity(model.gravity);
  eq.link_in.assign(nl, -1);
  eq.link_in[0] = 0;
  eq.link_of.push_back(0);
  for (std::size_t l = 1; l < nl; ++l) {
    const auto& link = model.links[l];
    if (!kept[l]) {
      eq.dropped_links.push_back(static_cast<int>(l));
      eq.dropped_mass += link.inertia.mass;
      continue;
    }
    eq.link_in[l] = builder.addLink(link.name, link.inertia);
    eq.link_of.push_back(static_cast<int>(l));
  }
  eq.joint_in.assign(model.joints.size(), -1);
  std::vector<std::string> driven;
  for (int ji = 0; ji < model.njoints(); ++ji) {
    const auto& j = model.joints[static_cast<std::size_t>(ji)];
    if (j.cut || !kept[static_cast<std::size_t>(j.child)]) {
      eq.dropped_joints.push_back(ji);
      continue;
    }
    eq.joint_in[static_cast<std::size_t>(ji)] =
        builder.addJoint(j.name, j.type, model.links[static_cast<std::size_t>(j.parent)].name,
                         model.links[static_cast<std::size_t>(j.child)].name, j.pre, j.post, j.axis2);
    eq.joint_of.push_back(ji);
    if (j.type != JointType::Fixed) driven.push_back(j.name);
  }
  eq.model = builder.build();
  eq.task = makeActuation(eq.model, driven);
  eq.variable_in.assign(model.variables.size(), -1);
  for (int v = 0; v < eq.model.nv(); ++v) {
    const Variable& var = eq.model.variables[static_cast<std::size_t>(v)];
    const auto& mj = model.joints[static_cast<std::size_t>(eq.joint_of[static_cast<std::size_t>(var.joint)])];
    const int original = mj.var_first + var.index;
    eq.variable_of.push_back(original);
    eq.variable_in[static_cast<std::size_t>(original)] = v;
  }
  for (auto load : loads) {
    load.link = eq.link_in[static_cast<std::size_t>(load.link)];
    eq.loads.push_back(load);
  }
  return eq;
}

/// The open-loop robot's state from the mixed-loop robot's: the entries of its variables.
/// Throws std::invalid_argument for vectors of the wrong sizes. Allocates nothing.
template <typename S, typename VecIn, typename VecOut>
void openLoopState(const OpenLoopEquivalentTpl<S>& eq, const Eigen::MatrixBase<VecIn>& mixed,
                   Eigen::MatrixBase<VecOut>& open)
{
  detail::checkSize("openLoopState", "the mixed-loop vector", mixed.size(),
                    static_cast<long long>(eq.variable_in.size()));
  detail::checkSize("openLoopState", "the open-loop vector", open.size(), eq.model.nv());
  for (int v = 0; v < eq.model.nv(); ++v) open[v] = mixed[eq.variable_of[static_cast<std::size_t>(v)]];
}

/// How the actuators of the two robots correspond. Variables are the mixed-loop Model's.
struct ActuatorCorrespondence {
  /// A set of loops connected through shared joints, with the actuators of each robot that are
  /// not shared: the mixed-loop robot's (driven there, absent or passive in the open-loop robot)
  /// and the open-loop robot's (unknowns of these loops in the mixed-loop robot).
  struct LoopSet {
    std::vector<int> loops;
    std::vector<int> mixed;  ///< mixed-loop variables
    std::vector<int> open;   ///< mixed-loop variables driven in the open-loop robot
  };
  /// Every actuator of either robot, in variable order: -1 where the same joint is driven in both
  /// robots (its own counterpart), else the index of its LoopSet.
  std::vector<int> variables;
  std::vector<int> loop_set;
  std::vector<char> mixed;  ///< per entry of `variables`: driven in the mixed-loop robot
  std::vector<char> open;   ///< per entry: driven in the open-loop robot
  std::vector<LoopSet> loop_sets;
};

/// The correspondence of the actuators of the mixed-loop robot (`model`, `task`) and of its
/// open-loop equivalent `eq` (made from `model`).
template <typename S>
ActuatorCorrespondence actuatorCorrespondence(const ModelTpl<S>& model, const ActuationTpl<S>& task,
                                              const OpenLoopEquivalentTpl<S>& eq)
{
  if (task.model_id != model.id)
    detail::throwInvalidArgument("actuatorCorrespondence", "the task was made for another Model");
  detail::checkSize("actuatorCorrespondence", "the equivalent's variable map",
                    static_cast<long long>(eq.variable_in.size()), model.nv());
  // Loops connected through a shared joint, by union-find.
  std::vector<int> parent(model.loops.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)];
    return x;
  };
  for (const auto& j : model.joints)
    for (std::size_t i = 1; i < j.loops.size(); ++i)
      parent[static_cast<std::size_t>(find(j.loops[i].first))] = find(j.loops[0].first);
  ActuatorCorrespondence c;
  std::vector<int> set_of_root(model.loops.size(), -1);
  for (int l = 0; l < model.nloops(); ++l) {
    const int r = find(l);
    if (set_of_root[static_cast<std::size_t>(r)] < 0) {
      set_of_root[static_cast<std::size_t>(r)] = static_cast<int>(c.loop_sets.size());
      c.loop_sets.emplace_back();
    }
    c.loop_sets[static_cast<std::size_t>(set_of_root[static_cast<std::size_t>(r)])].loops.push_back(l);
  }
  for (int v = 0; v < model.nv(); ++v) {
    const bool in_mixed = task.isDriven(v);
    const bool in_open = eq.variable_in[static_cast<std::size_t>(v)] >= 0;
    if (!in_mixed && !in_open) continue;
    int set = -1;
    if (in_mixed != in_open) {
      const auto& j = model.joints[static_cast<std::size_t>(model.variables[static_cast<std::size_t>(v)].joint)];
      // A dropped driven joint, or a former unknown, is on a loop (DESIGN.md: a joint neither
      // driven, fixed nor in a loop is refused by the task).
      if (j.loops.empty())
        detail::throwInvalidArgument("actuatorCorrespondence", "an actuator of one robot only is on no loop "
                                                               "(the equivalent was made for another Model?)");
      set = set_of_root[static_cast<std::size_t>(find(j.loops.front().first))];
      auto& ls = c.loop_sets[static_cast<std::size_t>(set)];
      (in_mixed ? ls.mixed : ls.open).push_back(v);
    }
    c.variables.push_back(v);
    c.loop_set.push_back(set);
    c.mixed.push_back(in_mixed);
    c.open.push_back(in_open);
  }
  return c;
}

}  // namespace mixedloop
