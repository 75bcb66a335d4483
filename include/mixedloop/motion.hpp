#pragma once
// Prescribed motion of the driven joints: on step k (from 1) a driven variable is at
// position + (k - 1) * increment, with constant rate and acceleration (each step is an instant, as
// in the thesis; positions are not integrated from the rates).

#include <mixedloop/errors.hpp>
#include <mixedloop/model.hpp>

#include <vector>

namespace mixedloop {

template <typename S> struct DrivenMotionTpl {
  int variable = -1;  ///< index into q
  S position = S(0);  ///< on step 1
  S increment = S(0); ///< per step
  S velocity = S(0);
  S acceleration = S(0);

  template <typename T> DrivenMotionTpl<T> cast() const
  {
    return {variable, T(position), T(increment), T(velocity), T(acceleration)};
  }
};

using DrivenMotion = DrivenMotionTpl<double>;

/// Writes the driven entries of q, qd, qdd for step `step` (1-based). Throws
/// std::invalid_argument for vectors of different sizes or a variable index outside them.
template <typename S, typename VecQ, typename VecQd, typename VecQdd>
void setDrivenState(const std::vector<DrivenMotionTpl<S>>& motion, int step,
                    Eigen::MatrixBase<VecQ>& q, Eigen::MatrixBase<VecQd>& qd,
                    Eigen::MatrixBase<VecQdd>& qdd)
{
  detail::checkSize("setDrivenState", "qd", qd.size(), q.size());
  detail::checkSize("setDrivenState", "qdd", qdd.size(), q.size());
  for (const auto& m : motion) {
    detail::checkIndex("setDrivenState", "motion variable", m.variable, q.size());
    q[m.variable] = m.position + S(step - 1) * m.increment;
    qd[m.variable] = m.velocity;
    qdd[m.variable] = m.acceleration;
  }
}

}  // namespace mixedloop
