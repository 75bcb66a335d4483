#pragma once
// The workspace of the algorithms for one Model: everything sized in the constructor, so that the
// per-step functions never allocate.

#include <mixedloop/model.hpp>
#include <mixedloop/pivoted_qr.hpp>

#include <Eigen/SVD>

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
};

/// Workspace of one loop group: the scaled loop Jacobian and its factorization. Rows of loop l are
/// (translation / L, rotation), columns of prismatic variables are multiplied by L, with L the
/// group's length scale, so that the system and its singular values do not depend on units.
template <typename S> struct GroupDataTpl {
  using MatrixX = MatrixXTpl<S>;
  using VectorX = VectorXTpl<S>;

  S scale = S(1);
  MatrixX Ju;      ///< rows x unknowns
  MatrixX Jd;      ///< rows x driven
  VectorX rhs;     ///< rows
  VectorX x;       ///< unknowns
  VectorX xd;      ///< driven values, scaled
  MatrixX R;       ///< unknowns x unknowns: workspace of the singular values of the triangular factor
  detail::PivotedQRTpl<S> qr;
  Eigen::JacobiSVD<MatrixX> svd;
  /// The joints whose placements the group's loop equations read (tree joints from ground to both
  /// ends of each loop, in tree order, then the cut joints): all that a Newton iteration re-places.
  std::vector<int> place_tree;
  std::vector<int> place_cut;
  /// Warm start: the driven and unknown values (unscaled) at the last closed solution, whose J_d
  /// and factorization of J_u are still in this workspace; `warm` when they are valid.
  VectorX last_driven;
  VectorX last_unknown;
  bool warm = false;
  /// Right singular vectors of J_u's triangular factor from the last step (where the Jacobi sweeps
  /// of detail::sigmaRatio start).
  MatrixX V;

  GroupDataTpl(int rows, int nu, int nd)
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
        V(MatrixX::Identity(nu, nu))
  {
  }
};

/// Workspace of the statics of one loop group: the passive-joint conditions A w = b on the
/// wrenches w of its cut joints (per loop: force, and moment about the cut joint's origin divided
/// by the group's length scale), solved for the minimum-norm w through a QR of A^T.
template <typename S> struct GroupStaticsTpl {
  using MatrixX = MatrixXTpl<S>;
  using VectorX = VectorXTpl<S>;

  MatrixX At;   ///< (6 loops) x unknowns: A transposed
  VectorX b;    ///< unknowns
  VectorX w;    ///< 6 loops: the scaled cut-joint wrenches
  std::vector<int> sign;  ///< unknowns x loops, row-major: sign of the unknown's joint in the loop
  detail::PivotedQRTpl<S> qr;

  GroupStaticsTpl(int nu, int nl)
      : At(MatrixX::Zero(6 * nl, nu)),
        b(VectorX::Zero(nu)),
        w(VectorX::Zero(6 * nl)),
        sign(static_cast<std::size_t>(nu * nl), 0),
        qr(6 * nl, nu)
  {
  }
};

