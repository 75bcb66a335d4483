// One step of the kinematic analysis (analysis.hpp, motion.hpp): the per-step loop allocates
// nothing after a warm-up step, neither through operator new nor through Eigen's allocator; a
// failed closure leaves the rates alone.
//
// This translation unit includes the counting operator new / delete (support/alloc_counter.hpp),
// and turns on EIGEN_RUNTIME_NO_MALLOC with an eigen_assert that records instead of aborting (the
// default eigen_assert is compiled out under NDEBUG, which would make the Eigen check a no-op in
// a Release build). The Eigen setup must come before the first Eigen include.

#include "support/alloc_counter.hpp"

#include <atomic>

namespace alloc_test {
std::atomic<long> eigen_failures{0};
const char* eigen_last = nullptr;
inline void eigenAssertFailed(const char* what)
{
  ++eigen_failures;
  eigen_last = what;
}
}  // namespace alloc_test

#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x) ((x) ? (void)0 : ::alloc_test::eigenAssertFailed(#x))

#include "support/common.hpp"
#include "support/compare.hpp"
#include "support/dynamics_models.hpp"
#include "support/mechanisms.hpp"

#include <vector>

using namespace mixedloop;
using namespace mixedloop::test;

namespace {

struct AllocationCount {
  long news = 0;
  long eigen = 0;
  const char* eigen_what = nullptr;
};

/// Runs steps first+1 .. last of `motion` (step `first` is the warm-up, outside the count),
/// counting allocations; writes every step's status.
template <typename S>
AllocationCount countSteps(const ModelTpl<S>& m, const ActuationTpl<S>& task, DataTpl<S>& data,
                           const std::vector<DrivenMotionTpl<S>>& motion, VectorXTpl<S>& q,
                           VectorXTpl<S>& qd, VectorXTpl<S>& qdd, int first, int last,
                           std::vector<SolveStatus>& status)
{
  status.assign(static_cast<std::size_t>(last - first + 1), SolveStatus::Ok);
  setDrivenState(motion, first, q, qd, qdd);
  status[0] = analyzeKinematics(m, task, data, q, qd, qdd).status;  // warm-up
  alloc::count = 0;
  alloc_test::eigen_failures = 0;
  alloc::counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = first + 1; k <= last; ++k) {
    setDrivenState(motion, k, q, qd, qdd);
    status[static_cast<std::size_t>(k - first)] = analyzeKinematics(m, task, data, q, qd, qdd).status;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  alloc::counting = false;
  return {alloc::count.load(), alloc_test::eigen_failures.load(), alloc_test::eigen_last};
}

}  // namespace

