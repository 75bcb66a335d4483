// Runs N repetitions of one stage of one benchmark case, for instruction counts under callgrind
// (count_instructions.sh runs it for two N and divides the difference, so that the setup cancels).
//
//   mixedloop_count CASE STAGE N     CASE: thesis fourbar spatial chain100 chain300 chain1000
//                                    STAGE: step closure velocity acceleration tree dynamics

#include "stepper.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

using namespace mixedloop;

int main(int argc, char** argv)
{
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s CASE STAGE N\n", argv[0]);
    return 2;
  }
  try {
    bench::Stepper s(bench::caseByName(argv[1]));
    const std::string stage = argv[2];
    const long n = std::atol(argv[3]);
    double keep = 0;
    for (long i = 0; i < n; ++i) {
      if (stage == "step") {
        keep += s.step();
      } else if (stage == "closure") {
        s.setNext();
        const auto r = solveLoopClosure(s.c.model, s.c.task, s.data, s.q);
        keep += r.residual + r.iterations;
      } else if (stage == "velocity") {
        solveLoopVelocity(s.c.model, s.c.task, s.data, s.qd);
        keep += s.qd[0];
      } else if (stage == "acceleration") {
        solveLoopAcceleration(s.c.model, s.c.task, s.data, s.qd, s.qdd);
        keep += s.qdd[0];
      } else if (stage == "tree") {
        updatePlacements(s.c.model, s.data, s.q);
        updateVelocities(s.c.model, s.data, s.qd);
        updateAccelerations(s.c.model, s.data, s.qd, s.qdd);
        keep += s.points();
      } else if (stage == "dynamics") {
        keep += s.dynamics();
      } else {
        std::fprintf(stderr, "unknown stage '%s'\n", stage.c_str());
        return 2;
      }
    }
    std::printf("%s %s %ld %.17g\n", argv[1], argv[2], n, keep);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  return 0;
}
