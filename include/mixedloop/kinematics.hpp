#pragma once
// Forward kinematics of the spanning tree: link placements (thesis eq. 32-33), spatial velocities
// and accelerations of the links (the thesis's dT/dt and d2T/dt2, eq. 35-41, in twist form), and
// the position, velocity and acceleration of points on links (eq. 32-38). These read the Model
// only, not a task: a Data of the tree alone (DataTpl(model)) serves them.

#include <mixedloop/data.hpp>
#include <mixedloop/errors.hpp>

#include <string>
#include <string_view>
#include <unordered_set>


namespace mixedloop {

/// Motion(q) of a joint (JointTpl): Rz(theta) Tz(s), Rz(theta1) R(axis2, theta2), or exp([r]x).
template <typename S, typename VecQ>
TransformTpl<S> jointMotion(const JointTpl<S>& j, const Eigen::MatrixBase<VecQ>& q)
{
  TransformTpl<S> m = TransformTpl<S>::Identity();
  switch (j.type) {
    case JointType::Universal:
      m.linear() = spatial::rotZ<S>(q[j.var_first]).linear() *
                   Eigen::AngleAxis<S>(S(q[j.var_first + 1]), j.axis2).toRotationMatrix();
      break;
    case JointType::Spherical:
      m.linear() = spatial::expSO3<S>(Vector3Tpl<S>(q[j.var_first], q[j.var_first + 1], q[j.var_first + 2]));
      break;
    default:
      if (j.var_theta >= 0) m = spatial::rotZ<S>(q[j.var_theta]);
      if (j.var_s >= 0) m.translation().z() = q[j.var_s];
  }
  return m;
}

namespace detail {

/// out = a * b for two isometries, written out: Eigen's Transform product goes through blocks of
/// the 4 x 4 matrices, several times slower at this size. `out` must not alias a or b.
template <typename S>
inline void composeInto(const TransformTpl<S>& a, const TransformTpl<S>& b, TransformTpl<S>& out)
{
  const auto& A = a.matrix();
  const auto& B = b.matrix();
  auto& O = out.matrix();
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 3; ++r)
      O(r, c) = A(r, 0) * B(0, c) + A(r, 1) * B(1, c) + A(r, 2) * B(2, c) + (c == 3 ? A(r, 3) : S(0));
  O.row(3) << S(0), S(0), S(0), S(1);
}

/// f = f * R for a rotation R, written out (columns of f turned).
template <typename S> inline void rotateFrame(TransformTpl<S>& f, const Matrix3Tpl<S>& r)
{
  const Matrix3Tpl<S> l = f.linear() * r;
  f.linear() = l;
}

/// The rotation twist (p x w, w) of the axis w through p.
template <typename S> inline void rotationAxis(const Vector3Tpl<S>& p, const Vector3Tpl<S>& w, Vector6Tpl<S>& xi)
{
  xi.template head<3>() = p.cross(w);
  xi.template tail<3>() = w;
}

/// placeJoint for the joints of more than one axis: f = oMi[parent] * pre * Motion(q) and their
/// variables' axes: a universal joint's first axis is pre's z, its second axis2 turned by the
/// first rotation; a spherical joint's are the axes of the frame after its rotation.
template <typename S, typename VecQ>
inline void placeMultiAxisJoint(const JointTpl<S>& j, DataTpl<S>& data, const Eigen::MatrixBase<VecQ>& q,
                                TransformTpl<S>& f)
{
  composeInto(data.oMi[static_cast<std::size_t>(j.parent)], j.pre, f);
  const Vector3Tpl<S> o = f.translation();
  auto* axis = &data.axis[static_cast<std::size_t>(j.var_first)];
  if (j.type == JointType::Universal) {
    rotationAxis<S>(o, f.linear().col(2), axis[0]);
    rotateFrame<S>(f, spatial::rotZ<S>(q[j.var_first]).linear());
    const Vector3Tpl<S> a2 = f.linear() * j.axis2;
    rotationAxis<S>(o, a2, axis[1]);
    rotateFrame<S>(f, Eigen::AngleAxis<S>(S(q[j.var_first + 1]), j.axis2).toRotationMatrix());
    return;
  }
  rotateFrame<S>(f, spatial::expSO3<S>(Vector3Tpl<S>(q[j.var_first], q[j.var_first + 1], q[j.var_first + 2])));
  for (int k = 0; k < 3; ++k) rotationAxis<S>(o, f.linear().col(k), axis[k]);
}

/// Places tree or cut joint `ji` from its parent's placement: data.oMj[ji] = oMi[parent] * pre *
/// Motion(q), and the base-frame axes of its variables. Motion = Rz(theta) Tz(s) acts on the
/// columns: it turns columns x, y and moves the origin along z. A pre of the form Rz Tz
/// (JointShapeTpl::pre_z) folds into it, so that the product with pre is not formed. Universal
/// and spherical joints: placeMultiAxisJoint.
template <typename S, typename VecQ>
inline void placeJoint(const ModelTpl<S>& model, DataTpl<S>& data, const Eigen::MatrixBase<VecQ>& q,
                       int ji)
{
  const auto& j = model.joints[static_cast<std::size_t>(ji)];
  if (j.type == JointType::Universal || j.type == JointType::Spherical) {
    placeMultiAxisJoint(j, data, q, data.oMj[static_cast<std::size_t>(ji)]);
    return;
  }
  const auto& sh = j.shape;
  TransformTpl<S>& f = data.oMj[static_cast<std::size_t>(ji)];
  auto& F = f.matrix();
  if (sh.pre_z) {
    const auto& P = data.oMi[static_cast<std::size_t>(j.parent)].matrix();
    S c = sh.pre_cos, s = sh.pre_sin;
    if (j.var_theta >= 0) {
      const S t = q[j.var_theta] + sh.pre_angle;
      c = std::cos(t);
      s = std::sin(t);
    }
    const S d = sh.pre_d + (j.var_s >= 0 ? S(q[j.var_s]) : S(0));
    for (int r = 0; r < 3; ++r) {
      const S x = P(r, 0), y = P(r, 1), z = P(r, 2);
      F(r, 0) = c * x + s * y;
      F(r, 1) = c * y - s * x;
      F(r, 2) = z;
      F(r, 3) = P(r, 3) + d * z;
    }
    F.row(3) << S(0), S(0), S(0), S(1);
  } else {
    composeInto(data.oMi[static_cast<std::size_t>(j.parent)], j.pre, f);
    if (j.var_theta >= 0) {
      const S t = q[j.var_theta];
      const S c = std::cos(t), s = std::sin(t);
      for (int r = 0; r < 3; ++r) {
        const S x = F(r, 0), y = F(r, 1);
        F(r, 0) = c * x + s * y;
        F(r, 1) = c * y - s * x;
      }
    }
    if (j.var_s >= 0) {
      const S d = q[j.var_s];
      for (int r = 0; r < 3; ++r) F(r, 3) += d * F(r, 2);
    }
  }
  // The axes through the joint origin (after the slide, for a cylindrical joint).
  const Vector3Tpl<S> z = F.template block<3, 1>(0, 2);
  if (j.var_theta >= 0) {
    auto& xi = data.axis[static_cast<std::size_t>(j.var_theta)];
    xi.template head<3>() = F.template block<3, 1>(0, 3).cross(z);
    xi.template tail<3>() = z;
  }
  if (j.var_s >= 0) {
    auto& xi = data.axis[static_cast<std::size_t>(j.var_s)];
    xi.template head<3>() = z;
    xi.template tail<3>().setZero();
  }
}

/// out = f * post: with a post of the form Tx(a) Rx(alpha) (JointShapeTpl::post_x), two columns
/// turn and the origin moves along x; otherwise the full product.
template <typename S>
inline void applyPost(const JointShapeTpl<S>& sh, const TransformTpl<S>& f, const TransformTpl<S>& post,
                      TransformTpl<S>& out)
{
  if (!sh.post_x) {
    composeInto(f, post, out);
    return;
  }
  const auto& F = f.matrix();
  auto& O = out.matrix();
  const S c = sh.post_cos, s = sh.post_sin, a = sh.post_a;
  for (int r = 0; r < 3; ++r) {
    const S x = F(r, 0), y = F(r, 1), z = F(r, 2);
    O(r, 0) = x;
    O(r, 1) = c * y + s * z;
    O(r, 2) = c * z - s * y;
    O(r, 3) = F(r, 3) + a * x;
  }
  O.row(3) << S(0), S(0), S(0), S(1);
}

/// Places tree joint `ji` and its child link.
template <typename S, typename VecQ>
inline void placeTreeJoint(const ModelTpl<S>& model, DataTpl<S>& data,
                           const Eigen::MatrixBase<VecQ>& q, int ji)
{
  placeJoint(model, data, q, ji);
  const auto& j = model.joints[static_cast<std::size_t>(ji)];
  applyPost(j.shape, data.oMj[static_cast<std::size_t>(ji)], j.post, data.oMi[static_cast<std::size_t>(j.child)]);
}

}  // namespace detail

