#pragma once
// The mobility check of a task at a configuration (DESIGN.md section 2): every loop group's J_u
// must have full column rank (else the loops do not determine the unknowns) and the driven columns
// must add no rank (else the driven motion violates the loops). A query: it works on a Data of its
// own and leaves the caller's untouched. Not on the hot path (allocates).

#include <mixedloop/loop_closure.hpp>

#include <Eigen/QR>

namespace mixedloop {

/// Mobility of the loops of a task at configuration q.
struct MobilityReport {
  enum class Kind { Ok, UnderDetermined, OverDetermined };
  Kind kind = Kind::Ok;
  int group = -1;        ///< the first group that is not Ok (ActuationTpl::groups)
  int unknowns = 0;      ///< columns of the group's J_u
  int rank_unknown = 0;  ///< rank of J_u
  int rank_all = 0;      ///< rank of [J_u J_d]
  explicit operator bool() const { return kind == Kind::Ok; }
};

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
    if (r.rank_unknown < nu)
      r.kind = MobilityReport::Kind::UnderDetermined;
    else if (r.rank_all > r.rank_unknown)
      r.kind = MobilityReport::Kind::OverDetermined;
    if (!r) return r;
  }
  return {};
}

}  // namespace mixedloop
