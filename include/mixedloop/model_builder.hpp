#pragma once
// Builds and validates a Model: names, placements, mass properties, then the spanning tree from
// ground, cut joints and their loops (topology.hpp). Every check on the description happens here,
// before any step is run; a failure throws ModelError naming the element.

#include <mixedloop/errors.hpp>
#include <mixedloop/model.hpp>
#include <mixedloop/placement.hpp>
#include <mixedloop/topology.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace mixedloop {

template <typename S> class ModelBuilderTpl {
 public:
  /// The fixed link is named `ground_name` and has index 0.
  explicit ModelBuilderTpl(std::string ground_name = "ground")
  {
    LinkTpl<S> ground;
    ground.name = std::move(ground_name);
    model_.link_index.emplace(ground.name, 0);
    model_.links.push_back(std::move(ground));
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
    LinkTpl<S> link;
    link.name = name;
    link.inertia = inertia;
    model_.link_index.emplace(name, static_cast<int>(model_.links.size()));
    model_.links.push_back(std::move(link));
    return static_cast<int>(model_.links.size()) - 1;
  }

  /// Adds a joint between two links added before; returns its index. `axis2` is a universal
  /// joint's second axis in the frame of pre (whose z is the first axis; secondAxisInJointFrame
  /// gives it from the origin / axis form), unused by the other types.
  int addJoint(const std::string& name, JointType type, const std::string& parent,
               const std::string& child, const TransformTpl<S>& pre, const TransformTpl<S>& post,
               const Vector3Tpl<S>& axis2 = Vector3Tpl<S>::UnitX())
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
    if (type == JointType::Universal) j.axis2 = checkedSecondAxis(name, index, axis2);
    j.name = name;
    j.type = type;
    j.parent = p;
    j.child = c;
    j.pre = pre;
    j.post = post;
    model_.joint_index.emplace(name, index);
    model_.joints.push_back(std::move(j));
    return index;
  }

  const ModelTpl<S>& current() const { return model_; }

  /// Validates the topology and returns the finished model, with a new Model::id. An open tree
  /// (no loops) and joints that no task drives yet are valid: which joints are driven is a task
  /// (makeActuation).
  ModelTpl<S> build() const
  {
    ModelTpl<S> m = model_;
    detail::buildTree(m);
    detail::buildLinkJoints(m);
    detail::buildVariables(m);
    detail::buildLoops(m);
    for (auto& j : m.joints) j.shape = JointShapeTpl<S>::of(j.pre, j.post);
    m.id = detail::newObjectId();
    return m;
  }

 private:
  ModelTpl<S> model_;

  /// A universal joint's second axis, unit; throws unless finite, non-zero and at least 1e-6 rad
  /// away from the first (z): parallel axes are not a universal joint.
  static Vector3Tpl<S> checkedSecondAxis(const std::string& name, int index, const Vector3Tpl<S>& axis2)
  {
    const S n = axis2.norm();
    if (!(n > S(0)) || !std::isfinite(n))
      detail::throwModelError(Entity::Joint, index, "joint '" + name + "': axis2 must be a non-zero finite vector");
    const Vector3Tpl<S> a = axis2 / n;
    if (!(Vector3Tpl<S>::UnitZ().cross(a).norm() >= S(1e-6)))
      detail::throwModelError(Entity::Joint, index,
                              "joint '" + name + "': universal joint with parallel axes (axis2 must not be parallel to axis)");
    return a;
  }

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

};

using ModelBuilder = ModelBuilderTpl<double>;

}  // namespace mixedloop