namespace detail {
template <typename S, typename VecQ>
void placeAll(const ModelTpl<S>& model, DataTpl<S>& data, const Eigen::MatrixBase<VecQ>& q)
{
  data.oMi[0].setIdentity();
  for (int ji : model.tree_order) placeTreeJoint(model, data, q, ji);
  for (const auto& loop : model.loops) placeJoint(model, data, q, loop.cut_joint);
}
}  // namespace detail

/// Reads q; fills data.oMi (every link), data.oMj (every joint, cut joints included) and
/// data.axis (the base-frame unit twist of every variable). q is taken as it is: the loops are
/// closed only if q closes them (`data.closed` is set only for a model without loops; use
/// solveLoopClosure to close them).
template <typename S, typename VecQ>
void updatePlacements(const ModelTpl<S>& model, DataTpl<S>& data, const Eigen::MatrixBase<VecQ>& q)
{
  detail::checkData("updatePlacements", model, data);
  detail::checkVariables("updatePlacements", "q", model, q);
  detail::placeAll(model, data, q);
  data.closed = model.loops.empty();
}

/// Reads qd and data.axis; fills data.v: V_child = V_parent + sum(axis * qd).
template <typename S, typename VecQ>
void updateVelocities(const ModelTpl<S>& model, DataTpl<S>& data, const Eigen::MatrixBase<VecQ>& qd)
{
  detail::checkData("updateVelocities", model, data);
  detail::checkVariables("updateVelocities", "qd", model, qd);
  data.v[0].setZero();
  for (int ji : model.tree_order) {
    const auto& j = model.joints[static_cast<std::size_t>(ji)];
    Vector6Tpl<S> vc = data.v[static_cast<std::size_t>(j.parent)];
    for (int var = j.var_first; var < j.varEnd(); ++var) vc += data.axis[static_cast<std::size_t>(var)] * qd[var];
    data.v[static_cast<std::size_t>(j.child)] = vc;
  }
}

