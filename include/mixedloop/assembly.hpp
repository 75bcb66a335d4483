#pragma once
// Assembly without estimates: the distinct closed poses (assembly branches) of a task's loops at
// given driven values, found by multi-start Newton. Each start is closed by solveLoopClosure
// after resetWarmStart; the starts are the caller's estimates, then a deterministic
// low-discrepancy (Halton) set over the unknowns: angles in [-pi, pi), lengths in [-2 L, 2 L)
// with L the group's length scale. The closed poses are deduplicated (angles modulo 2 pi,
// lengths relative to L, idle spins left out: detail::branchCoordinates) and ordered
// lexicographically by those coordinates (angles wrapped to [-pi, pi)), so that a branch index
// does not depend on the estimates. A query: not on the hot
// path (allocates); the Data is a workspace and is left neither warm nor closed at a branch.

#include <mixedloop/loop_closure.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace mixedloop {

struct AssemblyOptions {
  /// Sampled starts tried besides the caller's estimates: the cost is at most (1 + max_starts)
  /// closures of max_iterations Newton steps each.
  int max_starts = 64;
  /// Two closed poses are one branch when every unknown angle differs by at most this (radians,
  /// modulo 2 pi) and every unknown length by at most this times L.
  double same_tolerance = 1e-6;
  /// A start counts as closed when every group's scaled residual is at most the larger of the
  /// solver tolerance and this (the run's bound on an accepted closure).
  double residual_bound = 1e-9;
};

template <typename S> struct AssemblyPoseTpl {
  VectorXTpl<S> q;       ///< the closed pose: the caller's driven values, the unknowns found
  S sigma_min = S(0);    ///< the smallest sigma_min / sigma_max over the groups there
  int start = 0;         ///< the first start that reached it (0: the caller's estimates)
};

template <typename S> struct AssemblyResultTpl {
  std::vector<AssemblyPoseTpl<S>> poses;  ///< the distinct closed poses, in branch order
  int starts = 0;                         ///< starts tried
  /// The start that stayed least open when none closed (or the best one anyway): its largest
  /// scaled residual over the groups, and that loop's residual in length units (solver.csv's).
  S closest_scaled = S(0);
  S closest_residual = S(0);
  int closest_loop = -1;
};

using AssemblyPose = AssemblyPoseTpl<double>;
using AssemblyResult = AssemblyResultTpl<double>;

