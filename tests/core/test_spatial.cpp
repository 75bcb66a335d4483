#include "catch.hpp"
#include "support/common.hpp"  // TEMPLATE_TEST_CASE under Catch2 3

#include <mixedloop/spatial.hpp>

#include <limits>

using namespace mixedloop;

TEST_CASE("logSO3 inverts the exponential, including near a half turn")
{
  for (double angle : {0.0, 1e-9, 1e-5, 0.3, 2.0, 3.0, M_PI - 1e-7, M_PI}) {
    const Vector3 axis = Vector3(0.3, -0.5, 0.8).normalized();
    const Matrix3 r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Vector3 w = spatial::logSO3<double>(r);
    CHECK(w.norm() == Approx(angle).margin(1e-12));
    const Matrix3 back = Eigen::AngleAxisd(w.norm(), w.norm() > 0 ? Vector3(w.normalized()) : axis).toRotationMatrix();
    CHECK((back - r).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("adjoint maps a twist between frames and the bracket is a commutator")
{
  Transform t = Transform::Identity();
  t.linear() = Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
  t.translation() = Vector3(0.5, -1.0, 2.0);
  Vector6 xi;
  xi << 0.1, 0.2, -0.3, 0.4, -0.5, 0.6;
  // hat(Ad(T) xi) = T hat(xi) T^-1
  auto hat = [](const Vector6& x) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
    m.topLeftCorner<3, 3>() = spatial::skew<double>(x.tail<3>());
    m.topRightCorner<3, 1>() = x.head<3>();
    return m;
  };
  const Eigen::Matrix4d lhs = hat(spatial::adjoint<double>(t, xi));
  const Eigen::Matrix4d rhs = t.matrix() * hat(xi) * t.inverse().matrix();
  CHECK((lhs - rhs).cwiseAbs().maxCoeff() < 1e-14);
  Vector6 eta;
  eta << -0.2, 0.1, 0.7, 0.3, 0.9, -0.1;
  const Eigen::Matrix4d br = hat(spatial::bracket<double>(xi, eta));
  CHECK((br - (hat(xi) * hat(eta) - hat(eta) * hat(xi))).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("rotationZTo turns z onto any axis")
{
  for (const Vector3& a : {Vector3(0, 0, 1), Vector3(0, 0, -1), Vector3(1, 0, 0), Vector3(0.2, -0.9, 0.1)}) {
    const Matrix3 r = spatial::rotationZTo<double>(a.normalized());
    CHECK((r * Vector3::UnitZ() - a.normalized()).norm() < 1e-14);
    CHECK((r.transpose() * r - Matrix3::Identity()).norm() < 1e-14);
    CHECK(r.determinant() == Approx(1.0));
  }
}

TEMPLATE_TEST_CASE("logSO3 in double and float: the rotation vector, half turns included",
                   "[spatial]", double, float)
{
  using T = TestType;
  // Accuracy of the rotation vector: a few eps of T; near a half turn the axis comes from the
  // symmetric part, where the angle's error is of order sqrt(eps) for a perturbation of the
  // matrix but the matrices here are exact rotations, so 100 eps covers it.
  const double tol = 100 * double(std::numeric_limits<T>::epsilon());
  for (double angle : {0.0, 1e-3, 0.3, 2.0, 3.0, M_PI - 1e-3, M_PI}) {
    for (const Vector3& axis : {Vector3(0.3, -0.5, 0.8), Vector3(0, 0, 1), Vector3(-1, 0, 0)}) {
      const Vector3 u = axis.normalized();
      const Matrix3Tpl<T> r = Eigen::AngleAxisd(angle, u).toRotationMatrix().cast<T>();
      const Vector3Tpl<T> w = spatial::logSO3<T>(r);
      INFO("angle " << angle << ", axis " << u.transpose() << ", got " << w.transpose());
      CHECK(std::abs(double(w.norm()) - angle) < tol);
      // The vector itself (at a half turn, +-axis are both right).
      const double err = std::min((w.template cast<double>() - angle * u).norm(),
                                  angle > 3.14 ? (w.template cast<double>() + angle * u).norm() : 1e9);
      CHECK(err < tol);
    }
  }
}