namespace detail {
/// The velocity-product term of joint j's motion in its child's acceleration: the sum over its
/// variables of [V_carrier, axis] qd, V_carrier the twist of the body that carries the axis (the
/// parent, v_parent; for a universal joint's second axis also the first rotation, which adds
/// [axis_1, axis_2] qd_1 qd_2). For a spherical joint the axes turn with the child, but the
/// brackets among its own axes sum to [w, w] = 0.
template <typename S, typename VecQd>
inline Vector6Tpl<S> jointVelocityProduct(const JointTpl<S>& j, const DataTpl<S>& data,
                                          const Vector6Tpl<S>& v_parent, const Eigen::MatrixBase<VecQd>& qd)
{
  Vector6Tpl<S> w = Vector6Tpl<S>::Zero();
  for (int var = j.var_first; var < j.varEnd(); ++var) w += data.axis[static_cast<std::size_t>(var)] * qd[var];
  Vector6Tpl<S> b = spatial::bracket<S>(v_parent, w);
  if (j.type == JointType::Universal) {
    const auto& a = data.axis[static_cast<std::size_t>(j.var_first)];
    b += spatial::bracket<S>(a, data.axis[static_cast<std::size_t>(j.var_first + 1)]) *
         (qd[j.var_first] * qd[j.var_first + 1]);
  }
  return b;
}
}  // namespace detail

/// Reads qd, qdd, data.axis and data.v; fills data.a:
/// A_child = A_parent + sum(axis * qdd) + the joint's velocity-product term
/// (detail::jointVelocityProduct: sum([V_parent, axis] * qd) for a one-axis joint).
template <typename S, typename VecQ, typename VecQdd>
void updateAccelerations(const ModelTpl<S>& model, DataTpl<S>& data,
                         const Eigen::MatrixBase<VecQ>& qd, const Eigen::MatrixBase<VecQdd>& qdd)
{
  detail::checkData("updateAccelerations", model, data);
  detail::checkVariables("updateAccelerations", "qd", model, qd);
  detail::checkVariables("updateAccelerations", "qdd", model, qdd);
  data.a[0].setZero();
  for (int ji : model.tree_order) {
    const auto& j = model.joints[static_cast<std::size_t>(ji)];
    const Vector6Tpl<S>& vp = data.v[static_cast<std::size_t>(j.parent)];
    Vector6Tpl<S> ac = data.a[static_cast<std::size_t>(j.parent)];
    if (j.var_count == 1) {  // the common case, without the sum of the rates
      const int var = j.var_first;
      const auto& xi = data.axis[static_cast<std::size_t>(var)];
      ac += xi * qdd[var] + spatial::bracket<S>(vp, xi) * qd[var];
    } else if (j.var_count > 1) {
      for (int var = j.var_first; var < j.varEnd(); ++var) ac += data.axis[static_cast<std::size_t>(var)] * qdd[var];
      ac += detail::jointVelocityProduct(j, data, vp, qd);
    }
    data.a[static_cast<std::size_t>(j.child)] = ac;
  }
}

