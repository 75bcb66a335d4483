#pragma once
// Rigid-body algebra used on the hot path: homogeneous transforms, twists, their adjoint action
// and Lie bracket, and the logarithm of a rotation. Everything is fixed-size and templated on the
// scalar type.
//
// A twist is a 6-vector (v, w): w the angular velocity, v the velocity of the material point that
// is at the origin of the frame the twist is expressed in ("spatial" velocity when that frame is
// the base frame). The same layout is used for joint axes (unit twists), spatial accelerations and
// loop residuals (translation, rotation vector).

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

namespace mixedloop {

template <typename S> using Vector3Tpl = Eigen::Matrix<S, 3, 1>;
template <typename S> using Matrix3Tpl = Eigen::Matrix<S, 3, 3>;
template <typename S> using Vector6Tpl = Eigen::Matrix<S, 6, 1>;
template <typename S> using Matrix6Tpl = Eigen::Matrix<S, 6, 6>;
template <typename S> using TransformTpl = Eigen::Transform<S, 3, Eigen::Isometry>;
template <typename S> using VectorXTpl = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S> using MatrixXTpl = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;

namespace detail {
/// T itself, in a context that takes no part in template argument deduction (so that an Eigen
/// expression such as Vector3::Zero() converts to the parameter type).
template <typename T> struct NonDeduced {
  using type = T;
};
}  // namespace detail
/// A function parameter of type T that does not deduce the scalar.
template <typename T> using NonDeduced = typename detail::NonDeduced<T>::type;

using Vector3 = Vector3Tpl<double>;
using Matrix3 = Matrix3Tpl<double>;
using Vector6 = Vector6Tpl<double>;
using Transform = TransformTpl<double>;
using VectorX = VectorXTpl<double>;

namespace spatial {

template <typename S> Matrix3Tpl<S> skew(const Vector3Tpl<S>& v)
{
  Matrix3Tpl<S> m;
  m << S(0), -v.z(), v.y(), v.z(), S(0), -v.x(), -v.y(), v.x(), S(0);
  return m;
}

/// Rotation about z by angle q.
template <typename S> TransformTpl<S> rotZ(S q)
{
  TransformTpl<S> t = TransformTpl<S>::Identity();
  const S c = std::cos(q), s = std::sin(q);
  t.linear() << c, -s, S(0), s, c, S(0), S(0), S(0), S(1);
  return t;
}

/// Rotation about x by angle q.
template <typename S> TransformTpl<S> rotX(S q)
{
  TransformTpl<S> t = TransformTpl<S>::Identity();
  const S c = std::cos(q), s = std::sin(q);
  t.linear() << S(1), S(0), S(0), S(0), c, -s, S(0), s, c;
  return t;
}

template <typename S> TransformTpl<S> translation(const Vector3Tpl<S>& p)
{
  TransformTpl<S> t = TransformTpl<S>::Identity();
  t.translation() = p;
  return t;
}

/// Roll-pitch-yaw as URDF defines it: R = Rz(yaw) * Ry(pitch) * Rx(roll).
template <typename S> Matrix3Tpl<S> rpy(S roll, S pitch, S yaw)
{
  using AA = Eigen::AngleAxis<S>;
  return (AA(yaw, Vector3Tpl<S>::UnitZ()) * AA(pitch, Vector3Tpl<S>::UnitY()) *
          AA(roll, Vector3Tpl<S>::UnitX()))
      .toRotationMatrix();
}

/// A rotation that turns z onto the unit vector `axis` (the smallest such rotation; for axis = -z
/// a half turn about x).
template <typename S> Matrix3Tpl<S> rotationZTo(const Vector3Tpl<S>& axis)
{
  const Vector3Tpl<S> z = Vector3Tpl<S>::UnitZ();
  const Vector3Tpl<S> c = z.cross(axis);
  const S d = z.dot(axis);
  if (c.norm() < S(1e-12) && d < S(0)) return rotX(S(M_PI)).linear();
  return Eigen::Quaternion<S>::FromTwoVectors(z, axis).toRotationMatrix();
}

/// Transform a twist from frame b to frame a (the adjoint of a_T_b).
template <typename S> Vector6Tpl<S> adjoint(const TransformTpl<S>& a_T_b, const Vector6Tpl<S>& xi_b)
{
  Vector6Tpl<S> out;
  const Matrix3Tpl<S> r = a_T_b.linear();
  out.template tail<3>().noalias() = r * xi_b.template tail<3>();
  out.template head<3>().noalias() = r * xi_b.template head<3>();
  out.template head<3>() += a_T_b.translation().cross(out.template tail<3>());
  return out;
}

/// Lie bracket [x, y] of two twists (x the moving frame's twist, y a twist carried by it):
/// d/dt y = [x, y] for a twist y fixed in a body moving with twist x.
template <typename S> Vector6Tpl<S> bracket(const Vector6Tpl<S>& x, const Vector6Tpl<S>& y)
{
  Vector6Tpl<S> out;
  const auto vx = x.template head<3>();
  const auto wx = x.template tail<3>();
  const auto vy = y.template head<3>();
  const auto wy = y.template tail<3>();
  out.template head<3>() = wx.cross(vy) - wy.cross(vx);
  out.template tail<3>() = wx.cross(wy);
  return out;
}

/// Rotation matrix exp([r]x) of a rotation vector r (Rodrigues' formula, with the series of its
/// coefficients near r = 0).
template <typename S> Matrix3Tpl<S> expSO3(const Vector3Tpl<S>& r)
{
  const S t2 = r.squaredNorm();
  S a, b;  // sin(t) / t and (1 - cos(t)) / t^2
  if (t2 < S(1e-8)) {
    a = S(1) - t2 / S(6);
    b = S(0.5) - t2 / S(24);
  } else {
    const S t = std::sqrt(t2);
    const S h = std::sin(t / S(2));
    a = std::sin(t) / t;
    b = S(2) * h * h / t2;
  }
  const Matrix3Tpl<S> k = skew(r);
  return Matrix3Tpl<S>::Identity() + a * k + b * (k * k);
}

/// Rotation vector (axis times angle in [0, pi]) of a rotation matrix. Unlike vee((R - R^T) / 2),
/// it does not vanish at a half turn.
template <typename S> Vector3Tpl<S> logSO3(const Matrix3Tpl<S>& r)
{
  const S tr = r.trace();
  const S cos_angle = std::min(S(1), std::max(S(-1), (tr - S(1)) / S(2)));
  const Vector3Tpl<S> w(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));
  const S sin2 = w.norm();  // 2 sin(angle)
  const S angle = std::atan2(sin2 / S(2), cos_angle);
  if (angle < S(1e-4)) {
    // angle / (2 sin(angle)) = 1/2 + angle^2 / 12 + ...
    return (S(0.5) + angle * angle / S(12)) * w;
  }
  if (cos_angle > S(-0.9)) return (angle / sin2) * w;
  // Near a half turn: take the axis from the symmetric part, its sign from the skew part.
  const Matrix3Tpl<S> b = (r + r.transpose()) / S(2) - cos_angle * Matrix3Tpl<S>::Identity();
  int k = 0;
  b.diagonal().maxCoeff(&k);
  Vector3Tpl<S> axis = b.col(k) / std::sqrt(std::max(b(k, k), S(0)) * (S(1) - cos_angle));
  axis.normalize();
  if (axis.dot(w) < S(0)) axis = -axis;
  return angle * axis;
}

}  // namespace spatial
}  // namespace mixedloop
