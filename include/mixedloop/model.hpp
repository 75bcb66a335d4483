#pragma once
// The mechanism: links and their inertias, joints and their placements, gravity, the spanning tree
// from ground, the cut joints and their loops, and every topological fact derived from them
// (the joints of each link, the loops through each joint and with which sign, each loop's length
// scale, the index of every name). Nothing here says which joints are driven: that is a task
// (ActuationTpl, actuation.hpp), and one Model may serve any number of them.
//
// Built once by ModelBuilderTpl (or by the JSON and URDF loaders through it), immutable after
// that, and shareable between threads; every Data is made for one Model (and one task).

#include <mixedloop/placement.hpp>

#include <atomic>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace mixedloop {

enum class JointType { Revolute, Prismatic, Cylindrical, Fixed, Universal, Spherical };
/// The kind of one joint variable: an angle about an axis of the joint (local z, or a universal
/// joint's second axis), a distance along local z, or a component of a spherical joint's rotation
/// vector (whose rate is a component of the relative angular velocity in the joint frame).
enum class VariableKind { Theta, S, Rotation };

inline const char* toString(JointType t)
{
  switch (t) {
    case JointType::Revolute: return "revolute";
    case JointType::Prismatic: return "prismatic";
    case JointType::Cylindrical: return "cylindrical";
    case JointType::Fixed: return "fixed";
    case JointType::Universal: return "universal";
    case JointType::Spherical: return "spherical";
  }
  return "?";
}
inline const char* toString(VariableKind k)
{
  switch (k) {
    case VariableKind::Theta: return "theta";
    case VariableKind::S: return "s";
    case VariableKind::Rotation: return "r";
  }
  return "?";
}
/// Whether values of this kind are angles (in units.angle in files): every kind but a distance.
inline bool isAngle(VariableKind k) { return k != VariableKind::S; }
/// Whether the joint's variables are components of a rotation vector, moved as one rotation (on
/// the rotation group, never added component by component).
inline bool hasRotationVector(JointType t) { return t == JointType::Spherical; }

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
  std::vector<int> child_joints;   ///< joints of which this link is the child (tree and cut)
  std::vector<int> parent_joints;  ///< joints of which this link is the parent (tree and cut)

  template <typename T> LinkTpl<T> cast() const
  {
    return {name, inertia.template cast<T>(), tree_joint, depth, child_joints, parent_joints};
  }
};

/// One joint: parent_T_child = pre * Motion(q) * post, with Motion, in the frame after pre (the
/// joint frame, its z the first axis):
/// - revolute, prismatic, cylindrical: Rz(theta) Tz(s);
/// - universal: Rz(theta1) R(axis2, theta2), axis2 (unit) in the frame after the first rotation;
/// - spherical: exp([r]x), r the rotation vector (rx, ry, rz); the rates are the angular velocity
///   of the child relative to the parent in the frame after the motion (the child's joint frame),
///   and its derivative;
/// - fixed: the identity.
/// The variables of a joint are consecutive in q, from var_first.
template <typename S> struct JointTpl {
  std::string name;
  JointType type = JointType::Revolute;
  int parent = 0;  ///< parent link index
  int child = 0;   ///< child link index
  TransformTpl<S> pre = TransformTpl<S>::Identity();
  TransformTpl<S> post = TransformTpl<S>::Identity();
  int var_theta = -1;  ///< index of the angle in q of a one-axis joint (about z), or -1
  int var_s = -1;      ///< index of the distance in q of a one-axis joint (along z), or -1
  int var_first = -1;  ///< index in q of the joint's first variable (-1: none)
  int var_count = 0;   ///< number of variables (0 fixed, 1, 2 cylindrical or universal, 3 spherical)
  Vector3Tpl<S> axis2 = Vector3Tpl<S>::UnitX();  ///< a universal joint's second axis (unit)
  bool cut = false;    ///< not on the spanning tree: closes loop `loop`
  int loop = -1;
  JointShapeTpl<S> shape;  ///< set by ModelBuilderTpl::build from pre and post
  /// The loops whose cut-joint wrench passes through this joint, with the sign of the joint in
  /// each (LoopTpl::signs); the cut joint of a loop is in it with +1.
  std::vector<std::pair<int, int>> loops;

  int nq() const { return var_count; }
  int varEnd() const { return var_first + var_count; }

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
    j.var_first = var_first;
    j.var_count = var_count;
    j.axis2 = axis2.template cast<T>();
    j.cut = cut;
    j.loop = loop;
    j.shape = JointShapeTpl<T>::of(j.pre, j.post);
    j.loops = loops;
    return j;
  }
};

