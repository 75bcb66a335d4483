// The small pivoted QR of the step loop (pivoted_qr.hpp) against Eigen's ColPivHouseholderQR and
// JacobiSVD, and the singular-value ratio of a loop group (detail::sigmaRatio) against the SVD:
// full-rank, rank-deficient, wide and tall matrices, in double and float.

#include "catch.hpp"

#include <mixedloop/mixedloop.hpp>

#include <Eigen/QR>
#include <Eigen/SVD>

#include <cmath>
#include <random>

using namespace mixedloop;
using MatrixX = MatrixXTpl<double>;
using VectorX = VectorXTpl<double>;

namespace {

template <typename T> MatrixXTpl<T> randomMatrix(int rows, int cols, std::mt19937& rng)
{
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixXTpl<T> a(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) a(r, c) = T(u(rng));
  return a;
}

/// A matrix of the given rank: a product of random factors.
MatrixX rankDeficient(int rows, int cols, int rank, std::mt19937& rng)
{
  return randomMatrix<double>(rows, rank, rng) * randomMatrix<double>(rank, cols, rng);
}

template <typename T> T relDiff(const MatrixXTpl<T>& a, const MatrixXTpl<T>& b)
{
  return (a - b).norm() / std::max(T(1e-30), b.norm());
}

}  // namespace

TEST_CASE("PivotedQR: R, rank and least-squares solutions as Eigen's ColPivHouseholderQR")
{
  std::mt19937 rng(7);
  const int shapes[][2] = {{6, 3}, {6, 6}, {12, 5}, {18, 9}, {3, 6}, {1, 1}, {6, 1}};
  for (const auto& sh : shapes) {
    for (int trial = 0; trial < 20; ++trial) {
      const MatrixX a = randomMatrix<double>(sh[0], sh[1], rng);
      detail::PivotedQRTpl<double> qr(sh[0], sh[1]);
      qr.compute(a);
      Eigen::ColPivHouseholderQR<MatrixX> ref(a);
      CAPTURE(sh[0], sh[1], trial);
      REQUIRE(qr.rank() == ref.rank());
      // The same pivot order and |R_ii| (the reflectors' signs are Eigen's convention too).
      const Eigen::Index k = std::min(a.rows(), a.cols());
      for (Eigen::Index i = 0; i < k; ++i) {
        CHECK(qr.permutation()(i) == ref.colsPermutation().indices()(i));
        CHECK(qr.matrixQR()(i, i) == Approx(ref.matrixQR()(i, i)).epsilon(1e-12));
      }
      // A P = Q R: rebuild A by applying the reflectors to R, column by column.
      MatrixX rebuilt = MatrixX::Zero(a.rows(), a.cols());
      for (Eigen::Index c = 0; c < a.cols(); ++c) {
        VectorX col = VectorX::Zero(a.rows());
        for (Eigen::Index r = 0; r <= std::min<Eigen::Index>(c, a.rows() - 1); ++r) col(r) = qr.matrixQR()(r, c);
        for (Eigen::Index i = k - 1; i >= 0; --i) detail::applyReflector(qr.matrixQR(), i, qr.hCoeffs()(i), col);
        rebuilt.col(qr.permutation()(c)) = col;
      }
      CHECK(relDiff(rebuilt, a) < 1e-14);
      // Least squares (tall or square) / a basic solution (wide): the same as Eigen's.
      const VectorX b = randomMatrix<double>(sh[0], 1, rng);
      VectorX c = b, x(sh[1]);
      detail::qrSolveInPlace(qr, c, x);
      const VectorX xr = ref.solve(b);
      CHECK(relDiff<double>(x, xr) < 1e-12);
    }
  }
}