namespace detail {

/// The k-th point (k >= 1) of the Halton sequence in base b, in [0, 1).
inline double halton(int k, int b)
{
  double f = 1, r = 0;
  for (int i = k; i > 0; i /= b) {
    f /= b;
    r += f * (i % b);
  }
  return r;
}

/// The first n primes (the Halton bases).
inline std::vector<int> firstPrimes(int n)
{
  std::vector<int> p;
  for (int c = 2; static_cast<int>(p.size()) < n; ++c) {
    bool prime = true;
    for (int d : p) {
      if (d * d > c) break;
      if (c % d == 0) {
        prime = false;
        break;
      }
    }
    if (prime) p.push_back(c);
  }
  return p;
}

/// An angle wrapped to [-pi, pi).
template <typename S> S wrapAngle(S a)
{
  const S two_pi = S(2 * 3.14159265358979323846);
  S w = a - two_pi * std::floor((a + S(3.14159265358979323846)) / two_pi);
  if (w >= S(3.14159265358979323846)) w -= two_pi;
  return w;
}

/// Per variable: the length scale of the group whose unknown it is (1 for the others).
template <typename S> std::vector<S> unknownScales(const ModelTpl<S>& model, const ActuationTpl<S>& task)
{
  std::vector<S> scale(static_cast<std::size_t>(model.nv()), S(1));
  for (const auto& g : task.groups)
    for (int v : g.unknowns) scale[static_cast<std::size_t>(v)] = g.scale;
  return scale;
}

/// The difference a - b of unknown v: angles modulo 2 pi, lengths over L, rotation-vector
/// components as they are (a closed spherical joint's rotation vector is the logarithm, of angle
/// at most pi).
template <typename S>
S unknownDifference(const ModelTpl<S>& model, const std::vector<S>& scale, int v, S a, S b)
{
  const VariableKind kind = model.variables[static_cast<std::size_t>(v)].kind;
  if (kind == VariableKind::Theta) return wrapAngle(a - b);
  if (kind == VariableKind::Rotation) return a - b;
  return (a - b) / scale[static_cast<std::size_t>(v)];
}

/// The largest scaled residual over the groups after a closure, and the loop and unscaled
/// residual of the worst loop.
template <typename S>
S largestGroupResidual(const ActuationTpl<S>& task, const DataTpl<S>& data, int& loop, S& residual)
{
  S worst = S(-1);
  for (const auto& g : task.groups) {
    S sq = S(0);
    int gl = -1;
    S gr = S(-1);
    for (int l : g.loops) {
      const S r = data.loops[static_cast<std::size_t>(l)].residual;
      sq += (r / g.scale) * (r / g.scale);
      if (!(r <= gr)) {
        gr = r;
        gl = l;
      }
    }
    const S scaled = std::sqrt(sq);
    if (!(scaled <= worst)) {
      worst = scaled;
      loop = gl;
      residual = gr;
    }
  }
  return worst < S(0) ? S(0) : worst;
}

/// A closed pose's coordinates for telling branches apart, and which are angles (compared modulo
/// 2 pi): each unknown (lengths over L), except that the ball joints of an idle spin give, in
/// place of their rotation vectors, the direction of the rod in the frame of the joint's side
/// that does not spin: the spin leaves it alone, so that poses that differ by spins alone are one
/// branch. Reads the placements of the pose in data.
template <typename S>
void branchCoordinates(const ModelTpl<S>& model, const ActuationTpl<S>& task, const DataTpl<S>& data,
                       const VectorXTpl<S>& x, const std::vector<S>& scale, std::vector<S>& out,
                       std::vector<char>& angle)
{
  out.clear();
  angle.clear();
  std::vector<const IdleSpin*> spin_of(model.joints.size(), nullptr);
  for (const auto& g : task.groups)
    for (const auto& spin : g.idle_spins) {
      spin_of[static_cast<std::size_t>(spin.joint)] = &spin;
      spin_of[static_cast<std::size_t>(spin.other_joint)] = &spin;
    }
  for (int v : task.unknown_variables) {
    const Variable& var = model.variables[static_cast<std::size_t>(v)];
    const IdleSpin* spin = spin_of[static_cast<std::size_t>(var.joint)];
    if (!spin) {
      out.push_back(var.kind == VariableKind::Theta || var.kind == VariableKind::Rotation
                        ? S(x[v]) : S(x[v]) / scale[static_cast<std::size_t>(v)]);
      angle.push_back(var.kind == VariableKind::Theta);
      continue;
    }
    if (var.index != 0) continue;
    const int j = var.joint, other = j == spin->joint ? spin->other_joint : spin->joint;
    const auto& jt = model.joints[static_cast<std::size_t>(j)];
    const Vector3Tpl<S> d = data.oMj[static_cast<std::size_t>(other)].translation() - data.oMj[static_cast<std::size_t>(j)].translation();
    const bool child_spins = std::find(spin->links.begin(), spin->links.end(), jt.child) != spin->links.end();
    const Matrix3Tpl<S> frame = child_spins
                                    ? Matrix3Tpl<S>(data.oMi[static_cast<std::size_t>(jt.parent)].linear() * jt.pre.linear())
                                    : Matrix3Tpl<S>(data.oMj[static_cast<std::size_t>(j)].linear());
    const Vector3Tpl<S> u = frame.transpose() * d / std::max(d.norm(), std::numeric_limits<S>::min());
    for (int k = 0; k < 3; ++k) {
      out.push_back(u[k]);
      angle.push_back(0);
    }
  }
}

}  // namespace detail

/// Distance of pose a from pose b over the unknowns of `task` for which `use` is true (all when
/// `use` is empty): the root sum of squares of the angle differences (modulo 2 pi) and length
/// differences over L.
template <typename S>
S assemblyDistance(const ModelTpl<S>& model, const ActuationTpl<S>& task, const VectorXTpl<S>& a,
                   const VectorXTpl<S>& b, const std::vector<char>& use = {})
{
  const std::vector<S> scale = detail::unknownScales(model, task);
  S sq = S(0);
  for (int v : task.unknown_variables) {
    if (!use.empty() && !use[static_cast<std::size_t>(v)]) continue;
    const S d = detail::unknownDifference(model, scale, v, a[v], b[v]);
    sq += d * d;
  }
  return std::sqrt(sq);
}

