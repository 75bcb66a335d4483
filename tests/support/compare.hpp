#pragma once
// Compares the library's joint variables with a closed form given as absolute coordinates and a
// VariableMap per joint variable (mechanisms.hpp).

#include "common.hpp"
#include "mechanisms.hpp"

#include <algorithm>
#include <sstream>
#include <vector>

namespace mixedloop {
namespace test {

/// Expected (q, qd, qdd) of one variable from the closed-form coordinates.
inline Motion1 mapped(const VariableMap& v, const std::vector<Motion1>& coords)
{
  Motion1 out{v.constant, 0, 0};
  for (std::size_t k = 0; k < coords.size(); ++k) {
    out.q += v.coeff[k] * coords[k].q;
    out.qd += v.coeff[k] * coords[k].qd;
    out.qdd += v.coeff[k] * coords[k].qdd;
  }
  return out;
}

/// Largest error, relative to max(1, |expected|), of q (angles modulo 2 pi), qd and qdd over
/// every mapped variable; `worst` names it.
template <typename S, typename V>
double closedFormError(const ModelTpl<S>& m, const V& q, const V& qd, const V& qdd,
                       const std::vector<VariableMap>& maps, const std::vector<Motion1>& coords,
                       std::string* worst = nullptr)
{
  double err = 0;
  for (const auto& vm : maps) {
    const Motion1 e = mapped(vm, coords);
    const int i = var(m, vm.joint, vm.s);
    const double dq = vm.s ? double(q[i]) - e.q : angleDiff(double(q[i]), e.q);
    const double terms[3] = {std::abs(dq) / std::max(1.0, std::abs(e.q)),
                             std::abs(double(qd[i]) - e.qd) / std::max(1.0, std::abs(e.qd)),
                             std::abs(double(qdd[i]) - e.qdd) / std::max(1.0, std::abs(e.qdd))};
    for (int k = 0; k < 3; ++k)
      if (terms[k] > err) {
        err = terms[k];
        if (worst) {
          std::ostringstream os;
          os << "joint " << vm.joint << (vm.s ? " s" : " theta") << ", "
             << (k == 0 ? "q" : k == 1 ? "qd" : "qdd") << ": got "
             << (k == 0 ? double(q[i]) : k == 1 ? double(qd[i]) : double(qdd[i])) << ", expected "
             << (k == 0 ? e.q : k == 1 ? e.qd : e.qdd);
          *worst = os.str();
        }
      }
  }
  return err;
}

/// q with every unknown set from the closed form and then offset by +-`offset` (alternating),
/// as an estimate; the driven entries from the closed form too.
template <typename S>
VectorXTpl<S> estimateFrom(const ModelTpl<S>& m, const ActuationTpl<S>& task,
                           const std::vector<VariableMap>& maps, const std::vector<Motion1>& coords,
                           double offset)
{
  VectorXTpl<S> q = VectorXTpl<S>::Zero(m.nv());
  int k = 0;
  for (const auto& vm : maps) {
    const int i = var(m, vm.joint, vm.s);
    const bool driven = task.isDriven(i);
    q[i] = S(mapped(vm, coords).q + (driven ? 0.0 : (k++ % 2 ? -offset : offset)));
  }
  return q;
}

}  // namespace test
}  // namespace mixedloop
