#pragma once
// The analysis task over a Model: which joint variables are driven (prescribed motion, the
// thesis's "inputs"), and what follows from that choice: the unknown variables (the passive
// joints of the loops), the groups of loops solved together (loops that share an unknown), their
// column maps, length scales, the placements each group re-places while it closes, and the sign
// tables of the loops' statics. Validated when made; one Model may serve any number of tasks
// (the same four-bar driven from its crank, then from its rocker), and a Data is made for one
// (Model, task) pair.

#include <mixedloop/errors.hpp>
#include <mixedloop/model.hpp>

#include <algorithm>
#include <cstdint>
#include <map>
#include <numeric>
#include <string>
#include <vector>

namespace mixedloop {

/// An idle freedom of a task: a set of links joined to the rest of the mechanism by exactly two
/// passive spherical joints (an S-S rod), which spin about the line through the two ball centres
/// without moving anything else. The loops leave that spin free; the solver holds it (the spin
/// across `joint` stays at its start value: README "Idle freedoms") and carries on.
struct IdleSpin {
  int joint = -1;        ///< the spherical joint across which the spin is held
  int other_joint = -1;  ///< the spherical joint at the rod's other end
  std::vector<int> links;  ///< the links that spin (the rod), in index order
  int column = -1;       ///< position in its group's unknowns of `joint`'s first variable
};

/// Loops that share unknowns are solved together.
template <typename S> struct LoopGroupTpl {
  std::vector<int> loops;
  std::vector<int> unknowns;  ///< variable indices, columns of the group's J_u
  std::vector<int> driven;    ///< variable indices, columns of the group's J_d
  /// Positions in `unknowns` and in `driven` of the first of the three variables of each
  /// spherical joint (consecutive there): they move as one rotation (loop_closure.hpp).
  std::vector<int> unknown_rotations;
  std::vector<int> driven_rotations;
  /// The group's length scale L (the largest of its loops'): rows are (translation / L, rotation)
  /// and prismatic columns are multiplied by L.
  S scale = S(1);
  /// The tree joints whose placements the group's loop equations read and its variables (its
  /// unknowns, its loops' driven variables) move, in tree order: what a Newton evaluation
  /// re-places, with the loops' cut joints (`place_cut`). A loop's equations are relative (its
  /// rows are in its closing link's frame), so the joints above a loop's ancestor need not be
  /// current while it closes: solveLoopClosure places each of them once a step
  /// (ActuationTpl::place_first, `place_after`).
  std::vector<int> place_tree;
  std::vector<int> place_cut;
  /// Tree joints of the group's loops that its variables do not move but a later group's do (so
  /// that their final placement comes after this group): placed once when the group's turn
  /// starts, so that its loops read them in this step's place relative to their ancestors.
  std::vector<int> place_start;
  /// Joints (tree and cut joints, in tree order) whose placement is final once this group is
  /// closed (no later group moves them) and that its Newton evaluations do not place: placed
  /// once after its step.
  std::vector<int> place_after;
  /// unknowns x loops, row-major: the sign of the unknown's joint in each loop (0: not in it).
  std::vector<int> statics_sign;
  /// The tree joints of the group's loops (each once, in tree order), over whose reactions, with
  /// the cut joints', the statics chooses its indeterminate components (dynamics.hpp).
  std::vector<int> loop_tree_joints;
  /// loop_tree_joints x loops, row-major: the joint's sign in each loop (0: not in it).
  std::vector<int> loop_tree_sign;
  /// The group's idle spins: each adds one row to J_u (after the loops' 6 each) that holds it.
  std::vector<IdleSpin> idle_spins;

  int loopRows() const { return 6 * static_cast<int>(loops.size()); }
  int rows() const { return loopRows() + static_cast<int>(idle_spins.size()); }
  int nu() const { return static_cast<int>(unknowns.size()); }
  int nd() const { return static_cast<int>(driven.size()); }
  /// The dimension of the self-stresses of the loops' statics: loop rows beyond the rank of its
  /// system, nu less one per idle spin (the moment about a rod's axis that no joint carries).
  int staticsFreedoms() const { return std::max(loopRows() - nu() + static_cast<int>(idle_spins.size()), 0); }

  template <typename T> LoopGroupTpl<T> cast() const
  {
    return {loops,       unknowns,    driven,       unknown_rotations, driven_rotations,
            T(scale),    place_tree,  place_cut,    place_start,       place_after,
            statics_sign, loop_tree_joints, loop_tree_sign, idle_spins};
  }
};

template <typename S> struct ActuationTpl {
  using Scalar = S;

  std::vector<int> driven_variables;   ///< in variable order
  std::vector<int> unknown_variables;  ///< in variable order
  std::vector<int> driven_index;       ///< per variable: position in driven_variables, or -1
  std::vector<int> unknown_index;      ///< per variable: position in unknown_variables, or -1
  std::vector<LoopGroupTpl<S>> groups;
  std::vector<int> loop_group;  ///< per loop: its group
  /// Tree joints that no group's variables move (on their path from ground only fixed joints and
  /// driven joints of no loop), in tree order: placed once at the start of solveLoopClosure, final.
  std::vector<int> place_first;
  std::uint64_t id = 0;        ///< a new one per makeActuation (kept by copies and cast)
  std::uint64_t model_id = 0;  ///< the Model it was made for

  int nd() const { return static_cast<int>(driven_variables.size()); }
  int nu() const { return static_cast<int>(unknown_variables.size()); }
  bool isDriven(int variable) const { return driven_index[static_cast<std::size_t>(variable)] >= 0; }

  template <typename T> ActuationTpl<T> cast() const
  {
    ActuationTpl<T> a;
    a.driven_variables = driven_variables;
    a.unknown_variables = unknown_variables;
    a.driven_index = driven_index;
    a.unknown_index = unknown_index;
    for (const auto& g : groups) a.groups.push_back(g.template cast<T>());
    a.loop_group = loop_group;
    a.place_first = place_first;
    a.id = id;
    a.model_id = model_id;
    return a;
  }
};

using Actuation = ActuationTpl<double>;
using LoopGroup = LoopGroupTpl<double>;

namespace detail {

inline int indexInList(const std::vector<int>& v, int x)
{
  const auto it = std::find(v.begin(), v.end(), x);
  return it == v.end() ? -1 : static_cast<int>(it - v.begin());
}

/// Driven variables from joint names; throws ModelError(Entity::Driven, i) for entry i.
template <typename S>
std::vector<char> drivenVariables(const ModelTpl<S>& model, const std::vector<std::string>& joints)
{
  std::vector<char> driven(model.variables.size(), 0);
  std::vector<char> joint_driven(model.joints.size(), 0);
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const int index = static_cast<int>(i);
    const int j = model.findJoint(joints[i]);
    if (j < 0) throwModelError(Entity::Driven, index, "unknown joint '" + joints[i] + "'");
    const auto& jt = model.joints[static_cast<std::size_t>(j)];
    if (jt.type == JointType::Fixed)
      throwModelError(Entity::Driven, index, "joint '" + jt.name + "' is fixed and cannot be driven");
    if (joint_driven[static_cast<std::size_t>(j)])
      throwModelError(Entity::Driven, index, "joint '" + jt.name + "' is driven twice");
    joint_driven[static_cast<std::size_t>(j)] = 1;
    for (int v = jt.var_first; v < jt.varEnd(); ++v) driven[static_cast<std::size_t>(v)] = 1;
  }
  return driven;
}

/// Driven and unknown variables; the variables that are neither (not driven and in no loop) are
/// an error naming their joints.
template <typename S>
void classifyVariables(const ModelTpl<S>& model, const std::vector<char>& driven, ActuationTpl<S>& a)
{
  std::vector<char> in_loop(model.variables.size(), 0);
  for (const auto& l : model.loops)
    for (int v : l.variables) in_loop[static_cast<std::size_t>(v)] = 1;
  a.driven_index.assign(model.variables.size(), -1);
  a.unknown_index.assign(model.variables.size(), -1);
  std::vector<int> free_joints;
  for (int v = 0; v < model.nv(); ++v) {
    if (driven[static_cast<std::size_t>(v)]) {
      a.driven_index[static_cast<std::size_t>(v)] = a.nd();
      a.driven_variables.push_back(v);
    } else if (in_loop[static_cast<std::size_t>(v)]) {
      a.unknown_index[static_cast<std::size_t>(v)] = a.nu();
      a.unknown_variables.push_back(v);
    } else {
      const int j = model.variables[static_cast<std::size_t>(v)].joint;
      if (free_joints.empty() || free_joints.back() != j) free_joints.push_back(j);
    }
  }
  if (free_joints.empty()) return;
  std::string names;
  for (int j : free_joints)
    names += (names.empty() ? "'" : ", '") + model.joints[static_cast<std::size_t>(j)].name + "'";
  const bool one = free_joints.size() == 1;
  throwModelError(Entity::Joint, free_joints.front(),
                  (one ? "joint " : "joints ") + names +
                      (one ? " is" : " are") +
                      " neither driven, fixed, nor in a loop, so nothing determines " +
                      (one ? "it" : "them") + ": list " + (one ? "it" : "them") +
                      " in motion.driven or make " + (one ? "it" : "them") + " fixed");
}

/// Groups of loops that share an unknown (union-find), with their columns and scales.
template <typename S> void buildGroups(const ModelTpl<S>& model, ActuationTpl<S>& a)
{
  std::vector<int> parent(model.loops.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x)
      x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  std::map<int, int> owner;  // unknown variable -> first loop using it
  for (int l = 0; l < model.nloops(); ++l)
    for (int v : model.loops[static_cast<std::size_t>(l)].variables) {
      if (a.isDriven(v)) continue;
      auto it = owner.find(v);
      if (it == owner.end())
        owner[v] = l;
      else
        parent[static_cast<std::size_t>(find(l))] = find(it->second);
    }
  a.groups.clear();
  a.loop_group.assign(model.loops.size(), -1);
  std::map<int, int> group_of_root;
  for (int l = 0; l < model.nloops(); ++l) {
    const int r = find(l);
    auto it = group_of_root.find(r);
    if (it == group_of_root.end()) {
      it = group_of_root.emplace(r, static_cast<int>(a.groups.size())).first;
      a.groups.emplace_back();
      a.groups.back().scale = S(0);
    }
    auto& g = a.groups[static_cast<std::size_t>(it->second)];
    const auto& loop = model.loops[static_cast<std::size_t>(l)];
    g.loops.push_back(l);
    g.scale = std::max(g.scale, loop.length_scale);
    a.loop_group[static_cast<std::size_t>(l)] = it->second;
    for (int v : loop.variables) {
      auto& list = a.isDriven(v) ? g.driven : g.unknowns;
      if (std::find(list.begin(), list.end(), v) == list.end()) list.push_back(v);
    }
  }
  const auto rotations = [&](const std::vector<int>& vars, std::vector<int>& out) {
    for (std::size_t i = 0; i < vars.size(); ++i) {
      const Variable& v = model.variables[static_cast<std::size_t>(vars[i])];
      if (v.kind == VariableKind::Rotation && v.index == 0) out.push_back(static_cast<int>(i));
    }
  };
  for (auto& g : a.groups) {
    std::sort(g.unknowns.begin(), g.unknowns.end());
    std::sort(g.driven.begin(), g.driven.end());
    rotations(g.unknowns, g.unknown_rotations);
    rotations(g.driven, g.driven_rotations);
    if (!(g.scale > S(0))) g.scale = S(1);
  }
}

/// What solveLoopClosure places when, so that each joint is placed once a step in its final
/// place and a group's Newton evaluations re-place only what its variables move. A joint's
/// placement depends on the variables on its tree path from ground; a group's evaluations change
/// its unknowns and, piece by piece along a step (continuation), its loops' driven variables.
/// With `last` the last group (in solve order) with one of its variables on the path, the joint
/// is final once that group is closed: placed first (none on its path), by that group's
/// evaluations (a joint its loops read), or after that group's step. A group's loop equations
/// are relative, so what lies above its loops' ancestors may be stale while it closes; only its
/// own loops' joints that it does not move but a later group does must be placed for its step
/// when it starts (place_start).
template <typename S> void buildPlacementLists(const ModelTpl<S>& model, ActuationTpl<S>& a)
{
  const auto nj = model.joints.size();
  const int ng = static_cast<int>(a.groups.size());
  // Per variable, the groups whose evaluations change it (its unknowns and its loops' driven).
  std::vector<std::vector<int>> groups_of_variable(model.variables.size());
  for (int gi = 0; gi < ng; ++gi) {
    for (int var : a.groups[static_cast<std::size_t>(gi)].unknowns) groups_of_variable[static_cast<std::size_t>(var)].push_back(gi);
    for (int var : a.groups[static_cast<std::size_t>(gi)].driven) groups_of_variable[static_cast<std::size_t>(var)].push_back(gi);
  }
  const auto parentJoint = [&](int joint) {
    return model.links[static_cast<std::size_t>(model.joints[static_cast<std::size_t>(joint)].parent)].tree_joint;
  };
  // last[j]: the last group with a variable on j's path (-1: none). moves[g][j]: whether g has one.
  std::vector<int> last(nj, -1);
  std::vector<std::vector<char>> moves(static_cast<std::size_t>(ng), std::vector<char>(nj, 0));
  const auto inherit = [&](int j) {
    const auto ju = static_cast<std::size_t>(j);
    const int p = parentJoint(j);
    if (p >= 0) {
      last[ju] = last[static_cast<std::size_t>(p)];
      for (auto& m : moves) m[ju] = m[static_cast<std::size_t>(p)];
    }
    const auto& jt = model.joints[ju];
    for (int var = jt.var_first; var < jt.varEnd(); ++var)
      for (int gi : groups_of_variable[static_cast<std::size_t>(var)]) {
        last[ju] = std::max(last[ju], gi);
        moves[static_cast<std::size_t>(gi)][ju] = 1;
      }
  };
  for (int tj : model.tree_order) inherit(tj);
  for (const auto& loop : model.loops) inherit(loop.cut_joint);
  // What each group's loops read (tree paths to both ends) and their own tree joints.
  std::vector<std::vector<char>> reads(static_cast<std::size_t>(ng), std::vector<char>(nj, 0));
  std::vector<std::vector<char>> own(static_cast<std::size_t>(ng), std::vector<char>(nj, 0));
  for (int gi = 0; gi < ng; ++gi) {
    auto& g = a.groups[static_cast<std::size_t>(gi)];
    for (int l : g.loops) {
      const auto& loop = model.loops[static_cast<std::size_t>(l)];
      for (int tj : loop.placed_tree_joints) reads[static_cast<std::size_t>(gi)][static_cast<std::size_t>(tj)] = 1;
      for (int j : loop.joints)
        if (j != loop.cut_joint) own[static_cast<std::size_t>(gi)][static_cast<std::size_t>(j)] = 1;
      g.place_cut.push_back(loop.cut_joint);
    }
  }
  const auto placedByNewton = [&](int gi, int j) {  // a tree joint group gi's evaluations re-place
    return reads[static_cast<std::size_t>(gi)][static_cast<std::size_t>(j)] && moves[static_cast<std::size_t>(gi)][static_cast<std::size_t>(j)];
  };
  // Every joint (tree order: a parent before its children; the cut joints after the tree).
  std::vector<int> order = model.tree_order;
  for (const auto& loop : model.loops) order.push_back(loop.cut_joint);
  for (int j : order) {
    const auto ju = static_cast<std::size_t>(j);
    const auto& jt = model.joints[ju];
    if (jt.cut) {  // placed by its own group's evaluations; again only if a later group moves it
      if (last[ju] > a.loop_group[static_cast<std::size_t>(jt.loop)])
        a.groups[static_cast<std::size_t>(last[ju])].place_after.push_back(j);
      continue;
    }
    for (int gi = 0; gi < ng; ++gi) {
      auto& g = a.groups[static_cast<std::size_t>(gi)];
      if (placedByNewton(gi, j)) g.place_tree.push_back(j);
      if (own[static_cast<std::size_t>(gi)][ju] && !moves[static_cast<std::size_t>(gi)][ju] && last[ju] > gi)
        g.place_start.push_back(j);
    }
    if (last[ju] < 0)
      a.place_first.push_back(j);
    else if (!placedByNewton(last[ju], j))
      a.groups[static_cast<std::size_t>(last[ju])].place_after.push_back(j);
  }
}

/// Per group: the sign of every unknown's joint in every loop of the group, and the tree joints
/// of its loops with their signs.
template <typename S> void buildStaticsSigns(const ModelTpl<S>& model, ActuationTpl<S>& a)
{
  for (auto& g : a.groups) {
    const int nu = g.nu();
    const int nl = static_cast<int>(g.loops.size());
    const auto signsOf = [&](int joint, int* row) {
      bool any = false;
      for (const auto& [loop, sign] : model.joints[static_cast<std::size_t>(joint)].loops)
        for (int li = 0; li < nl; ++li)
          if (g.loops[static_cast<std::size_t>(li)] == loop) {
            row[li] = sign;
            any = true;
          }
      return any;
    };
    g.statics_sign.assign(static_cast<std::size_t>(nu * nl), 0);
    for (int u = 0; u < nu; ++u) {
      const int joint = model.variables[static_cast<std::size_t>(g.unknowns[static_cast<std::size_t>(u)])].joint;
      signsOf(joint, g.statics_sign.data() + static_cast<std::size_t>(u * nl));
    }
    g.loop_tree_joints.clear();
    g.loop_tree_sign.clear();
    std::vector<int> row(static_cast<std::size_t>(nl));
    for (int tj : model.tree_order) {
      std::fill(row.begin(), row.end(), 0);
      if (!signsOf(tj, row.data())) continue;
      g.loop_tree_joints.push_back(tj);
      g.loop_tree_sign.insert(g.loop_tree_sign.end(), row.begin(), row.end());
    }
  }
}

/// The idle spins of the task (IdleSpin), found from the topology: the links are split into the
/// parts that remain joined when the passive spherical joints are taken away; a part without the
/// ground that is bounded by exactly two of them spins about the line through their centres
/// without moving anything else. Each is added to the group of its joints' loops.
template <typename S> void findIdleSpins(const ModelTpl<S>& model, ActuationTpl<S>& a)
{
  const auto nl = model.links.size();
  const auto passiveSpherical = [&](const JointTpl<S>& j) {
    return j.type == JointType::Spherical && !a.isDriven(j.var_first);
  };
  std::vector<int> part(nl, -1);
  int parts = 0;
  for (std::size_t start = 0; start < nl; ++start) {  // flood fill over the other joints
    if (part[start] >= 0) continue;
    std::vector<int> stack{static_cast<int>(start)};
    part[start] = parts;
    while (!stack.empty()) {
      const auto& link = model.links[static_cast<std::size_t>(stack.back())];
      stack.pop_back();
      for (const auto* list : {&link.child_joints, &link.parent_joints})
        for (int ji : *list) {
          const auto& j = model.joints[static_cast<std::size_t>(ji)];
          if (passiveSpherical(j)) continue;
          for (int other : {j.parent, j.child})
            if (part[static_cast<std::size_t>(other)] < 0) {
              part[static_cast<std::size_t>(other)] = parts;
              stack.push_back(other);
            }
        }
    }
    ++parts;
  }
  std::vector<std::vector<int>> bounds(static_cast<std::size_t>(parts));
  for (int ji = 0; ji < model.njoints(); ++ji) {
    const auto& j = model.joints[static_cast<std::size_t>(ji)];
    const int pp = part[static_cast<std::size_t>(j.parent)], pc = part[static_cast<std::size_t>(j.child)];
    if (!passiveSpherical(j) || pp == pc) continue;
    bounds[static_cast<std::size_t>(pp)].push_back(ji);
    bounds[static_cast<std::size_t>(pc)].push_back(ji);
  }
  for (int p = 0; p < parts; ++p) {
    const auto& b = bounds[static_cast<std::size_t>(p)];
    if (p == part[0] || b.size() != 2) continue;
    IdleSpin spin;
    spin.joint = b[0];
    spin.other_joint = b[1];
    for (std::size_t l = 0; l < nl; ++l)
      if (part[l] == p) spin.links.push_back(static_cast<int>(l));
    const auto& j = model.joints[static_cast<std::size_t>(spin.joint)];
    if (j.loops.empty()) continue;  // in no loop: classifyVariables has refused it
    auto& g = a.groups[static_cast<std::size_t>(a.loop_group[static_cast<std::size_t>(j.loops.front().first)])];
    spin.column = indexInList(g.unknowns, j.var_first);
    g.idle_spins.push_back(std::move(spin));
  }
}

}  // namespace detail

/// The task in which the variables of `driven_joints` (every variable of each: both of a
/// cylindrical joint) are driven and the passive variables of the loops are the unknowns.
/// Throws ModelError: Entity::Driven with the entry's index for an unknown, fixed or twice-listed
/// joint; Entity::Joint with the joint's index when joints are neither driven, fixed, nor in a
/// loop (the message names them all). Whether the loops then determine the unknowns is the
/// mobility check (mobility.hpp), which needs a configuration.
template <typename S>
ActuationTpl<S> makeActuation(const ModelTpl<S>& model, const std::vector<std::string>& driven_joints)
{
  ActuationTpl<S> a;
  detail::classifyVariables(model, detail::drivenVariables(model, driven_joints), a);
  detail::buildGroups(model, a);
  detail::findIdleSpins(model, a);
  detail::buildPlacementLists(model, a);
  detail::buildStaticsSigns(model, a);
  a.id = detail::newObjectId();
  a.model_id = model.id;
  return a;
}

}  // namespace mixedloop