TEST_CASE("PivotedQR: rank-deficient matrices, and the minimum-norm solve of the statics")
{
  std::mt19937 rng(11);
  for (int trial = 0; trial < 30; ++trial) {
    const int rows = 6 + 6 * (trial % 2), cols = 3 + trial % 4, rank = 1 + trial % cols;
    const MatrixX a = rankDeficient(rows, cols, rank, rng);
    detail::PivotedQRTpl<double> qr(rows, cols);
    qr.compute(a);
    CAPTURE(rows, cols, rank);
    CHECK(qr.rank() == rank);
    CHECK(Eigen::ColPivHouseholderQR<MatrixX>(a).rank() == rank);
    // Minimum-norm x of A^T x = b for a consistent b: the pseudo-inverse solution.
    const VectorX b = a.transpose() * randomMatrix<double>(rows, 1, rng);
    VectorX x(rows);
    detail::minNormSolveInPlace(qr, b, x);
    const VectorX pinv = a.transpose().jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(b);
    CHECK(relDiff<double>(x, pinv) < 1e-10);
    CHECK((a.transpose() * x - b).norm() <= 1e-12 * b.norm());
  }
  // All zero: rank 0, zero solutions.
  detail::PivotedQRTpl<double> qr(6, 3);
  qr.compute(MatrixX::Zero(6, 3));
  CHECK(qr.rank() == 0);
  VectorX c = VectorX::Ones(6), x = VectorX::Ones(3);
  detail::qrSolveInPlace(qr, c, x);
  CHECK(x.isZero(0));
}

TEST_CASE("PivotedQR in float")
{
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const MatrixXTpl<float> a = randomMatrix<float>(6, 3, rng);
    detail::PivotedQRTpl<float> qr(6, 3);
    qr.compute(a);
    const Eigen::ColPivHouseholderQR<MatrixXTpl<float>> ref(a);
    CHECK(qr.rank() == ref.rank());
    const VectorXTpl<float> b = randomMatrix<float>(6, 1, rng);
    VectorXTpl<float> c = b, x(3);
    detail::qrSolveInPlace(qr, c, x);
    CHECK(relDiff<float>(x, ref.solve(b)) < 2e-5f);
  }
}

TEST_CASE("sigmaRatio: sigma_min / sigma_max of J_u as the SVD gives, warm or cold")
{
  std::mt19937 rng(5);
  for (const int nu : {1, 2, 3, 5, 8}) {
    const int rows = 6 * ((nu + 5) / 6);
    GroupDataTpl<double> g(rows, nu, 1);
    MatrixX ju = randomMatrix<double>(rows, nu, rng);
    for (int step = 0; step < 50; ++step) {
      // A slowly moving J_u, as along a run: the last step's vectors are the warm start.
      ju += 1e-3 * randomMatrix<double>(rows, nu, rng);
      if (step % 10 == 9) ju.col(0) *= 1e-4;  // now and then much worse conditioned
      g.qr.compute(ju);
      const double s = detail::sigmaRatio(g);
      const VectorX sv = ju.jacobiSvd().singularValues();
      CAPTURE(nu, step);
      CHECK(s == Approx(sv(nu - 1) / sv(0)).epsilon(1e-12));
    }
  }
  // A singular J_u: zero.
  GroupDataTpl<double> g(6, 3, 1);
  MatrixX ju = randomMatrix<double>(6, 3, rng);
  ju.col(2) = ju.col(0) + 2 * ju.col(1);
  g.qr.compute(ju);
  CHECK(detail::sigmaRatio(g) < 1e-14);
  // Non-finite: NaN (the closure reports it as no convergence).
  ju(0, 0) = std::numeric_limits<double>::quiet_NaN();
  g.qr.compute(ju);
  CHECK(std::isnan(detail::sigmaRatio(g)));
  // More unknowns than rows: the padded triangular factor has a zero singular value.
  GroupDataTpl<double> wide(6, 8, 1);
  wide.qr.compute(randomMatrix<double>(6, 8, rng));
  CHECK(detail::sigmaRatio(wide) < 1e-14);
}
