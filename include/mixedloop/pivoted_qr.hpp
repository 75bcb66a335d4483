#pragma once
// Householder QR with column pivoting, A P = Q R, written out for the small dense matrices of the
// step loop (a loop group's scaled J_u, the transposed statics matrix of its cut joints): a few
// rows per loop and a few columns, where Eigen's blocked ColPivHouseholderQR spends several times
// the arithmetic in dispatch. Sized once; compute() and the solves allocate nothing.
//
// The reflectors, the pivot order and the rank rule are Eigen's: H_i = I - tau_i v_i v_i^T with
// v_i = (1, essential part stored below the diagonal), beta = -sign(a_ii) |a_i|, the column of
// largest remaining norm first, and the rank is the number of diagonal entries of R above
// epsilon * min(rows, cols) times the largest one.

#include <mixedloop/spatial.hpp>

#include <cmath>
#include <limits>

namespace mixedloop {
namespace detail {

template <typename S> class PivotedQRTpl {
 public:
  using MatrixX = MatrixXTpl<S>;
  using VectorX = VectorXTpl<S>;

  PivotedQRTpl() = default;
  PivotedQRTpl(Eigen::Index rows, Eigen::Index cols)
      : qr_(MatrixX::Zero(rows, cols)),
        h_(VectorX::Zero(std::min(rows, cols))),
        perm_(Eigen::VectorXi::LinSpaced(cols, 0, static_cast<int>(cols) - 1))
  {
  }

  /// Factorizes a (of the size given to the constructor).
  template <typename M> void compute(const Eigen::MatrixBase<M>& a)
  {
    const Eigen::Index rows = a.rows(), cols = a.cols();
    const Eigen::Index k = std::min(rows, cols);
    qr_ = a;
    for (Eigen::Index j = 0; j < cols; ++j) perm_.coeffRef(j) = static_cast<int>(j);
    S max_pivot = S(0);
    for (Eigen::Index i = 0; i < k; ++i) {
      // Pivot: the column of largest norm over rows i.. .
      Eigen::Index best = i;
      S best_sq = S(-1);
      for (Eigen::Index j = i; j < cols; ++j) {
        S sq = S(0);
        for (Eigen::Index r = i; r < rows; ++r) sq += qr_.coeff(r, j) * qr_.coeff(r, j);
        if (sq > best_sq) {
          best_sq = sq;
          best = j;
        }
      }
      if (best != i) {
        for (Eigen::Index r = 0; r < rows; ++r) std::swap(qr_.coeffRef(r, i), qr_.coeffRef(r, best));
        std::swap(perm_.coeffRef(i), perm_.coeffRef(best));
      }
      // The reflector that maps column i (rows i..) onto beta e_i.
      const S c0 = qr_.coeff(i, i);
      S tail_sq = S(0);
      for (Eigen::Index r = i + 1; r < rows; ++r) tail_sq += qr_.coeff(r, i) * qr_.coeff(r, i);
      S tau = S(0), beta = c0;
      if (tail_sq > (std::numeric_limits<S>::min)()) {
        beta = std::sqrt(c0 * c0 + tail_sq);
        if (c0 >= S(0)) beta = -beta;
        const S inv = S(1) / (c0 - beta);
        for (Eigen::Index r = i + 1; r < rows; ++r) qr_.coeffRef(r, i) *= inv;
        tau = (beta - c0) / beta;
      } else {
        for (Eigen::Index r = i + 1; r < rows; ++r) qr_.coeffRef(r, i) = S(0);
      }
      qr_.coeffRef(i, i) = beta;
      h_.coeffRef(i) = tau;
      max_pivot = std::max(max_pivot, std::abs(beta));
      // Applied to the columns to the right.
      if (tau != S(0))
        for (Eigen::Index j = i + 1; j < cols; ++j) {
          S dot = qr_.coeff(i, j);
          for (Eigen::Index r = i + 1; r < rows; ++r) dot += qr_.coeff(r, i) * qr_.coeff(r, j);
          dot *= tau;
          qr_.coeffRef(i, j) -= dot;
          for (Eigen::Index r = i + 1; r < rows; ++r) qr_.coeffRef(r, j) -= qr_.coeff(r, i) * dot;
        }
    }
    const S threshold = std::numeric_limits<S>::epsilon() * S(k) * max_pivot;
    rank_ = 0;
    for (Eigen::Index i = 0; i < k; ++i)
      if (std::abs(qr_.coeff(i, i)) > threshold) ++rank_;
  }

  /// R on and above the diagonal, the reflectors' essential parts below it.
  const MatrixX& matrixQR() const { return qr_; }
  /// tau_i of the reflectors.
  const VectorX& hCoeffs() const { return h_; }
  /// Column i of R P^T is column permutation()[i] of A.
  const Eigen::VectorXi& permutation() const { return perm_; }
  Eigen::Index rank() const { return rank_; }

 private:
  MatrixX qr_;
  VectorX h_;
  Eigen::VectorXi perm_;
  Eigen::Index rank_ = 0;
};

/// c <- H_i c for reflector i of a PivotedQRTpl's matrixQR `m` (acting on entries i.. of c).
template <typename M, typename C>
inline void applyReflector(const M& m, Eigen::Index i, typename M::Scalar tau, C& c)
{
  using S = typename M::Scalar;
  if (tau == S(0)) return;
  const Eigen::Index rows = m.rows();
  S dot = c.coeff(i);
  for (Eigen::Index r = i + 1; r < rows; ++r) dot += m.coeff(r, i) * c.coeff(r);
  dot *= tau;
  c.coeffRef(i) -= dot;
  for (Eigen::Index r = i + 1; r < rows; ++r) c.coeffRef(r) -= m.coeff(r, i) * dot;
}

/// Least-squares solve of A x = c on a computed factorization, in place: `c` (rows) is
/// overwritten, `x` (cols) receives the basic solution over the numerical rank.
template <typename S, typename C, typename X>
void qrSolveInPlace(const PivotedQRTpl<S>& qr, C& c, X& x)
{
  const auto& m = qr.matrixQR();
  const Eigen::Index rank = qr.rank();
  for (Eigen::Index i = 0; i < rank; ++i) applyReflector(m, i, qr.hCoeffs().coeff(i), c);
  for (Eigen::Index i = rank - 1; i >= 0; --i) {
    S acc = c.coeff(i);
    for (Eigen::Index j = i + 1; j < rank; ++j) acc -= m.coeff(i, j) * c.coeff(j);
    c.coeffRef(i) = acc / m.coeff(i, i);
  }
  x.setZero();
  const auto& perm = qr.permutation();
  for (Eigen::Index i = 0; i < rank; ++i) x.coeffRef(perm.coeff(i)) = c.coeff(i);
}

/// Minimum-norm solution of A x = b from a factorization of A^T, in place: A^T P = Q R, so
/// R^T (Q^T x) = P^T b; x = Q [R^-T P^T b; 0].
template <typename S, typename B, typename X>
void minNormSolveInPlace(const PivotedQRTpl<S>& qr, const B& b, X& x)
{
  const auto& m = qr.matrixQR();
  const Eigen::Index rank = qr.rank();
  const auto& perm = qr.permutation();
  x.setZero();
  // R^T y = P^T b by forward substitution, then x = H_0 ... H_{rank-1} (y, 0).
  for (Eigen::Index i = 0; i < rank; ++i) {
    S v = b.coeff(perm.coeff(i));
    for (Eigen::Index j = 0; j < i; ++j) v -= m.coeff(j, i) * x.coeff(j);
    x.coeffRef(i) = v / m.coeff(i, i);
  }
  for (Eigen::Index i = rank - 1; i >= 0; --i) applyReflector(m, i, qr.hCoeffs().coeff(i), x);
}

}  // namespace detail
}  // namespace mixedloop