/// One scalar joint variable (a cylindrical or universal joint has two, a spherical three).
struct Variable {
  int joint = -1;
  VariableKind kind = VariableKind::Theta;
  int index = 0;  ///< its place among the joint's variables
};

/// The variable's name within its joint, as the tables write it: theta, s (one-axis joints),
/// theta1, theta2 (universal), rx, ry, rz (spherical).
inline const char* variableName(JointType type, const Variable& v)
{
  if (type == JointType::Universal) return v.index == 0 ? "theta1" : "theta2";
  if (type == JointType::Spherical) return v.index == 0 ? "rx" : v.index == 1 ? "ry" : "rz";
  return toString(v.kind);
}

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
  /// The tree joints from ground to both ends of the loop, in tree order: what its loop equation
  /// reads (with the cut joint).
  std::vector<int> placed_tree_joints;
  S length_scale = S(1);  ///< characteristic length: rows and prismatic columns are scaled by it
  /// The cut joint's origin in the child link's frame: the point of the closing link whose
  /// velocity the loop Jacobian's translation rows are (so that they do not depend on where the
  /// link frame is drawn).
  Vector3Tpl<S> cut_point = Vector3Tpl<S>::Zero();

  template <typename T> LoopTpl<T> cast() const
  {
    return {name,      cut_joint, parent_link,    child_link,         ancestor,
            joints,    signs,     variables,      variable_signs,     placed_tree_joints,
            T(length_scale), cut_point.template cast<T>()};
  }
};

namespace detail {
/// A new identity for every built Model and task, so that a Data can be checked to belong to them.
inline std::uint64_t newObjectId()
{
  static std::atomic<std::uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace detail

template <typename S> struct ModelTpl {
  using Scalar = S;

  std::string name;
  std::vector<LinkTpl<S>> links;    ///< links[0] is the ground
  std::vector<JointTpl<S>> joints;  ///< in file order
  std::vector<int> tree_order;      ///< tree joints, every parent before its children
  std::vector<Variable> variables;  ///< the entries of q
  std::vector<LoopTpl<S>> loops;
  /// Name to index, for links and for joints (built with the Model: the lookups of a loader or a
  /// task stay linear in the size of the robot).
  std::unordered_map<std::string, int> link_index;
  std::unordered_map<std::string, int> joint_index;
  Vector3Tpl<S> gravity = Vector3Tpl<S>::Zero();  ///< in the base frame
  /// Set by ModelBuilderTpl::build (and kept by copies and cast): tasks and Data made for this
  /// Model carry it, and the algorithms refuse a Data of another Model.
  std::uint64_t id = 0;

  int nv() const { return static_cast<int>(variables.size()); }
  int nlinks() const { return static_cast<int>(links.size()); }
  int njoints() const { return static_cast<int>(joints.size()); }
  int nloops() const { return static_cast<int>(loops.size()); }

  /// Index of the named link, or -1.
  int findLink(const std::string& n) const { return find(link_index, n); }
  /// Index of the named joint, or -1.
  int findJoint(const std::string& n) const { return find(joint_index, n); }

  template <typename T> ModelTpl<T> cast() const
  {
    ModelTpl<T> m;
    m.name = name;
    for (const auto& l : links) m.links.push_back(l.template cast<T>());
    for (const auto& j : joints) m.joints.push_back(j.template cast<T>());
    m.tree_order = tree_order;
    m.variables = variables;
    for (const auto& l : loops) m.loops.push_back(l.template cast<T>());
    m.link_index = link_index;
    m.joint_index = joint_index;
    m.gravity = gravity.template cast<T>();
    m.id = id;
    return m;
  }

 private:
  static int find(const std::unordered_map<std::string, int>& index, const std::string& n)
  {
    const auto it = index.find(n);
    return it == index.end() ? -1 : it->second;
  }
};

/// Calls f(j) for every tree joint that supports `link` (places it from ground), from the link's
/// own tree joint up to the one on the ground: the walk is as long as the link's depth, and nothing
/// is stored per link.
template <typename S, typename F> void forEachSupportingJoint(const ModelTpl<S>& model, int link, F&& f)
{
  for (int tj = model.links[static_cast<std::size_t>(link)].tree_joint; tj >= 0;
       tj = model.links[static_cast<std::size_t>(model.joints[static_cast<std::size_t>(tj)].parent)].tree_joint)
    f(tj);
}

using Model = ModelTpl<double>;
using Inertia = InertiaTpl<double>;

}  // namespace mixedloop