/// Velocity of the material point of a link at base-frame position x.
template <typename S>
Vector3Tpl<S> pointVelocity(const Vector6Tpl<S>& v, const Vector3Tpl<S>& x)
{
  return v.template head<3>() + v.template tail<3>().cross(x);
}

/// Acceleration of the material point at base-frame position x with velocity vx:
/// a = a_s + alpha x x + w x vx.
template <typename S>
Vector3Tpl<S> pointAcceleration(const Vector6Tpl<S>& v, const Vector6Tpl<S>& a,
                                const Vector3Tpl<S>& x, const Vector3Tpl<S>& vx)
{
  return a.template head<3>() + a.template tail<3>().cross(x) + v.template tail<3>().cross(vx);
}

/// A point of interest, `position` in the frame of `link` (the run configuration's `points`).
template <typename S> struct PointTpl {
  std::string name;
  int link = 0;
  Vector3Tpl<S> position = Vector3Tpl<S>::Zero();

  template <typename T> PointTpl<T> cast() const { return {name, link, position.template cast<T>()}; }
};

/// Position, velocity and acceleration of a point, base frame.
template <typename S> struct PointStateTpl {
  Vector3Tpl<S> position = Vector3Tpl<S>::Zero();
  Vector3Tpl<S> velocity = Vector3Tpl<S>::Zero();
  Vector3Tpl<S> acceleration = Vector3Tpl<S>::Zero();
};

using Point = PointTpl<double>;
using PointState = PointStateTpl<double>;

/// The material point of `link` at `position` (in the link's frame): its position, velocity and
/// acceleration in the base frame. Reads data.oMi, data.v, data.a (thesis eq. 32-38).
template <typename S>
PointStateTpl<S> pointState(const ModelTpl<S>& model, const DataTpl<S>& data, int link,
                            const NonDeduced<Vector3Tpl<S>>& position)
{
  detail::checkData("pointState", model, data);
  detail::checkIndex("pointState", "link", link, model.nlinks());
  const auto l = static_cast<std::size_t>(link);
  PointStateTpl<S> p;
  p.position = data.oMi[l] * position;
  p.velocity = pointVelocity<S>(data.v[l], p.position);
  p.acceleration = pointAcceleration<S>(data.v[l], data.a[l], p.position, p.velocity);
  return p;
}

/// Checks points of interest against a model: non-empty, unique names, existing links, finite
/// positions. Throws ModelError(Entity::Point, i) naming point i.
template <typename S> void checkPoints(const ModelTpl<S>& model, const std::vector<PointTpl<S>>& points)
{
  std::unordered_set<std::string_view> names;  // linear in the number of points
  names.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const auto& p = points[i];
    const int index = static_cast<int>(i);
    if (p.name.empty()) detail::throwModelError(Entity::Point, index, "point name is empty");
    if (!names.insert(p.name).second)
      detail::throwModelError(Entity::Point, index, "duplicate point name '" + p.name + "'");
    if (p.link < 0 || p.link >= model.nlinks())
      detail::throwModelError(Entity::Point, index, "point '" + p.name + "': no link " + std::to_string(p.link));
    if (!p.position.allFinite())
      detail::throwModelError(Entity::Point, index, "point '" + p.name + "': position not finite");
  }
}

/// The same for a point of interest.
template <typename S>
PointStateTpl<S> pointState(const ModelTpl<S>& model, const DataTpl<S>& data, const PointTpl<S>& point)
{
  return pointState(model, data, point.link, point.position);
}

/// Angular velocity of a link in the base frame.
template <typename S> Vector3Tpl<S> angularVelocity(const DataTpl<S>& data, int link)
{
  detail::checkIndex("angularVelocity", "link", link, static_cast<long long>(data.v.size()));
  return data.v[static_cast<std::size_t>(link)].template tail<3>();
}

/// Angular acceleration of a link in the base frame.
template <typename S> Vector3Tpl<S> angularAcceleration(const DataTpl<S>& data, int link)
{
  detail::checkIndex("angularAcceleration", "link", link, static_cast<long long>(data.a.size()));
  return data.a[static_cast<std::size_t>(link)].template tail<3>();
}

}  // namespace mixedloop
