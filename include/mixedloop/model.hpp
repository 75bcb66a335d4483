#pragma once
// The robot description: links, joints, their placements, the spanning tree from ground, the cut
// joints and their loops, which joint variables are driven and which are unknown, points of
// interest, loads and gravity. Built once (by ModelBuilderTpl, or by the JSON and URDF loaders
// through it) and never changed by the algorithms; one Model can serve many Data.

#include <mixedloop/spatial.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace mixedloop {

enum class JointType { Revolute, Prismatic, Cylindrical, Fixed };
/// The kind of one joint variable: an angle about local z or a distance along it.
enum class VariableKind { Theta, S };

inline const char* toString(JointType t)
{
  switch (t) {
    case JointType::Revolute: return "revolute";
    case JointType::Prismatic: return "prismatic";
    case JointType::Cylindrical: return "cylindrical";
    case JointType::Fixed: return "fixed";
  }
  return "?";
}
inline const char* toString(VariableKind k) { return k == VariableKind::Theta ? "theta" : "s"; }

/// Mass properties of a link: `com` in the link frame, `inertia` about the centre of mass in the
/// link frame.
template <typename S> struct InertiaTpl {
  S mass = S(0);
  Vector3Tpl<S> com = Vector3Tpl<S>::Zero();
  Matrix3Tpl<S> inertia = Matrix3Tpl<S>::Zero();

  template <typename T> InertiaTpl<T> cast() const
  {
    return {T(mass), com.template cast<T>(), inertia.template cast<T>()};
  }
};

template <typename S> struct LinkTpl {
  std::string name;
  InertiaTpl<S> inertia;
  int tree_joint = -1;  ///< the joint that places this link in the spanning tree (-1: ground)
  int depth = 0;        ///< number of tree joints between ground and this link

  template <typename T> LinkTpl<T> cast() const
  {
    return {name, inertia.template cast<T>(), tree_joint, depth};
  }
};

/// The shapes of a joint's pre and post that the placements take short cuts for (found by
/// ModelBuilderTpl::build from the exact entries): pre = Rz(pre_angle) Tz(pre_d), as the
/// Denavit-Hartenberg form and a URDF joint along its parent's z give, folds into Motion(q);
/// post = Tx(post_a) Rx(alpha) (Denavit-Hartenberg) turns two columns instead of a full product.
template <typename S> struct JointShapeTpl {
  bool pre_z = false;
  S pre_angle = S(0), pre_cos = S(1), pre_sin = S(0), pre_d = S(0);
  bool post_x = false;
  S post_cos = S(1), post_sin = S(0), post_a = S(0);

  /// The shape of (pre, post); entries must be exactly 0 or 1 where the short cut assumes it.
  static JointShapeTpl of(const TransformTpl<S>& pre, const TransformTpl<S>& post)
  {
    JointShapeTpl sh;
    const auto& a = pre.matrix();
    if (a(0, 2) == S(0) && a(1, 2) == S(0) && a(2, 0) == S(0) && a(2, 1) == S(0) && a(2, 2) == S(1) &&
        a(0, 3) == S(0) && a(1, 3) == S(0) && a(0, 0) == a(1, 1) && a(0, 1) == -a(1, 0) &&
        std::abs(a(0, 0) * a(0, 0) + a(1, 0) * a(1, 0) - S(1)) <= S(4) * std::numeric_limits<S>::epsilon()) {
      sh.pre_z = true;
      sh.pre_cos = a(0, 0);
      sh.pre_sin = a(1, 0);
      sh.pre_angle = std::atan2(a(1, 0), a(0, 0));
      sh.pre_d = a(2, 3);
    }
    const auto& b = post.matrix();
    if (b(0, 0) == S(1) && b(1, 0) == S(0) && b(2, 0) == S(0) && b(0, 1) == S(0) && b(0, 2) == S(0) &&
        b(1, 3) == S(0) && b(2, 3) == S(0) && b(1, 1) == b(2, 2) && b(1, 2) == -b(2, 1)) {
      sh.post_x = true;
      sh.post_cos = b(1, 1);
      sh.post_sin = b(2, 1);
      sh.post_a = b(0, 3);
    }
    return sh;
  }
};

/// One joint: parent_T_child = pre * Motion(q) * post, Motion about / along local z.
template <typename S> struct JointTpl {
  std::string name;
  JointType type = JointType::Revolute;
  int parent = 0;  ///< parent link index
  int child = 0;   ///< child link index
  TransformTpl<S> pre = TransformTpl<S>::Identity();
  TransformTpl<S> post = TransformTpl<S>::Identity();
  int var_theta = -1;  ///< index of the angle in q, or -1
  int var_s = -1;      ///< index of the distance in q, or -1
  bool driven = false;
  bool cut = false;  ///< not on the spanning tree: closes loop `loop`
  int loop = -1;
  JointShapeTpl<S> shape;  ///< set by ModelBuilderTpl::build from pre and post

  int nq() const { return (var_theta >= 0 ? 1 : 0) + (var_s >= 0 ? 1 : 0); }

  template <typename T> JointTpl<T> cast() const
  {
    JointTpl<T> j;
    j.name = name;
    j.type = type;
    j.parent = parent;
    j.child = child;
    j.pre = pre.template cast<T>();
    j.post = post.template cast<T>();
    j.var_theta = var_theta;
    j.var_s = var_s;
    j.driven = driven;
    j.cut = cut;
    j.loop = loop;
    j.shape = JointShapeTpl<T>::of(j.pre, j.post);
    return j;
  }
};