TEST_CASE("the counters see allocations", "[analysis][allocation]")
{
  // The instruments themselves: a std::vector counts as one new; an Eigen dynamic matrix goes
  // to std::malloc (not to operator new, hence the second instrument) and trips the Eigen check.
  alloc::count = 0;
  alloc_test::eigen_failures = 0;
  alloc::counting = true;
  {
    std::vector<int> v(10);
    (void)v;
  }
  Eigen::internal::set_is_malloc_allowed(false);
  {
    Eigen::MatrixXd big(20, 20);
    (void)big;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  alloc::counting = false;
  CHECK(alloc::count == 1);
  CHECK(alloc_test::eigen_failures >= 1);
  // And constructing a Data (what the per-step loop must not do) is seen by both.
  const ThesisRobot<double> r = thesisRobot<double>();
  alloc::count = 0;
  alloc_test::eigen_failures = 0;
  alloc::counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  {
    Data d(r.model, r.task);
    (void)d;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  alloc::counting = false;
  CHECK(alloc::count > 0);
  CHECK(alloc_test::eigen_failures > 0);
}

TEST_CASE("no allocation in the per-step loop after a warm-up step", "[analysis][allocation]")
{
  std::vector<SolveStatus> status;
  SECTION("thesis robot")
  {
    ThesisRobot<double> r = thesisRobot<double>(true);
    for (auto& mo : r.motion) mo.acceleration = 0.3;  // exercise the acceleration terms too
    Data data(r.model, r.task);
    VectorX q = r.q0, qd = VectorX::Zero(r.model.nv()), qdd = qd;
    const AllocationCount n = countSteps(r.model, r.task, data, r.motion, q, qd, qdd, 1, 60, status);
    INFO("Eigen: " << (n.eigen_what ? n.eigen_what : "-"));
    CHECK(n.news == 0);
    CHECK(n.eigen == 0);
  }
  SECTION("Watt II six-bar (two loops in one group)")
  {
    const WattSixBar w;
    const Mechanism<double> mech = w.mechanism<double>();
    const Model& m = mech.model;
    Data data(m, mech.task);
    std::vector<Motion1> ref;
    for (int k = 0; k < 5; ++k) ref.push_back({w.t_ref[k], 0, 0});
    VectorX q = estimateFrom<double>(m, mech.task, w.variables(), ref, 0.02), qd = VectorX::Zero(m.nv()), qdd = qd;
    const std::vector<DrivenMotion> motion{{var(m, "O2"), w.t2_ref, 0.01, 1.3, 0.7}};
    const AllocationCount n = countSteps(m, mech.task, data, motion, q, qd, qdd, 1, 60, status);
    INFO("Eigen: " << (n.eigen_what ? n.eigen_what : "-"));
    CHECK(n.news == 0);
    CHECK(n.eigen == 0);
  }
  SECTION("RSUR four-bar (spherical and universal joints)")
  {
    namespace dyn = mixedloop::test::dyn;
    dyn::Robot r = dyn::rsurRobot(false);
    r.build();
    dyn::Run run = dyn::rsurRun(r);
    Data data(r.model, r.task);
    VectorX q = run.q_start, qd = VectorX::Zero(r.model.nv()), qdd = qd;
    const AllocationCount n = countSteps(r.model, r.task, data, run.driven, q, qd, qdd, 1, run.steps, status);
    INFO("Eigen: " << (n.eigen_what ? n.eigen_what : "-"));
    CHECK(n.news == 0);
    CHECK(n.eigen == 0);
  }
  SECTION("spatial RCCC loop, float model cast from double")
  {
    const SpatialLoop spec = rcccSpec();
    const Mechanism<double> mech = spatialLoop<double>(spec);
    const ModelTpl<float> m = mech.model.cast<float>();
    const ActuationTpl<float> task = mech.task.cast<float>();
    DataTpl<float> data(m, task);
    VectorXTpl<float> q = spatialReference(m, spec), qd = VectorXTpl<float>::Zero(m.nv()), qdd = qd;
    const std::vector<DrivenMotionTpl<float>> motion{
        {var(m, "R1"), float(spec.joints[0].theta0), 0.002f, 0.7f, -0.4f}};
    const AllocationCount n = countSteps(m, task, data, motion, q, qd, qdd, 1, 40, status);
    INFO("Eigen: " << (n.eigen_what ? n.eigen_what : "-"));
    CHECK(n.news == 0);
    CHECK(n.eigen == 0);
  }
  for (std::size_t k = 0; k < status.size(); ++k) {
    INFO("step " << k + 1);
    CHECK(status[k] == SolveStatus::Ok);
  }
}

TEST_CASE("a failed closure skips the velocity and acceleration stages", "[analysis]")
{
  // The four-bar whose cut joint is tilted out of the plane cannot close.
  const FourBarDims dims;
  ModelBuilder b;
  for (const char* l : {"crank", "coupler", "rocker"}) b.addLink(l);
  addDh(b, "O2", JointType::Revolute, "ground", "crank", dims.a);
  addDh(b, "A", JointType::Revolute, "crank", "coupler", dims.b);
  addDh(b, "B", JointType::Revolute, "coupler", "rocker", dims.c);
  addDh(b, "O4", JointType::Revolute, "rocker", "ground", -dims.d, 0.1);
  const Model m = b.build();
  const Actuation task = makeActuation(m, {"O2"});
  Data data(m, task);
  const Motion1 crank{1.0, 0, 0};
  const FourBarSolution cf = fourBarClosedForm(dims, crank, +1);
  VectorX q = estimateFrom<double>(m, task, fourBarVariables(Placement::Dh), {crank, cf.t3, cf.t4}, 0.05);
  VectorX qd = VectorX::Constant(m.nv(), 7.0), qdd = VectorX::Constant(m.nv(), -3.0);
  const LoopClosureResult res = analyzeKinematics(m, task, data, q, qd, qdd);
  CHECK(res.status == SolveStatus::NoConvergence);
  CHECK((qd.array() == 7.0).all());
  CHECK((qdd.array() == -3.0).all());
}

TEST_CASE("setDrivenState: position + (k - 1) increment, constant rate and acceleration", "[motion]")
{
  const ThesisRobot<double> r = thesisRobot<double>();
  VectorX q = VectorX::Constant(r.model.nv(), 9.0), qd = q, qdd = q;
  setDrivenState(r.motion, 4, q, qd, qdd);
  for (const auto& mo : r.motion) {
    CHECK(q[mo.variable] == Approx(mo.position + 3 * mo.increment).epsilon(1e-15));
    CHECK(qd[mo.variable] == mo.velocity);
    CHECK(qdd[mo.variable] == mo.acceleration);
  }
  for (int v : r.task.unknown_variables) CHECK(q[v] == 9.0);  // the unknowns are left alone
  const auto f = r.motion[0].cast<float>();
  CHECK(f.variable == r.motion[0].variable);
  CHECK(f.increment == float(r.motion[0].increment));
}
