#pragma once
// The topology of a Model, computed once by ModelBuilderTpl::build (DESIGN.md section 2): the
// spanning tree from ground (a link's tree joint is the first joint, in file order, that names it
// as child; every other joint is a cut joint), the joint variables, the loop of every cut joint
// with its joints and signs, and the facts derived from them that the algorithms read.

#include <mixedloop/errors.hpp>
#include <mixedloop/model.hpp>

#include <algorithm>
#include <cstddef>
#include <set>
#include <string>
#include <vector>

namespace mixedloop {
namespace detail {

/// Tree joints, cut joints, link depths and tree order. Throws ModelError naming the links that
/// the tree joints do not connect to ground.
template <typename S> void buildTree(ModelTpl<S>& m)
{
  for (int j = 0; j < m.njoints(); ++j) {
    auto& jt = m.joints[static_cast<std::size_t>(j)];
    auto& child = m.links[static_cast<std::size_t>(jt.child)];
    if (jt.child == 0 || child.tree_joint >= 0)
      jt.cut = true;
    else
      child.tree_joint = j;
  }
  // Depth by walking to ground; links that never get there are reported together.
  std::vector<int> depth(m.links.size(), -1);
  depth[0] = 0;
  std::vector<std::string> lost;
  for (int l = 1; l < m.nlinks(); ++l) {
    std::vector<int> path;
    int cur = l;
    std::set<int> seen;
    while (cur != 0 && depth[static_cast<std::size_t>(cur)] < 0 && !seen.count(cur)) {
      seen.insert(cur);
      path.push_back(cur);
      const int tj = m.links[static_cast<std::size_t>(cur)].tree_joint;
      if (tj < 0) break;
      cur = m.joints[static_cast<std::size_t>(tj)].parent;
    }
    const bool reached = cur == 0 || (depth[static_cast<std::size_t>(cur)] >= 0 && !seen.count(cur));
    if (!reached) {
      lost.push_back(m.links[static_cast<std::size_t>(l)].name);
      continue;
    }
    int d = depth[static_cast<std::size_t>(cur)];
    for (auto it = path.rbegin(); it != path.rend(); ++it) depth[static_cast<std::size_t>(*it)] = ++d;
  }
  if (!lost.empty()) {
    std::string names;
    for (const auto& n : lost) names += (names.empty() ? "'" : ", '") + n + "'";
    throwModelError(Entity::Link, m.findLink(lost.front()) - 1,
                    "not connected to ground through the joint tree: " + names);
  }
  for (int l = 0; l < m.nlinks(); ++l) m.links[static_cast<std::size_t>(l)].depth = depth[static_cast<std::size_t>(l)];
  m.tree_order.clear();
  for (int j = 0; j < m.njoints(); ++j)
    if (!m.joints[static_cast<std::size_t>(j)].cut) m.tree_order.push_back(j);
  std::stable_sort(m.tree_order.begin(), m.tree_order.end(), [&](int a, int b) {
    return m.links[static_cast<std::size_t>(m.joints[static_cast<std::size_t>(a)].child)].depth <
           m.links[static_cast<std::size_t>(m.joints[static_cast<std::size_t>(b)].child)].depth;
  });
}

/// The child and parent joints of every link.
template <typename S> void buildLinkJoints(ModelTpl<S>& m)
{
  for (auto& l : m.links) {
    l.child_joints.clear();
    l.parent_joints.clear();
  }
  for (int j = 0; j < m.njoints(); ++j) {
    const auto& jt = m.joints[static_cast<std::size_t>(j)];
    m.links[static_cast<std::size_t>(jt.child)].child_joints.push_back(j);
    m.links[static_cast<std::size_t>(jt.parent)].parent_joints.push_back(j);
  }
}

/// The tree joints from ground to `link`, in that order.
template <typename S> std::vector<int> pathFromGround(const ModelTpl<S>& m, int link)
{
  std::vector<int> path;
  path.reserve(static_cast<std::size_t>(m.links[static_cast<std::size_t>(link)].depth));
  forEachSupportingJoint(m, link, [&](int tj) { path.push_back(tj); });
  std::reverse(path.begin(), path.end());
  return path;
}

/// The variables of every joint, in joint order, each joint's consecutive: an angle and / or a
/// distance of a one-axis joint, two angles of a universal joint, a rotation vector's three
/// components of a spherical joint.
template <typename S> void buildVariables(ModelTpl<S>& m)
{
  m.variables.clear();
  for (int j = 0; j < m.njoints(); ++j) {
    auto& jt = m.joints[static_cast<std::size_t>(j)];
    jt.var_theta = jt.var_s = -1;
    jt.var_first = m.nv();
    const auto add = [&](VariableKind kind) {
      m.variables.push_back(Variable{j, kind, m.nv() - jt.var_first});
      return m.nv() - 1;
    };
    switch (jt.type) {
      case JointType::Revolute: jt.var_theta = add(VariableKind::Theta); break;
      case JointType::Prismatic: jt.var_s = add(VariableKind::S); break;
      case JointType::Cylindrical:
        jt.var_theta = add(VariableKind::Theta);
        jt.var_s = add(VariableKind::S);
        break;
      case JointType::Universal:
        add(VariableKind::Theta);
        add(VariableKind::Theta);
        break;
      case JointType::Spherical:
        for (int k = 0; k < 3; ++k) add(VariableKind::Rotation);
        break;
      case JointType::Fixed: break;
    }
    jt.var_count = m.nv() - jt.var_first;
    if (jt.var_count == 0) jt.var_first = -1;
  }
}

/// The loop's size: the largest distance of its joint origins (at q = 0) from their centroid. It
/// depends on the mechanism, not on where the link frames are put (DH or URDF style).
template <typename S>
S loopLengthScale(const ModelTpl<S>& m, const LoopTpl<S>& loop, const std::vector<Vector3Tpl<S>>& origins)
{
  S sum = S(0);
  Vector3Tpl<S> centroid = Vector3Tpl<S>::Zero();
  for (int ji : loop.joints) {
    const auto& jt = m.joints[static_cast<std::size_t>(ji)];
    sum += jt.pre.translation().norm() + jt.post.translation().norm();
    centroid += origins[static_cast<std::size_t>(ji)];
  }
  centroid /= S(loop.joints.size());
  S size = S(0);
  for (int ji : loop.joints) size = std::max(size, (origins[static_cast<std::size_t>(ji)] - centroid).norm());
  const S mean = sum / S(loop.joints.size());
  return size > S(1e-9) * mean && size > S(0) ? size : (mean > S(0) ? mean : S(1));
}

/// The loop of every cut joint: its joints and signs, variables, placements read, length scale;
/// and, per joint, the loops through it.
template <typename S> void buildLoops(ModelTpl<S>& m)
{
  m.loops.clear();
  std::vector<int> tree_position(m.joints.size(), -1);
  for (std::size_t i = 0; i < m.tree_order.size(); ++i)
    tree_position[static_cast<std::size_t>(m.tree_order[i])] = static_cast<int>(i);
  for (auto& j : m.joints) j.loops.clear();
  // Joint origins (the joint frame fixed in the parent) at q = 0, for the loops' length scales.
  std::vector<TransformTpl<S>> oMi(m.links.size(), TransformTpl<S>::Identity());
  for (int ji : m.tree_order) {
    const auto& jt = m.joints[static_cast<std::size_t>(ji)];
    oMi[static_cast<std::size_t>(jt.child)] = oMi[static_cast<std::size_t>(jt.parent)] * jt.pre * jt.post;
  }
  std::vector<Vector3Tpl<S>> origins(m.joints.size());
  for (std::size_t ji = 0; ji < m.joints.size(); ++ji)
    origins[ji] = oMi[static_cast<std::size_t>(m.joints[ji].parent)] * m.joints[ji].pre.translation();
  for (int c = 0; c < m.njoints(); ++c) {
    auto& cj = m.joints[static_cast<std::size_t>(c)];
    if (!cj.cut) continue;
    LoopTpl<S> loop;
    loop.name = cj.name;
    loop.cut_joint = c;
    loop.parent_link = cj.parent;
    loop.child_link = cj.child;
    const std::vector<int> pp = pathFromGround(m, cj.parent);
    const std::vector<int> pk = pathFromGround(m, cj.child);
    std::size_t common = 0;
    while (common < pp.size() && common < pk.size() && pp[common] == pk[common]) ++common;
    loop.ancestor = common == 0 ? 0 : m.joints[static_cast<std::size_t>(pp[common - 1])].child;
    for (std::size_t i = common; i < pk.size(); ++i) {
      loop.joints.push_back(pk[i]);
      loop.signs.push_back(-1);
    }
    for (std::size_t i = common; i < pp.size(); ++i) {
      loop.joints.push_back(pp[i]);
      loop.signs.push_back(+1);
    }
    loop.joints.push_back(c);
    loop.signs.push_back(+1);
    for (std::size_t i = 0; i < loop.joints.size(); ++i) {
      const auto& jt = m.joints[static_cast<std::size_t>(loop.joints[i])];
      for (int v = jt.var_first; v < jt.varEnd(); ++v) {
        loop.variables.push_back(v);
        loop.variable_signs.push_back(loop.signs[i]);
      }
    }
    // Both paths (their common part once), in tree order.
    loop.placed_tree_joints = pp;
    loop.placed_tree_joints.insert(loop.placed_tree_joints.end(), pk.begin() + static_cast<std::ptrdiff_t>(common), pk.end());
    std::sort(loop.placed_tree_joints.begin(), loop.placed_tree_joints.end(), [&](int a, int b) {
      return tree_position[static_cast<std::size_t>(a)] < tree_position[static_cast<std::size_t>(b)];
    });
    loop.length_scale = loopLengthScale(m, loop, origins);
    loop.cut_point = cj.post.inverse().translation();
    const int l = static_cast<int>(m.loops.size());
    cj.loop = l;
    for (std::size_t i = 0; i < loop.joints.size(); ++i)
      m.joints[static_cast<std::size_t>(loop.joints[i])].loops.emplace_back(l, loop.signs[i]);
    m.loops.push_back(std::move(loop));
  }
}

}  // namespace detail
}  // namespace mixedloop