/// One scalar joint variable (a cylindrical joint has two).
struct Variable {
  int joint = -1;
  VariableKind kind = VariableKind::Theta;
  bool driven = false;
  int unknown_index = -1;  ///< position among Model::unknown_variables, or -1
};

/// One closed loop, closed by cut joint `cut_joint` from link `parent_link` to link `child_link`:
/// the loop equation is k_T_0 * 0_T_p * pre_c * Motion_c(q_c) * post_c = I, with k the child and
/// p the parent of the cut joint.
template <typename S> struct LoopTpl {
  std::string name;  ///< the cut joint's name
  int cut_joint = -1;
  int parent_link = 0;
  int child_link = 0;
  int ancestor = 0;  ///< deepest link common to the tree paths of both ends
  /// Joints around the loop (tree joints from the ancestor to each end, and the cut joint), with
  /// the sign with which their twists enter the loop Jacobian: +1 on the parent side (including the
  /// cut joint), -1 on the child side.
  std::vector<int> joints;
  std::vector<int> signs;
  std::vector<int> variables;  ///< the variables of non-fixed joints of `joints`
  std::vector<int> variable_signs;
  int group = -1;
  S length_scale = S(1);  ///< characteristic length: rows and prismatic columns are scaled by it

  template <typename T> LoopTpl<T> cast() const
  {
    return {name,      cut_joint,      parent_link, child_link, ancestor,  joints,
            signs,     variables,      variable_signs,          group,     T(length_scale)};
  }
};

/// Loops that share unknowns are solved together.
struct LoopGroup {
  std::vector<int> loops;
  std::vector<int> unknowns;  ///< variable indices, columns of the group's J_u
  std::vector<int> driven;    ///< variable indices, columns of the group's J_d
  int rows() const { return 6 * static_cast<int>(loops.size()); }
};

/// A point of interest, `position` in the frame of `link`.
template <typename S> struct PointTpl {
  std::string name;
  int link = 0;
  Vector3Tpl<S> position = Vector3Tpl<S>::Zero();

  template <typename T> PointTpl<T> cast() const
  {
    return {name, link, position.template cast<T>()};
  }
};

/// A constant external load on a link: force and moment (about `point`), in the base frame, or in
/// the link's frame when `in_link_frame`; `point` is in the link's frame.
template <typename S> struct LoadTpl {
  int link = 0;
  Vector3Tpl<S> point = Vector3Tpl<S>::Zero();
  Vector3Tpl<S> force = Vector3Tpl<S>::Zero();
  Vector3Tpl<S> moment = Vector3Tpl<S>::Zero();
  bool in_link_frame = false;

  template <typename T> LoadTpl<T> cast() const
  {
    return {link, point.template cast<T>(), force.template cast<T>(), moment.template cast<T>(),
            in_link_frame};
  }
};

template <typename S> struct ModelTpl {
  using Scalar = S;

  std::string name;
  std::vector<LinkTpl<S>> links;    ///< links[0] is the ground
  std::vector<JointTpl<S>> joints;  ///< in file order
  std::vector<int> tree_order;      ///< tree joints, every parent before its children
  std::vector<Variable> variables;  ///< the entries of q
  std::vector<int> driven_variables;
  std::vector<int> unknown_variables;
  std::vector<LoopTpl<S>> loops;
  std::vector<LoopGroup> groups;
  std::vector<PointTpl<S>> points;
  std::vector<LoadTpl<S>> loads;
  Vector3Tpl<S> gravity = Vector3Tpl<S>::Zero();  ///< in the base frame

  int nv() const { return static_cast<int>(variables.size()); }
  int nlinks() const { return static_cast<int>(links.size()); }
  int njoints() const { return static_cast<int>(joints.size()); }

  /// Index of the named link, or -1.
  int findLink(const std::string& n) const { return findByName(links, n); }
  /// Index of the named joint, or -1.
  int findJoint(const std::string& n) const { return findByName(joints, n); }

  template <typename T> ModelTpl<T> cast() const
  {
    ModelTpl<T> m;
    m.name = name;
    for (const auto& l : links) m.links.push_back(l.template cast<T>());
    for (const auto& j : joints) m.joints.push_back(j.template cast<T>());
    m.tree_order = tree_order;
    m.variables = variables;
    m.driven_variables = driven_variables;
    m.unknown_variables = unknown_variables;
    for (const auto& l : loops) m.loops.push_back(l.template cast<T>());
    m.groups = groups;
    for (const auto& p : points) m.points.push_back(p.template cast<T>());
    for (const auto& l : loads) m.loads.push_back(l.template cast<T>());
    m.gravity = gravity.template cast<T>();
    return m;
  }

 private:
  template <typename V> static int findByName(const V& v, const std::string& n)
  {
    for (std::size_t i = 0; i < v.size(); ++i)
      if (v[i].name == n) return static_cast<int>(i);
    return -1;
  }
};

using Model = ModelTpl<double>;
using Inertia = InertiaTpl<double>;

}  // namespace mixedloop
