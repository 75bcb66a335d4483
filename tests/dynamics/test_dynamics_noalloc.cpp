// computeDynamics allocates nothing per step: every workspace is sized in Data's constructor.
// Counted two ways, in this translation unit of its own: a replaced global operator new (every
// form), and Eigen's EIGEN_RUNTIME_NO_MALLOC check, whose eigen_assert is routed to a counter so
// that it also works with NDEBUG (Release). Only header templates of the library are used here, so
// the Eigen code that runs is compiled with these definitions.

#define EIGEN_RUNTIME_NO_MALLOC
#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<long> g_new_calls{0};
std::atomic<long> g_eigen_asserts{0};
std::atomic<bool> g_counting{false};
}  // namespace

void noteEigenAssert() { ++g_eigen_asserts; }
#define eigen_assert(x) ((x) ? static_cast<void>(0) : noteEigenAssert())

void* operator new(std::size_t n)
{
  if (g_counting) ++g_new_calls;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept
{
  if (g_counting) ++g_new_calls;
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void* operator new(std::size_t n, std::align_val_t a)
{
  if (g_counting) ++g_new_calls;
  const std::size_t al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#include "catch.hpp"
#include "support/dynamics_models.hpp"

using namespace mixedloop;
using namespace mixedloop::test::dyn;

namespace {

struct Counts {
  long news = 0, eigen = 0;
};

/// Runs every step of the motion; counts the allocations inside computeDynamics only (after a
/// first step, which may warm up whatever it likes).
Counts countSteps(const Robot& r, const Run& run)
{
  Data data(r.model);
  VectorX q = run.q_start, qd = VectorX::Zero(r.model.nv()), qdd = qd;
  Counts c;
  for (int step = 1; step <= run.steps; ++step) {
    REQUIRE(runKinematics(r, run, step, data, q, qd, qdd));
    const long n0 = g_new_calls, e0 = g_eigen_asserts;
    g_counting = true;
    Eigen::internal::set_is_malloc_allowed(false);
    const DynamicsReport rep = computeDynamics(r.model, data, qd);
    Eigen::internal::set_is_malloc_allowed(true);
    g_counting = false;
    if (step > 1) {
      c.news += g_new_calls - n0;
      c.eigen += g_eigen_asserts - e0;
    }
    REQUIRE(rep.wrench_imbalance < 1e-9);
  }
  return c;
}

}  // namespace

TEST_CASE("The counters see an allocation (the test can fail)")
{
  const long n0 = g_new_calls, e0 = g_eigen_asserts;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  {
    VectorX v(17);  // Eigen heap storage
    v.setZero();
    void* volatile p = ::operator new(16);  // volatile: not elided
    ::operator delete(p);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  CHECK(g_new_calls - n0 == 1);
  CHECK(g_eigen_asserts - e0 >= 1);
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