template <typename S> struct DataTpl {
  using Scalar = S;
  using Vector3 = Vector3Tpl<S>;
  using Vector6 = Vector6Tpl<S>;
  using Transform = TransformTpl<S>;

  std::vector<Transform> oMi;  ///< per link: 0_T_i, the link frame in the base frame
  std::vector<Transform> oMj;  ///< per joint: 0_T_parent * pre * Motion(q), the moving joint frame
  std::vector<Vector6> axis;   ///< per variable: the unit twist of its joint axis, base frame
  std::vector<Vector6> v;      ///< per link: spatial velocity (v at the base origin, w), base frame
  std::vector<Vector6> a;      ///< per link: spatial acceleration, base frame
  std::vector<GroupDataTpl<S>> groups;
  std::vector<LoopReportTpl<S>> loops;
  std::vector<Vector3> point_position;      ///< per point, base frame
  std::vector<Vector3> point_velocity;      ///< per point, base frame
  std::vector<Vector3> point_acceleration;  ///< per point, base frame

  // Dynamics (dynamics.hpp). Wrenches are (force, moment); `*0` ones take the moment about the
  // base origin, so that they pair with the twists above.
  std::vector<Vector6> net0;      ///< per link: the wrench its joints must apply (inertial - gravity - loads)
  std::vector<Vector6> joint0;    ///< per joint: wrench of the parent on the child
  std::vector<Vector6> reaction;  ///< per joint: the same, moment about the joint origin, base frame
  VectorXTpl<S> effort;           ///< per variable: the reaction's component along the joint axis
  std::vector<GroupStaticsTpl<S>> statics;
  /// Per joint: the loops whose cut-joint wrench passes through it, and with which sign.
  std::vector<std::vector<std::pair<int, int>>> joint_loops;
  /// Tree joints that no group re-places while closing its loops (placed once the loops are
  /// closed), in tree order; `place_all_after_closure` when a group's placements read another
  /// group's unknowns, so that everything is placed again once all groups are closed.
  std::vector<int> place_rest;
  bool place_all_after_closure = false;
  /// Per link: the joints of which it is the child, and those of which it is the parent (the
  /// wrench balance of each link in computeDynamics).
  std::vector<std::vector<int>> link_child_joints;
  std::vector<std::vector<int>> link_parent_joints;

  explicit DataTpl(const ModelTpl<S>& model)
      : oMi(model.links.size(), Transform::Identity()),
        oMj(model.joints.size(), Transform::Identity()),
        axis(model.variables.size(), Vector6::Zero()),
        v(model.links.size(), Vector6::Zero()),
        a(model.links.size(), Vector6::Zero()),
        loops(model.loops.size()),
        point_position(model.points.size(), Vector3::Zero()),
        point_velocity(model.points.size(), Vector3::Zero()),
        point_acceleration(model.points.size(), Vector3::Zero()),
        net0(model.links.size(), Vector6::Zero()),
        joint0(model.joints.size(), Vector6::Zero()),
        reaction(model.joints.size(), Vector6::Zero()),
        effort(VectorXTpl<S>::Zero(model.nv())),
        joint_loops(model.joints.size()),
        link_child_joints(model.links.size()),
        link_parent_joints(model.links.size())
  {
    for (int j = 0; j < model.njoints(); ++j) {
      const auto& jt = model.joints[static_cast<std::size_t>(j)];
      link_child_joints[static_cast<std::size_t>(jt.child)].push_back(j);
      link_parent_joints[static_cast<std::size_t>(jt.parent)].push_back(j);
    }
    for (std::size_t l = 0; l < model.loops.size(); ++l) {
      const auto& loop = model.loops[l];
      for (std::size_t i = 0; i < loop.joints.size(); ++i)
        joint_loops[static_cast<std::size_t>(loop.joints[i])].emplace_back(static_cast<int>(l),
                                                                          loop.signs[i]);
    }
    statics.reserve(model.groups.size());
    for (const auto& g : model.groups) {
      const int nu = static_cast<int>(g.unknowns.size());
      const int nl = static_cast<int>(g.loops.size());
      statics.emplace_back(nu, nl);
      auto& st = statics.back();
      for (int u = 0; u < nu; ++u) {
        const int joint = model.variables[static_cast<std::size_t>(g.unknowns[static_cast<std::size_t>(u)])].joint;
        for (const auto& [loop, sign] : joint_loops[static_cast<std::size_t>(joint)]) {
          for (int li = 0; li < nl; ++li)
            if (g.loops[static_cast<std::size_t>(li)] == loop) st.sign[static_cast<std::size_t>(u * nl + li)] = sign;
        }
      }
    }
    groups.reserve(model.groups.size());
    for (const auto& g : model.groups) {
      groups.emplace_back(g.rows(), static_cast<int>(g.unknowns.size()),
                          static_cast<int>(g.driven.size()));
      S scale = S(0);
      for (int l : g.loops) scale = std::max(scale, model.loops[static_cast<std::size_t>(l)].length_scale);
      groups.back().scale = scale > S(0) ? scale : S(1);
    }
    buildPlacementLists(model);
  }

 private:
  void buildPlacementLists(const ModelTpl<S>& model)
  {
    std::vector<char> covered(model.joints.size(), 0);
    std::vector<int> group_of_unknown(model.variables.size(), -1);
    for (std::size_t gi = 0; gi < model.groups.size(); ++gi)
      for (int var : model.groups[gi].unknowns) group_of_unknown[static_cast<std::size_t>(var)] = static_cast<int>(gi);
    for (std::size_t gi = 0; gi < model.groups.size(); ++gi) {
      std::vector<char> need(model.joints.size(), 0);
      for (int l : model.groups[gi].loops) {
        const auto& loop = model.loops[static_cast<std::size_t>(l)];
        for (int link : {loop.parent_link, loop.child_link})
          while (link != 0) {
            const int tj = model.links[static_cast<std::size_t>(link)].tree_joint;
            need[static_cast<std::size_t>(tj)] = 1;
            link = model.joints[static_cast<std::size_t>(tj)].parent;
          }
        groups[gi].place_cut.push_back(loop.cut_joint);
      }
      for (int tj : model.tree_order)
        if (need[static_cast<std::size_t>(tj)]) {
          groups[gi].place_tree.push_back(tj);
          covered[static_cast<std::size_t>(tj)] = 1;
          // A later group's unknown moves this group's loops after they were closed.
          const auto& jt = model.joints[static_cast<std::size_t>(tj)];
          for (int var : {jt.var_theta, jt.var_s})
            if (var >= 0 && group_of_unknown[static_cast<std::size_t>(var)] > static_cast<int>(gi))
              place_all_after_closure = true;
        }
    }
    for (int tj : model.tree_order)
      if (!covered[static_cast<std::size_t>(tj)]) place_rest.push_back(tj);
  }
};

using Data = DataTpl<double>;

}  // namespace mixedloop
