#pragma once
// The workspace of the algorithms for one (Model, task) pair: everything sized in the
// constructor, so that the per-step functions never allocate. It also holds the state that the
// steps carry from one to the next, the warm start of the loop closure (resetWarmStart), and
// what the last kinematics call left (whether the loops are closed), which the dynamics checks.

#include <mixedloop/actuation.hpp>
#include <mixedloop/errors.hpp>
#include <mixedloop/model.hpp>
#include <mixedloop/pivoted_qr.hpp>

#include <Eigen/SVD>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

namespace mixedloop {

enum class SolveStatus {
  Ok,
  NoConvergence,  ///< the loop did not close within the iteration limit
  DeadPoint,      ///< the loop Jacobian lost rank (sigma_min / sigma_max below the tolerance)
};

inline const char* toString(SolveStatus s)
{
  switch (s) {
    case SolveStatus::Ok: return "ok";
    case SolveStatus::NoConvergence: return "no convergence";
    case SolveStatus::DeadPoint: return "dead point";
  }
  return "?";
}

/// Position solve report of one loop on the last step.
template <typename S> struct LoopReportTpl {
  int iterations = 0;
  S residual = S(0);   ///< norm of (translation, L * rotation vector) of the loop transform
  S sigma_min = S(0);  ///< smallest singular value of the group's scaled J_u over the largest
  /// Continuation substeps the step took beyond its own (0: the step was closed in one piece).
  int substeps = 0;
  /// The step crossed a change point (a bifurcation where two assembly branches meet, as a
  /// parallelogram folding flat), staying on the branch it was on.
  bool change_point = false;
};

/// Workspace of one loop group: the scaled loop Jacobian and its factorization. Rows of loop l are
/// (translation / L, rotation), columns of prismatic variables are multiplied by L, with L the
/// group's length scale, so that the system and its singular values do not depend on units.
template <typename S> struct GroupDataTpl {
  using MatrixX = MatrixXTpl<S>;
  using VectorX = VectorXTpl<S>;

  MatrixX Ju;      ///< rows x unknowns
  MatrixX Jd;      ///< rows x driven
  VectorX rhs;     ///< rows
  VectorX x;       ///< unknowns
  VectorX xd;      ///< driven values, scaled
  MatrixX R;       ///< unknowns x unknowns: workspace of the singular values of the triangular factor
  detail::PivotedQRTpl<S> qr;
  Eigen::JacobiSVD<MatrixX> svd;
  /// Warm start: the driven and unknown values (unscaled) at the last closed solution, whose J_d
  /// and factorization of J_u are still in this workspace; `warm` when they are valid.
  VectorX last_driven;
  VectorX last_unknown;
  bool warm = false;
  /// Right singular vectors of J_u's triangular factor from the last step (where the Jacobi sweeps
  /// of detail::sigmaRatio start).
  MatrixX V;
  /// The length scale L of the rows in use: the task's (from the zero pose) until a cold closure
  /// assembles the loops, then the size of the assembled loops (detail::assembledScale).
  S scale = S(1);
  /// sigma_min / sigma_max at the last closed solution.
  S sigma = S(1);
  /// Continuation workspace: the driven values at the start of the step and the step's target,
  /// the unknowns of the line search's base point and of the predicted start.
  VectorX from_driven;
  VectorX to_driven;
  VectorX base;
  VectorX predicted;
  VectorX turns;  ///< the whole turns taken off each revolute unknown while it is iterated
  /// J_u at the last closed solution and J_u_last^T J_u: the sign of its determinant tells a
  /// change point crossed between two solutions.
  MatrixX Ju_last;
  MatrixX Ju_oriented;
  MatrixX gram;
  /// Per idle spin (LoopGroupTpl::idle_spins), the unit vectors of its hold, set where a cold
  /// step starts: e fixed in the frame after the spherical joint's rotation, normal to the rod,
  /// and n fixed in the frame before it; the hold is (R e) . n = 0, R the joint's rotation.
  std::vector<Vector3Tpl<S>> spin_e;
  std::vector<Vector3Tpl<S>> spin_n;

  GroupDataTpl(int rows, int nu, int nd, int idle_spins = 0)
      : Ju(MatrixX::Zero(rows, nu)),
        Jd(MatrixX::Zero(rows, nd)),
        rhs(VectorX::Zero(rows)),
        x(VectorX::Zero(nu)),
        xd(VectorX::Zero(nd)),
        R(MatrixX::Zero(nu, nu)),
        qr(rows, nu),
        svd(nu, nu),
        last_driven(VectorX::Zero(nd)),
        last_unknown(VectorX::Zero(nu)),
        V(MatrixX::Identity(nu, nu)),
        from_driven(VectorX::Zero(nd)),
        to_driven(VectorX::Zero(nd)),
        base(VectorX::Zero(nu)),
        predicted(VectorX::Zero(nu)),
        turns(VectorX::Zero(nu)),
        Ju_last(MatrixX::Zero(rows, nu)),
        Ju_oriented(MatrixX::Zero(rows, nu)),
        gram(MatrixX::Zero(nu, nu)),
        spin_e(static_cast<std::size_t>(idle_spins), Vector3Tpl<S>::UnitY()),
        spin_n(static_cast<std::size_t>(idle_spins), Vector3Tpl<S>::UnitZ())
  {
  }
};

/// Workspace of the statics of one loop group: the passive-joint conditions A w = b on the
/// wrenches w of its cut joints (per loop: force, and moment about the cut joint's origin divided
/// by the task's length scale), solved through a QR of A^T; where A leaves a null space (a planar
/// loop's out-of-plane components), the solution of least squares over the reactions of the
/// loops' joints (dynamics.hpp).
template <typename S> struct GroupStaticsTpl {
  using MatrixX = MatrixXTpl<S>;
  using VectorX = VectorXTpl<S>;

  MatrixX At;   ///< (6 loops) x unknowns: A transposed
  VectorX b;    ///< unknowns
  VectorX w;    ///< 6 loops: the scaled cut-joint wrenches
  detail::PivotedQRTpl<S> qr;
  /// Where the statics is indeterminate: H of the reactions' squared sum w^T H w + 2 g^T w, then
  /// its Cholesky factor; g, then L^-1 g (dynamics.hpp).
  MatrixX hessian;
  VectorX gradient;
  VectorX loop_sums;  ///< 10 per loop: the sums its block of H is made of
  VectorX self_stress;  ///< 6 loops: one direction of A's null space (computeReactionFreedoms)

  GroupStaticsTpl(int nu, int nl)
      : At(MatrixX::Zero(6 * nl, nu)), b(VectorX::Zero(nu)), w(VectorX::Zero(6 * nl)), qr(6 * nl, nu),
        hessian(MatrixX::Zero(6 * nl, 6 * nl)), gradient(VectorX::Zero(6 * nl)),
        loop_sums(VectorX::Zero(10 * nl)), self_stress(VectorX::Zero(6 * nl))
  {
  }
};

template <typename S> struct DataTpl {
  using Scalar = S;
  using Vector3 = Vector3Tpl<S>;
  using Vector6 = Vector6Tpl<S>;
  using Transform = TransformTpl<S>;

  std::uint64_t model_id = 0;  ///< the Model this Data was made for
  std::uint64_t task_id = 0;   ///< the task (ActuationTpl::id), 0 for a Data of the tree only

  std::vector<Transform> oMi;  ///< per link: 0_T_i, the link frame in the base frame
  std::vector<Transform> oMj;  ///< per joint: 0_T_parent * pre * Motion(q), the moving joint frame
  std::vector<Vector6> axis;   ///< per variable: the unit twist of its joint axis, base frame
  std::vector<Vector6> v;      ///< per link: spatial velocity (v at the base origin, w), base frame
  std::vector<Vector6> a;      ///< per link: spatial acceleration, base frame
  std::vector<GroupDataTpl<S>> groups;
  std::vector<LoopReportTpl<S>> loops;
  /// Whether the placements are at a closed configuration: set by solveLoopClosure (true when
  /// every loop closed), and by updatePlacements (true only for a model without loops). The
  /// dynamics and the driven Jacobian refuse a Data whose loops are not closed. A caller who
  /// places a configuration closed by other means (a state read from another program) may set it.
  bool closed = false;

  // Dynamics (dynamics.hpp). Wrenches are (force, moment); `*0` ones take the moment about the
  // base origin, so that they pair with the twists above.
  std::vector<Vector6> net0;      ///< per link: the wrench its joints must apply (inertial - gravity - loads)
  std::vector<Vector6> joint0;    ///< per joint: wrench of the parent on the child
  std::vector<Vector6> reaction;  ///< per joint: the same, moment about the joint origin, base frame
  std::vector<Vector3> joint_origin;  ///< per joint: its origin (fixed in the parent), base frame
  VectorXTpl<S> effort;           ///< per variable: the reaction's component along the joint axis
  std::vector<GroupStaticsTpl<S>> statics;
  /// Per joint, 6 x (rows - nu of its loop group, 0 for a joint on no indeterminate loop): how the
  /// self-stresses of the group (the null space of its statics) change the joint's reaction
  /// (force; moment about the joint's origin divided by the group's loop size), base frame. The
  /// components they change are a convention of the statics' rule, not a result. Filled by
  /// computeReactionFreedoms; `reaction_freedom_current` says whether it is of the last
  /// computeDynamics.
  std::vector<MatrixXTpl<S>> reaction_freedom;
  bool reaction_freedom_current = false;
  /// d/dt (kinetic + potential energy) of the last computeDynamics, and the sum of the magnitudes
  /// of its terms (for the power self-check).
  S energy_rate = S(0);
  S energy_rate_scale = S(0);

  // Jacobians (jacobians.hpp).
  /// nv x nd: S, qd = S qd_d, the workspace of computePointJacobian and computeFrameJacobian,
  /// sized on their first call (empty until then: nv x nd is quadratic in the size of a chain
  /// driven at every joint, and most Data never need it).
  MatrixXTpl<S> driven_jacobian;
  MatrixXTpl<S> tree_jacobian;    ///< 6 x nv: workspace of the point and frame Jacobians

  /// A Data for `model` and the task `task`, which must have been made for that model.
  DataTpl(const ModelTpl<S>& model, const ActuationTpl<S>& task) : DataTpl(model, &task) {}

  /// A Data for the tree kinematics of `model` only (placements, velocities, accelerations,
  /// tree Jacobians): no task, so nothing that closes loops or needs driven variables.
  explicit DataTpl(const ModelTpl<S>& model) : DataTpl(model, nullptr) {}

 private:
  DataTpl(const ModelTpl<S>& model, const ActuationTpl<S>* task)
      : model_id(model.id),
        task_id(task ? task->id : 0),
        oMi(model.links.size(), Transform::Identity()),
        oMj(model.joints.size(), Transform::Identity()),
        axis(model.variables.size(), Vector6::Zero()),
        v(model.links.size(), Vector6::Zero()),
        a(model.links.size(), Vector6::Zero()),
        loops(model.loops.size()),
        net0(model.links.size(), Vector6::Zero()),
        joint0(model.joints.size(), Vector6::Zero()),
        reaction(model.joints.size(), Vector6::Zero()),
        joint_origin(model.joints.size(), Vector3::Zero()),
        effort(VectorXTpl<S>::Zero(model.nv())),
        tree_jacobian(MatrixXTpl<S>::Zero(6, model.nv()))
  {
    if (!task) return;
    if (task->model_id != model.id)
      detail::throwInvalidArgument("Data", "the task was made for another Model");
    groups.reserve(task->groups.size());
    statics.reserve(task->groups.size());
    reaction_freedom.assign(model.joints.size(), MatrixXTpl<S>::Zero(6, 0));
    for (const auto& g : task->groups) {
      groups.emplace_back(g.rows(), g.nu(), g.nd(), static_cast<int>(g.idle_spins.size()));
      groups.back().scale = g.scale;
      statics.emplace_back(g.nu(), static_cast<int>(g.loops.size()));
      const int free = g.staticsFreedoms();
      for (int j : g.loop_tree_joints) reaction_freedom[static_cast<std::size_t>(j)].setZero(6, free);
      for (int j : g.place_cut) reaction_freedom[static_cast<std::size_t>(j)].setZero(6, free);
    }
  }
};

using Data = DataTpl<double>;

namespace detail {

/// Throws unless `data` was made for `model`.
template <typename S>
void checkData(const char* function, const ModelTpl<S>& model, const DataTpl<S>& data)
{
  if (data.model_id != model.id)
    throwInvalidArgument(function, "the Data was made for another Model");
}

/// Throws unless `task` and `data` were made for `model`, and `data` for `task`.
template <typename S>
void checkTask(const char* function, const ModelTpl<S>& model, const ActuationTpl<S>& task,
               const DataTpl<S>& data)
{
  if (task.model_id != model.id) throwInvalidArgument(function, "the task was made for another Model");
  checkData(function, model, data);
  if (data.task_id != task.id)
    throwInvalidArgument(function, data.task_id == 0 ? "the Data was made without a task"
                                                     : "the Data was made for another task");
}

/// Throws unless `v` has one entry per variable of `model`.
template <typename S, typename V>
void checkVariables(const char* function, const char* argument, const ModelTpl<S>& model,
                    const Eigen::MatrixBase<V>& v)
{
  if (v.cols() != 1) checkShape(function, argument, v.rows(), v.cols(), model.nv(), 1);
  checkSize(function, argument, v.size(), model.nv());
}

}  // namespace detail

}  // namespace mixedloop
