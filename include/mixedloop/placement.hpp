#pragma once
// Joint placements: parent_T_child = pre * Motion(q) * post, with Motion about / along local z
// (DESIGN.md section 2, "one code path"). The Denavit-Hartenberg form (thesis eq. 1) and the
// origin / axis form (URDF) both give a (pre, post) pair; JointShapeTpl records the shapes that
// the placements in kinematics.hpp take short cuts for.

#include <mixedloop/spatial.hpp>

#include <cmath>
#include <limits>
#include <stdexcept>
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

/// A universal joint's second axis, given like the first in the joint's origin frame (after the
/// first rotation), in the frame of the pre that originAxisPlacement gives for `axis` (whose z is
/// the first axis): R(axis)^T axis2. ModelBuilderTpl::addJoint takes it in that frame and checks
/// that the axes are not parallel. Throws std::invalid_argument for a zero or non-finite axis.
template <typename S>
Vector3Tpl<S> secondAxisInJointFrame(const Vector3Tpl<S>& axis, const Vector3Tpl<S>& axis2)
{
  const S n = axis.norm();
  if (!(n > S(0)) || !std::isfinite(n))
    throw std::invalid_argument("axis must be a non-zero finite vector");
  return spatial::rotationZTo<S>(axis / n).transpose() * axis2;
}

/// Transform from a translation and roll-pitch-yaw angles (radians).
template <typename S> TransformTpl<S> xyzRpy(const Vector3Tpl<S>& xyz, const Vector3Tpl<S>& rpy)
{
  TransformTpl<S> t = TransformTpl<S>::Identity();
  t.linear() = spatial::rpy(rpy.x(), rpy.y(), rpy.z());
  t.translation() = xyz;
  return t;
}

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

}  // namespace mixedloop