/// The distinct closed poses of the loops of `task` at the driven entries of q, with q's unknown
/// entries as the first start (see the top of this header). q is not changed; `data` (made for
/// model and task) is the workspace. Every group must close at once for a start to count; the
/// branches are whole poses (with several independent groups, the combinations the starts
/// reached). A pose is kept whether or not it is a dead point (sigma_min is reported): an
/// under-determined loop closes on a continuum of poses, every start giving another.
template <typename S, typename VecQ>
AssemblyResultTpl<S> findAssemblies(const ModelTpl<S>& model, const ActuationTpl<S>& task, DataTpl<S>& data,
                                    const Eigen::MatrixBase<VecQ>& q, const SolverSettingsTpl<S>& settings = {},
                                    const AssemblyOptions& options = {})
{
  detail::checkTask("findAssemblies", model, task, data);
  detail::checkVariables("findAssemblies", "q", model, q);
  if (options.max_starts < 0) detail::throwInvalidArgument("findAssemblies", "max_starts is negative");
  AssemblyResultTpl<S> out;
  out.closest_scaled = std::numeric_limits<S>::infinity();
  const int nu = task.nu();
  const std::vector<S> scale = detail::unknownScales(model, task);
  const std::vector<int> bases = detail::firstPrimes(nu);
  const S pi = S(3.14159265358979323846);
  const S bound = std::max(settings.tolerance, S(options.residual_bound));
  VectorXTpl<S> x = q;
  std::vector<std::vector<S>> known;  // branchCoordinates of each pose found
  std::vector<S> coordinates;
  std::vector<char> angle;
  const int last = nu == 0 ? 0 : options.max_starts;  // nothing to sample without unknowns
  for (int k = 0; k <= last; ++k) {
    x = q;
    if (k > 0)
      for (int i = 0; i < nu; ++i) {
        const int v = task.unknown_variables[static_cast<std::size_t>(i)];
        const S h = S(detail::halton(k, bases[static_cast<std::size_t>(i)]));
        x[v] = isAngle(model.variables[static_cast<std::size_t>(v)].kind)
                   ? -pi + S(2) * pi * h
                   : scale[static_cast<std::size_t>(v)] * (S(4) * h - S(2));
      }
    resetWarmStart(data);
    (void)solveLoopClosure(model, task, data, x, settings);
    ++out.starts;
    int loop = -1;
    S residual = S(0);
    const S worst = detail::largestGroupResidual(task, data, loop, residual);
    if (worst < out.closest_scaled) {
      out.closest_scaled = worst;
      out.closest_residual = residual;
      out.closest_loop = loop;
    }
    if (!(worst <= bound) || !x.allFinite()) continue;
    for (int v : task.unknown_variables)
      if (model.variables[static_cast<std::size_t>(v)].kind == VariableKind::Theta) x[v] = detail::wrapAngle(x[v]);
    detail::branchCoordinates(model, task, data, x, scale, coordinates, angle);
    bool seen = false;
    for (const auto& p : known) {
      bool same = true;
      for (std::size_t i = 0; i < p.size() && same; ++i) {
        const S d = angle[i] ? detail::wrapAngle(S(coordinates[i] - p[i])) : S(coordinates[i] - p[i]);
        same = std::abs(d) <= S(options.same_tolerance);
      }
      if ((seen = same)) break;
    }
    if (seen) continue;
    known.push_back(coordinates);
    AssemblyPoseTpl<S> pose;
    pose.q = x;
    pose.sigma_min = std::numeric_limits<S>::infinity();
    for (const auto& ls : data.loops) pose.sigma_min = std::min(pose.sigma_min, ls.sigma_min);
    if (data.loops.empty()) pose.sigma_min = S(1);
    pose.start = k;
    out.poses.push_back(pose);
  }
  resetWarmStart(data);
  // Branch order: lexicographic over the branch coordinates (angles wrapped, lengths / L, an idle
  // rod's directions); poses closer than the tolerance in a coordinate compare equal there.
  const S tol = S(options.same_tolerance);
  std::vector<std::size_t> order(out.poses.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    for (std::size_t i = 0; i < known[a].size(); ++i)
      if (std::abs(known[a][i] - known[b][i]) > tol) return known[a][i] < known[b][i];
    return false;
  });
  std::vector<AssemblyPoseTpl<S>> sorted;
  sorted.reserve(order.size());
  for (std::size_t i : order) sorted.push_back(out.poses[i]);
  out.poses = std::move(sorted);
  return out;
}

}  // namespace mixedloop
