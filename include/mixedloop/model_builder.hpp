#pragma once
// Builds and validates a Model: names, placements, the spanning tree from ground, cut joints and
// their loops, driven and unknown variables, loop groups. Every check on the description happens
// here, before any step is run; a failure throws ModelError naming the element.

#include <mixedloop/errors.hpp>
#include <mixedloop/model.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <utility>

namespace mixedloop {

/// Placement by Denavit-Hartenberg parameters, thesis eq. 1:
/// A = Rz(theta) Tz(s) Tx(a) Rx(alpha), with the joint variable added to theta (revolute), to s
/// (prismatic) or to both (cylindrical); `theta` and `s` are the constant offsets.
/// Returns (pre, post) with A = pre * Motion(q) * post.
template <typename S>
std::pair<TransformTpl<S>, TransformTpl<S>> dhPlacement(S a, S alpha, S theta, S s)
{
  TransformTpl<S> pre = spatial::rotZ(theta);
  pre.translation() = Vector3Tpl<S>(S(0), S(0), s);
  TransformTpl<S> post = spatial::rotX(alpha);
  post.translation() = Vector3Tpl<S>(a, S(0), S(0));
  return {pre, post};
}

/// Placement by origin and axis (URDF convention):
/// parent_T_child = origin * Motion(axis, q) * child_origin^-1, with `axis` in the joint frame.
/// Returns (pre, post) with pre = origin R(axis), post = R(axis)^T child_origin^-1, where R(axis)
/// turns z onto the axis. Throws std::invalid_argument for a zero or non-finite axis.
template <typename S>
std::pair<TransformTpl<S>, TransformTpl<S>> originAxisPlacement(
    const TransformTpl<S>& origin, const Vector3Tpl<S>& axis,
    const TransformTpl<S>& child_origin = TransformTpl<S>::Identity())
{
  const S n = axis.norm();
  if (!(n > S(0)) || !std::isfinite(n))
    throw std::invalid_argument("axis must be a non-zero finite vector");
  TransformTpl<S> r = TransformTpl<S>::Identity();
  r.linear() = spatial::rotationZTo<S>(axis / n);
  return {origin * r, r.inverse() * child_origin.inverse()};
}

/// Transform from a translation and roll-pitch-yaw angles (radians).
template <typename S> TransformTpl<S> xyzRpy(const Vector3Tpl<S>& xyz, const Vector3Tpl<S>& rpy)
{
  TransformTpl<S> t = TransformTpl<S>::Identity();
  t.linear() = spatial::rpy(rpy.x(), rpy.y(), rpy.z());
  t.translation() = xyz;
  return t;
}

template <typename S> class ModelBuilderTpl {
 public:
  /// The fixed link is named `ground_name` and has index 0.
  explicit ModelBuilderTpl(std::string ground_name = "ground")
  {
    model_.links.push_back(LinkTpl<S>{std::move(ground_name), {}, -1, 0});
  }

  void setName(std::string n) { model_.name = std::move(n); }
  void setGravity(const Vector3Tpl<S>& g) { model_.gravity = g; }

  /// Adds a link; throws on a duplicate name, negative mass, non-symmetric or indefinite inertia.
  int addLink(const std::string& name, const InertiaTpl<S>& inertia = {})
  {
    const int index = static_cast<int>(model_.links.size()) - 1;  // in the order added
    if (name.empty()) detail::throwModelError(Entity::Link, index, "link name is empty");
    if (model_.findLink(name) >= 0)
      detail::throwModelError(Entity::Link, index, "duplicate link name '" + name + "'");
    checkInertia(name, index, inertia);
    model_.links.push_back(LinkTpl<S>{name, inertia, -1, 0});
    return static_cast<int>(model_.links.size()) - 1;
  }

  /// Adds a joint between two links added before; returns its index.
  int addJoint(const std::string& name, JointType type, const std::string& parent,
               const std::string& child, const TransformTpl<S>& pre, const TransformTpl<S>& post)
  {
    const int index = static_cast<int>(model_.joints.size());
    if (name.empty()) detail::throwModelError(Entity::Joint, index, "joint name is empty");
    if (model_.findJoint(name) >= 0)
      detail::throwModelError(Entity::Joint, index, "duplicate joint name '" + name + "'");
    const int p = model_.findLink(parent);
    const int c = model_.findLink(child);
    if (p < 0)
      detail::throwModelError(Entity::Joint, index,
                              "joint '" + name + "': unknown parent link '" + parent + "'");
    if (c < 0)
      detail::throwModelError(Entity::Joint, index,
                              "joint '" + name + "': unknown child link '" + child + "'");
    if (p == c)
      detail::throwModelError(Entity::Joint, index,
                              "joint '" + name + "' connects link '" + parent + "' to itself");
    if (!pre.matrix().allFinite() || !post.matrix().allFinite())
      detail::throwModelError(Entity::Joint, index,
                              "joint '" + name + "': placement is not finite");
    JointTpl<S> j;
    j.name = name;
    j.type = type;
    j.parent = p;
    j.child = c;
    j.pre = pre;
    j.post = post;
    model_.joints.push_back(j);
    return index;
  }

  /// Marks a joint as driven (prescribed motion). Throws for an unknown, fixed or twice-driven
  /// joint; `index` is the position of the entry in the caller's list of driven joints.
  void setDriven(const std::string& joint, int index = -1)
  {
    const int j = model_.findJoint(joint);
    if (j < 0) detail::throwModelError(Entity::Joint, index, "unknown joint '" + joint + "'");
    auto& jt = model_.joints[static_cast<std::size_t>(j)];
    if (jt.type == JointType::Fixed)
      detail::throwModelError(Entity::Joint, index,
                              "joint '" + joint + "' is fixed and cannot be driven");
    if (jt.driven)
      detail::throwModelError(Entity::Joint, index, "joint '" + joint + "' is driven twice");
    jt.driven = true;
  }

  int addPoint(const std::string& name, const std::string& link, const Vector3Tpl<S>& position)
  {
    const int index = static_cast<int>(model_.points.size());
    if (name.empty()) detail::throwModelError(Entity::Point, index, "point name is empty");
    for (const auto& p : model_.points)
      if (p.name == name)
        detail::throwModelError(Entity::Point, index, "duplicate point name '" + name + "'");
    const int l = model_.findLink(link);
    if (l < 0)
      detail::throwModelError(Entity::Point, index,
                              "point '" + name + "': unknown link '" + link + "'");
    if (!position.allFinite())
      detail::throwModelError(Entity::Point, index, "point '" + name + "': position not finite");
    model_.points.push_back(PointTpl<S>{name, l, position});
    return index;
  }

  int addLoad(const std::string& link, const Vector3Tpl<S>& point, const Vector3Tpl<S>& force,
              const Vector3Tpl<S>& moment, bool in_link_frame = false)
  {
    const int index = static_cast<int>(model_.loads.size());
    const int l = model_.findLink(link);
    if (l < 0) detail::throwModelError(Entity::Load, index, "unknown link '" + link + "'");
    if (l == 0)
      detail::throwModelError(Entity::Load, index, "a load on the ground link has no effect");
    if (!point.allFinite() || !force.allFinite() || !moment.allFinite())
      detail::throwModelError(Entity::Load, index, "load values are not finite");
    model_.loads.push_back(LoadTpl<S>{l, point, force, moment, in_link_frame});
    return index;
  }

  const ModelTpl<S>& current() const { return model_; }

  /// Validates the topology and returns the finished model.
  ModelTpl<S> build() const
  {
    ModelTpl<S> m = model_;
    buildTree(m);
    buildVariables(m);
    buildLoops(m);
    classify(m);
    buildGroups(m);
    for (auto& j : m.joints) j.shape = JointShapeTpl<S>::of(j.pre, j.post);
    return m;
  }

 private:
  ModelTpl<S> model_;

  static void checkInertia(const std::string& name, int index, const InertiaTpl<S>& in)
  {
    const std::string who = "link '" + name + "': ";
    if (!std::isfinite(in.mass) || !in.com.allFinite() || !in.inertia.allFinite())
      detail::throwModelError(Entity::Link, index, who + "mass properties are not finite");
    if (in.mass < S(0))
      detail::throwModelError(Entity::Link, index, who + "mass is negative");
    const Matrix3Tpl<S>& i = in.inertia;
    const S scale = std::max(i.cwiseAbs().maxCoeff(), std::numeric_limits<S>::min());
    if ((i - i.transpose()).cwiseAbs().maxCoeff() > S(1e-12) * scale)
      detail::throwModelError(Entity::Link, index, who + "inertia tensor is not symmetric");
    const Eigen::SelfAdjointEigenSolver<Matrix3Tpl<S>> es(i, Eigen::EigenvaluesOnly);
    if (es.eigenvalues().minCoeff() < -S(1e-9) * scale)
      detail::throwModelError(Entity::Link, index,
                              who + "inertia tensor is not positive semi-definite");
  }

  void buildTree(ModelTpl<S>& m) const
  {
    // A link's tree joint is the first joint, in file order, that names it as child.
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
      detail::throwModelError(Entity::Link, m.findLink(lost.front()) - 1,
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

  static void buildVariables(ModelTpl<S>& m)
  {
    m.variables.clear();
    for (int j = 0; j < m.njoints(); ++j) {
      auto& jt = m.joints[static_cast<std::size_t>(j)];
      if (jt.type == JointType::Revolute || jt.type == JointType::Cylindrical) {
        jt.var_theta = m.nv();
        m.variables.push_back(Variable{j, VariableKind::Theta, jt.driven, -1});
      }
      if (jt.type == JointType::Prismatic || jt.type == JointType::Cylindrical) {
        jt.var_s = m.nv();
        m.variables.push_back(Variable{j, VariableKind::S, jt.driven, -1});
      }
    }
  }

  static std::vector<int> pathFromGround(const ModelTpl<S>& m, int link)
  {
    std::vector<int> joints;  // tree joints from ground to link
    while (link != 0) {
      const int tj = m.links[static_cast<std::size_t>(link)].tree_joint;
      joints.push_back(tj);
      link = m.joints[static_cast<std::size_t>(tj)].parent;
    }
    std::reverse(joints.begin(), joints.end());
    return joints;
  }

  static void buildLoops(ModelTpl<S>& m)
  {
    m.loops.clear();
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
      S sum = S(0);
      Vector3Tpl<S> centroid = Vector3Tpl<S>::Zero();
      for (std::size_t i = 0; i < loop.joints.size(); ++i) {
        const auto& jt = m.joints[static_cast<std::size_t>(loop.joints[i])];
        sum += jt.pre.translation().norm() + jt.post.translation().norm();
        centroid += origins[static_cast<std::size_t>(loop.joints[i])];
        for (int v : {jt.var_theta, jt.var_s})
          if (v >= 0) {
            loop.variables.push_back(v);
            loop.variable_signs.push_back(loop.signs[i]);
          }
      }
      // The loop's size: the largest distance of its joint origins from their centroid at q = 0.
      // It depends on the mechanism, not on where the link frames are put (DH or URDF style).
      centroid /= S(loop.joints.size());
      S size = S(0);
      for (int ji : loop.joints)
        size = std::max(size, (origins[static_cast<std::size_t>(ji)] - centroid).norm());
      const S mean = sum / S(loop.joints.size());
      loop.length_scale = size > S(1e-9) * mean && size > S(0) ? size : (mean > S(0) ? mean : S(1));
      cj.loop = static_cast<int>(m.loops.size());
      m.loops.push_back(loop);
    }
  }

  static void classify(ModelTpl<S>& m)
  {
    std::vector<bool> in_loop(m.variables.size(), false);
    for (const auto& l : m.loops)
      for (int v : l.variables) in_loop[static_cast<std::size_t>(v)] = true;
    m.driven_variables.clear();
    m.unknown_variables.clear();
    for (int v = 0; v < m.nv(); ++v) {
      auto& var = m.variables[static_cast<std::size_t>(v)];
      const auto& jt = m.joints[static_cast<std::size_t>(var.joint)];
      if (var.driven) {
        m.driven_variables.push_back(v);
      } else if (in_loop[static_cast<std::size_t>(v)]) {
        var.unknown_index = static_cast<int>(m.unknown_variables.size());
        m.unknown_variables.push_back(v);
      } else {
        detail::throwModelError(Entity::Joint, var.joint,
                                "joint '" + jt.name +
                                    "' is neither driven, fixed, nor in a loop: list it in "
                                    "motion.driven or make it fixed");
      }
    }
  }

  static void buildGroups(ModelTpl<S>& m)
  {
    // Union-find over loops that share an unknown.
    std::vector<int> parent(m.loops.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
      return x;
    };
    std::map<int, int> owner;  // unknown variable -> first loop using it
    for (int l = 0; l < static_cast<int>(m.loops.size()); ++l)
      for (int v : m.loops[static_cast<std::size_t>(l)].variables) {
        if (m.variables[static_cast<std::size_t>(v)].driven) continue;
        auto it = owner.find(v);
        if (it == owner.end())
          owner[v] = l;
        else
          parent[static_cast<std::size_t>(find(l))] = find(it->second);
      }
    m.groups.clear();
    std::map<int, int> group_of_root;
    for (int l = 0; l < static_cast<int>(m.loops.size()); ++l) {
      const int r = find(l);
      auto it = group_of_root.find(r);
      if (it == group_of_root.end()) {
        it = group_of_root.emplace(r, static_cast<int>(m.groups.size())).first;
        m.groups.emplace_back();
      }
      auto& g = m.groups[static_cast<std::size_t>(it->second)];
      g.loops.push_back(l);
      m.loops[static_cast<std::size_t>(l)].group = it->second;
      for (int v : m.loops[static_cast<std::size_t>(l)].variables) {
        auto& list = m.variables[static_cast<std::size_t>(v)].driven ? g.driven : g.unknowns;
        if (std::find(list.begin(), list.end(), v) == list.end()) list.push_back(v);
      }
    }
    for (auto& g : m.groups) {
      std::sort(g.unknowns.begin(), g.unknowns.end());
      std::sort(g.driven.begin(), g.driven.end());
    }
  }
};

using ModelBuilder = ModelBuilderTpl<double>;

}  // namespace mixedloop
