#pragma once
// The step loop shared by runAnalysis (CSV tables), runInMemory (arrays) and runSweep (many
// variants on one Model): private to mixedloop::io.

#include <mixedloop/io.hpp>

#include <atomic>
#include <string>
#include <vector>

namespace mixedloop {
namespace detail {

/// What one run reads. A sweep variant shares `task` (and usually `model`) with the others and has
/// its own motion and loads; everything else comes from `config`.
struct RunParts {
  const RunConfig& config;
  const Model& model;
  const Actuation& task;
  const std::vector<DrivenMotion>& motion;
  const std::vector<Load>& loads;
  explicit RunParts(const RunConfig& c)
      : config(c), model(c.model), task(c.actuation), motion(c.motion), loads(c.loads) {}
  RunParts(const RunConfig& c, const Model& m, const std::vector<DrivenMotion>& mo,
           const std::vector<Load>& l)
      : config(c), model(m), task(c.actuation), motion(mo), loads(l) {}
};

/// Where the complete steps go.
class StepSink {
 public:
  virtual ~StepSink() = default;
  /// Called once before step 1, after the mobility check passed.
  virtual void begin() {}
  virtual void write(int step, const Data& data, const VectorX& q, const VectorX& qd,
                     const VectorX& qdd, const DynamicsReport& dynamics) = 0;
};

/// Cheap checks of a configuration built by hand rather than by the parser.
void checkRunConfig(const RunConfig& config);

/// The mobility check on step 1 and the message for it ("ok" or what is wrong).
MobilityReport startMobility(const RunParts& run, Data& data, VectorX& q, VectorX& qd,
                             VectorX& qdd, LoopClosureResult* closure = nullptr);
std::string mobilityMessage(const RunParts& run, const MobilityReport& r);

/// Runs every step of `run` on `data` (made for run.model and run.task, any warm start) into
/// `sink`. A mobility failure throws InputError ("FILE: loop ... is under-determined ...");
/// a numerical failure stops the loop and is reported in the outcome. `stop` (if given) is read
/// before each step: non-zero stops the loop there (outcome.stop_signal); already set before the
/// first step, the sink is not begun.
RunOutcome runSteps(const RunParts& run, Data& data, VectorX& q, VectorX& qd, VectorX& qdd,
                    StepSink& sink, const std::atomic<int>* stop = nullptr);

}  // namespace detail
}  // namespace mixedloop
