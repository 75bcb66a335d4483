// Per-step cost of each stage of the analysis and of the whole step, on the benchmark cases.
//
//   build/bench/mixedloop_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// A stage is timed at a solved state of a moving trajectory (see stepper.hpp): the loop closure
// from the previous step's solution (the warm start of every step but the first), the loop
// velocity and acceleration solves on the factorization that the closure leaves, the tree
// kinematics (placements, link twists and accelerations, points), and the inverse dynamics.

#include "stepper.hpp"

#include <benchmark/benchmark.h>

namespace mb = mixedloop::bench;
using namespace mixedloop;

namespace {

void setCounters(benchmark::State& state, const mb::Stepper& s)
{
  state.counters["links"] = s.c.model.nlinks() - 1;
  state.counters["loops"] = static_cast<double>(s.c.model.loops.size());
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Step(benchmark::State& state, const char* name)
{
  mb::Stepper s(mb::caseByName(name));
  for (auto _ : state) benchmark::DoNotOptimize(s.step());
  setCounters(state, s);
}

void BM_LoopClosure(benchmark::State& state, const char* name)
{
  mb::Stepper s(mb::caseByName(name));
  for (auto _ : state) {
    s.setNext();
    auto r = solveLoopClosure(s.c.model, s.c.task, s.data, s.q);
    benchmark::DoNotOptimize(r);
    if (!r) state.SkipWithError("loop closure failed");
  }
  setCounters(state, s);
}

void BM_LoopVelocity(benchmark::State& state, const char* name)
{
  mb::Stepper s(mb::caseByName(name));
  for (auto _ : state) {
    solveLoopVelocity(s.c.model, s.c.task, s.data, s.qd);
    benchmark::DoNotOptimize(s.qd.data());
  }
  setCounters(state, s);
}

void BM_LoopAcceleration(benchmark::State& state, const char* name)
{
  mb::Stepper s(mb::caseByName(name));
  for (auto _ : state) {
    solveLoopAcceleration(s.c.model, s.c.task, s.data, s.qd, s.qdd);
    benchmark::DoNotOptimize(s.qdd.data());
  }
  setCounters(state, s);
}

void BM_TreeKinematics(benchmark::State& state, const char* name)
{
  mb::Stepper s(mb::caseByName(name));
  for (auto _ : state) {
    updatePlacements(s.c.model, s.data, s.q);
    updateVelocities(s.c.model, s.data, s.qd);
    updateAccelerations(s.c.model, s.data, s.qd, s.qdd);
    benchmark::DoNotOptimize(s.points());
  }
  setCounters(state, s);
}

void BM_Dynamics(benchmark::State& state, const char* name)
{
  mb::Stepper s(mb::caseByName(name));
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.dynamics());
  }
  setCounters(state, s);
}

}  // namespace

#define MIXEDLOOP_BENCH_CASE(fn)              \
  BENCHMARK_CAPTURE(fn, thesis, "thesis");    \
  BENCHMARK_CAPTURE(fn, fourbar, "fourbar");  \
  BENCHMARK_CAPTURE(fn, spatial, "spatial");  \
  BENCHMARK_CAPTURE(fn, chain100, "chain100")

MIXEDLOOP_BENCH_CASE(BM_Step);
MIXEDLOOP_BENCH_CASE(BM_LoopClosure);
MIXEDLOOP_BENCH_CASE(BM_LoopVelocity);
MIXEDLOOP_BENCH_CASE(BM_LoopAcceleration);
MIXEDLOOP_BENCH_CASE(BM_TreeKinematics);
MIXEDLOOP_BENCH_CASE(BM_Dynamics);

BENCHMARK_MAIN();
