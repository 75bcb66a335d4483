#pragma once
// The mobility check of a task at a configuration (DESIGN.md section 2): every loop group's J_u
// must have full column rank (else the loops do not determine the unknowns) and the driven columns
// must add no rank (else the driven motion violates the loops). A query: it works on a Data of its
// own and leaves the caller's untouched. Not on the hot path (allocates).
//
// What would fix a group that is not Ok (README "Mobility"): an under-determined group moves
// freely along the null space of J_u, so driving unknowns with a component there fixes it
// (`would_drive`, largest component first; `drive_set` a set of as many as are missing that
// does, picked by a pivoted QR of the null-space basis). An over-determined group has driven
// columns outside the range of J_u: those driven joints are constrained by the loop
// (`would_release`, largest first; `release_set` one set of as many as are too many). Both
// faults can hold at once (a driven joint that is not independent), and then both are given.

#include <mixedloop/loop_closure.hpp>

#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <numeric>
#include <vector>

namespace mixedloop {

/// Mobility of the loops of a task at configuration q.
struct MobilityReport {
  enum class Kind { Ok, UnderDetermined, OverDetermined };
  Kind kind = Kind::Ok;
  int group = -1;        ///< the first group that is not Ok (ActuationTpl::groups)
  int unknowns = 0;      ///< columns of the group's J_u
  int rank_unknown = 0;  ///< rank of J_u
  int rank_all = 0;      ///< rank of [J_u J_d]
  bool under_determined = false;  ///< rank of J_u below its columns (kind says UnderDetermined)
  bool over_determined = false;   ///< the driven columns add rank (alone: kind OverDetermined)
  /// Unknown variables with a component in the null space of J_u, largest first, and that
  /// component's norm (the rows of an orthonormal null-space basis: each at most 1).
  std::vector<int> would_drive;
  std::vector<double> would_drive_weight;
  std::vector<int> drive_set;  ///< (unknowns - rank of J_u) of would_drive whose driving fixes it
  /// Driven variables whose column has a component outside the range of J_u (relative to the
  /// column's norm), largest first.
  std::vector<int> would_release;
  std::vector<double> would_release_weight;
  std::vector<int> release_set;  ///< (rank_all - rank_unknown) of would_release to release
  explicit operator bool() const { return kind == Kind::Ok; }
};

namespace detail {

/// The k columns of m that a pivoted QR picks first (the most independent ones).
template <typename Mat> std::vector<int> pivotColumns(const Mat& m, int k)
{
  std::vector<int> out;
  if (k <= 0 || m.cols() == 0) return out;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(m);
  for (int i = 0; i < k && i < m.cols(); ++i) out.push_back(qr.colsPermutation().indices()[i]);
  return out;
}

/// Indices 0..n-1 with weight above `floor`, by decreasing weight (ties: index order).
inline std::vector<int> byWeight(const std::vector<double>& w, double floor)
{
  std::vector<int> idx;
  for (int i = 0; i < static_cast<int>(w.size()); ++i)
    if (w[static_cast<std::size_t>(i)] > floor) idx.push_back(i);
  std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return w[static_cast<std::size_t>(a)] > w[static_cast<std::size_t>(b)]; });
  return idx;
}

