// computeDynamics (and checkDynamics, its self-checks, and computeReactionFreedoms) allocates nothing per step: every workspace is sized in Data's constructor.
// Counted two ways, in this translation unit of its own: a replaced global operator new (every
// form, support/alloc_counter.hpp), and Eigen's EIGEN_RUNTIME_NO_MALLOC check, whose eigen_assert
// is routed to a counter so that it also works with NDEBUG (Release). Only header templates of the
// library are used here, so the Eigen code that runs is compiled with these definitions.

#define EIGEN_RUNTIME_NO_MALLOC
#include "support/alloc_counter.hpp"

#include <atomic>
#include <cstdint>

namespace {
std::atomic<long> g_eigen_asserts{0};
}  // namespace

void noteEigenAssert() { ++g_eigen_asserts; }
#define eigen_assert(x) ((x) ? static_cast<void>(0) : noteEigenAssert())

#include "catch.hpp"
#include "support/parallel_models.hpp"

using namespace mixedloop;
using namespace mixedloop::test::dyn;
namespace alloc = mixedloop::test::alloc;

namespace {

struct Counts {
  long news = 0, eigen = 0;
};

/// Runs every step of the motion; counts the allocations inside computeDynamics and checkDynamics
/// only (after a first step, which may warm up whatever it likes).
Counts countSteps(const Robot& r, const Run& run)
{
  Data data(r.model, r.task);
  VectorX q = run.q_start, qd = VectorX::Zero(r.model.nv()), qdd = qd;
  Counts c;
  for (int step = 1; step <= run.steps; ++step) {
    REQUIRE(runKinematics(r, run, step, data, q, qd, qdd));
    const long n0 = alloc::count, e0 = g_eigen_asserts;
    alloc::counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
    // The dynamics and its self-checks (one call before the Model / task split).
    computeDynamics(r.model, r.task, data, r.loads);
    const DynamicsReport rep = checkDynamics(r.model, r.task, data, qd, r.loads);
    computeReactionFreedoms(r.model, r.task, data);  // what the reactions table's column reads
    Eigen::internal::set_is_malloc_allowed(true);
    alloc::counting = false;
    if (step > 1) {
      c.news += alloc::count - n0;
      c.eigen += g_eigen_asserts - e0;
    }
    REQUIRE(rep.wrench_imbalance < 1e-9);
  }
  return c;
}

}  // namespace

TEST_CASE("The counters see an allocation (the test can fail)")
{
  const long n0 = alloc::count, e0 = g_eigen_asserts;
  alloc::counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  {
    VectorX v(17);  // Eigen heap storage
    v.setZero();
    void* volatile p = ::operator new(16);  // volatile: not elided
    ::operator delete(p);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  alloc::counting = false;
  CHECK(alloc::count - n0 == 1);
  CHECK(g_eigen_asserts - e0 >= 1);
}

TEST_CASE("Every form of operator new is counted")
{
  const std::align_val_t al{64};
  const long n0 = alloc::count;
  alloc::counting = true;
  {
    void* volatile p[8] = {::operator new(8),
                           ::operator new[](8),
                           ::operator new(8, std::nothrow),
                           ::operator new[](8, std::nothrow),
                           ::operator new(8, al),
                           ::operator new[](8, al),
                           ::operator new(8, al, std::nothrow),
                           ::operator new[](8, al, std::nothrow)};
    alloc::counting = false;
    for (int k = 4; k < 8; ++k) CHECK(reinterpret_cast<std::uintptr_t>(p[k]) % 64 == 0);
    ::operator delete(p[0], std::size_t{8});
    ::operator delete[](p[1]);
    ::operator delete(p[2], std::nothrow);
    ::operator delete[](p[3], std::nothrow);
    ::operator delete(p[4], std::size_t{8}, al);
    ::operator delete[](p[5], al);
    ::operator delete(p[6], al, std::nothrow);
    ::operator delete[](p[7], al, std::nothrow);
  }
  CHECK(alloc::count - n0 == 8);
}

TEST_CASE("computeDynamics allocates nothing per step")
{
  struct Case {
    const char* name;
    Robot robot;
    Run run;
  };
  std::vector<Case> cases;
  {
    Case c{"thesis robot (five-bar loop and open chain)", thesisRobot(), {}};
    c.robot.build();
    c.run = thesisRun(c.robot);
    cases.push_back(std::move(c));
  }
  {
    const SliderCrank sc;
    Case c{"slider-crank (prismatic joint, loads)", sliderCrankRobot(sc), {}};
    c.robot.build();
    c.run = sliderCrankRun(c.robot, sc, 6);
    cases.push_back(std::move(c));
  }
  {
    Case c{"spatial 7R loop", spatial7R(), {}};
    c.robot.build();
    c.run = spatial7RRun(c.robot);
    cases.push_back(std::move(c));
  }
  {
    Case c{"RSUR four-bar (spherical and universal joints)", rsurRobot(false), {}};
    c.robot.build();
    c.run = rsurRun(c.robot);
    cases.push_back(std::move(c));
  }
  {
    Case c{"RSSR four-bar (an idle spin)", rsurRobot(false, true), {}};
    c.robot.build();
    c.run = rsurRun(c.robot);
    cases.push_back(std::move(c));
  }
  {
    Case c{"6-SPS Gough-Stewart platform (six idle spins)", stewartRobot(true), {}};
    c.robot.build();
    c.run = stewartRun(c.robot);
    cases.push_back(std::move(c));
  }
  {
    Case c{"6-joint open arm", spatialArm(), {}};
    c.robot.build();
    c.run.steps = 4;
    for (int v = 0; v < 6; ++v) c.run.driven.push_back({v, 0.1 * v, 0.05, 1.0 - 0.3 * v, 0.5});
    c.run.q_start = VectorX::Zero(6);
    cases.push_back(std::move(c));
  }
  for (const Case& c : cases) {
    INFO(c.name);
    const Counts n = countSteps(c.robot, c.run);
    CHECK(n.news == 0);
    CHECK(n.eigen == 0);
  }
}