/// Fills the what-would-fix-it lists of r from the group's scaled J_u and J_d.
inline void explainMobility(const Eigen::MatrixXd& Ju, const Eigen::MatrixXd& Jd, const std::vector<int>& unknowns,
                            const std::vector<int>& driven, MobilityReport& r)
{
  constexpr double kFloor = 1e-6;  // a component below this (of a unit vector) is rounding
  const int nu = static_cast<int>(Ju.cols());
  const int ru = r.rank_unknown;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Ju, Eigen::ComputeFullU | Eigen::ComputeFullV);
  if (r.under_determined && nu > 0) {
    const Eigen::MatrixXd n = svd.matrixV().rightCols(nu - ru);  // orthonormal null-space basis
    std::vector<double> w(static_cast<std::size_t>(nu));
    for (int i = 0; i < nu; ++i) w[static_cast<std::size_t>(i)] = n.row(i).norm();
    for (int i : byWeight(w, kFloor)) {
      r.would_drive.push_back(unknowns[static_cast<std::size_t>(i)]);
      r.would_drive_weight.push_back(w[static_cast<std::size_t>(i)]);
    }
    for (int i : pivotColumns(Eigen::MatrixXd(n.transpose()), nu - ru)) r.drive_set.push_back(unknowns[static_cast<std::size_t>(i)]);
  }
  if (r.over_determined && Jd.cols() > 0) {
    const Eigen::MatrixXd u = svd.matrixU().leftCols(ru);  // the range of J_u
    const Eigen::MatrixXd out = Jd - u * (u.transpose() * Jd);
    std::vector<double> w(static_cast<std::size_t>(Jd.cols()));
    for (int d = 0; d < Jd.cols(); ++d) {
      const double nrm = Jd.col(d).norm();
      w[static_cast<std::size_t>(d)] = nrm > 0 ? out.col(d).norm() / nrm : 0.0;
    }
    for (int d : byWeight(w, kFloor)) {
      r.would_release.push_back(driven[static_cast<std::size_t>(d)]);
      r.would_release_weight.push_back(w[static_cast<std::size_t>(d)]);
    }
    for (int d : pivotColumns(out, r.rank_all - ru)) r.release_set.push_back(driven[static_cast<std::size_t>(d)]);
  }
}

}  // namespace detail

/// Checks every loop group of `task` at q (typically where the step-1 closure ended: at the
/// estimates themselves an over-constrained loop, a Bennett linkage say, has more rank than at
/// closure). `rank_tolerance` is relative to the largest pivot.
template <typename S, typename VecQ>
MobilityReport checkMobility(const ModelTpl<S>& model, const ActuationTpl<S>& task,
                             const Eigen::MatrixBase<VecQ>& q, S rank_tolerance = S(1e-9))
{
  if (task.model_id != model.id) detail::throwInvalidArgument("checkMobility", "the task was made for another Model");
  detail::checkVariables("checkMobility", "q", model, q);
  DataTpl<S> data(model, task);
  detail::placeAll(model, data, q);
  for (int gi = 0; gi < static_cast<int>(task.groups.size()); ++gi) {
    const LoopGroupTpl<S>& mg = task.groups[static_cast<std::size_t>(gi)];
    GroupDataTpl<S>& g = data.groups[static_cast<std::size_t>(gi)];
    detail::setSpinHolds(model, mg, data, g);  // their rows, at q
    detail::buildGroupJacobian(model, task, mg, data, g);
    const Eigen::Index nu = g.Ju.cols();
    MatrixXTpl<S> all(g.Ju.rows(), nu + g.Jd.cols());
    all << g.Ju, g.Jd;
    Eigen::ColPivHouseholderQR<MatrixXTpl<S>> qu(g.Ju), qa(all);
    qu.setThreshold(rank_tolerance);
    qa.setThreshold(rank_tolerance);
    MobilityReport r;
    r.group = gi;
    r.unknowns = static_cast<int>(nu);
    r.rank_unknown = nu == 0 ? 0 : static_cast<int>(qu.rank());
    r.rank_all = all.cols() == 0 ? 0 : static_cast<int>(qa.rank());
    r.under_determined = r.rank_unknown < nu;
    r.over_determined = r.rank_all > r.rank_unknown;
    if (r.under_determined)
      r.kind = MobilityReport::Kind::UnderDetermined;
    else if (r.over_determined)
      r.kind = MobilityReport::Kind::OverDetermined;
    if (!r) {
      detail::explainMobility(g.Ju.template cast<double>(), g.Jd.template cast<double>(), mg.unknowns, mg.driven, r);
      return r;
    }
  }
  return {};
}

}  // namespace mixedloop
