// Every public function of the core checks its arguments in every build type (this test is built
// in Release, where assert is compiled out): wrong sizes, a Data of another Model or task, a task
// of another Model, an index out of range, a Data whose loops are not closed. Each refusal is a
// std::invalid_argument whose message names the function and says what was expected.

#include "catch.hpp"
#include "support/mechanisms.hpp"

#include <functional>
#include <string>

using namespace mixedloop;
using namespace mixedloop::test;

namespace {

/// Runs f, which must throw std::invalid_argument with every fragment in its message.
void refuses(const std::string& what, const std::function<void()>& f, const std::vector<std::string>& fragments)
{
  INFO(what);
  try {
    f();
    FAIL_CHECK("no exception");
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    INFO("message: " << msg);
    for (const auto& frag : fragments) CHECK(msg.find(frag) != std::string::npos);
  }
}

struct Setup {
  ThesisRobot<double> r = thesisRobot<double>();
  Model& m = r.model;
  Actuation& task = r.task;
  Actuation other_task = makeActuation(r.model, {"1", "3", "10", "6", "7", "8"});
  Mechanism<double> fb = fourBar<double>(FourBarDims{}, Placement::Dh);
  Data data{r.model, r.task};
  int nv = r.model.nv();
  VectorX q = r.q0, qd = VectorX::Zero(r.model.nv()), qdd = VectorX::Zero(r.model.nv());
  VectorX short_v = VectorX::Zero(r.model.nv() - 1);

  Setup()
  {
    setDrivenState(r.motion, 1, q, qd, qdd);
    REQUIRE(analyzeKinematics(m, task, data, q, qd, qdd));
  }
};

}  // namespace

TEST_CASE("wrong sizes are refused with the expected size", "[arguments]")
{
  Setup s;
  const std::string n = std::to_string(s.nv), n1 = std::to_string(s.nv - 1);
  const std::vector<std::string> size = {"has size " + n1, "expected " + n};
  refuses("updatePlacements q", [&] { updatePlacements(s.m, s.data, s.short_v); }, {"updatePlacements: q"});
  refuses("updateVelocities qd", [&] { updateVelocities(s.m, s.data, s.short_v); }, size);
  refuses("updateAccelerations qdd", [&] { updateAccelerations(s.m, s.data, s.qd, s.short_v); }, {"qdd", "expected " + n});
  refuses("solveLoopClosure q", [&] { (void)solveLoopClosure(s.m, s.task, s.data, s.short_v); }, {"solveLoopClosure: q", "expected " + n});
  refuses("solveLoopVelocity qd", [&] { solveLoopVelocity(s.m, s.task, s.data, s.short_v); }, size);
  refuses("solveLoopAcceleration qdd", [&] { solveLoopAcceleration(s.m, s.task, s.data, s.qd, s.short_v); }, size);
  refuses("analyzeKinematics qd", [&] {
    VectorX q = s.q;
    (void)analyzeKinematics(s.m, s.task, s.data, q, s.short_v, s.qdd);
  }, size);
  refuses("checkMobility q", [&] { (void)checkMobility(s.m, s.task, s.short_v); }, {"checkMobility: q", "expected " + n});
  refuses("checkDynamics qd", [&] {
    computeDynamics(s.m, s.task, s.data);
    (void)checkDynamics(s.m, s.task, s.data, s.short_v);
  }, {"checkDynamics: qd", "expected " + n});
  refuses("setDrivenState", [&] { setDrivenState(s.r.motion, 1, s.q, s.short_v, s.qdd); }, {"setDrivenState: qd"});
  refuses("setDrivenState variable", [&] {
    std::vector<DrivenMotion> bad = {{s.nv + 3, 0, 0, 0, 0}};
    setDrivenState(bad, 1, s.q, s.qd, s.qdd);
  }, {"setDrivenState: motion variable", "out of range"});
  const int nd = s.task.nd(), nl = s.m.nloops();
  Eigen::MatrixXd wrong(2, 2);
  refuses("computeLoopJacobian J", [&] { computeLoopJacobian(s.m, s.data, wrong); },
          {"computeLoopJacobian: J is 2 x 2, expected " + std::to_string(6 * nl) + " x " + n});
  refuses("computeDrivenJacobian S", [&] { computeDrivenJacobian(s.m, s.task, s.data, wrong); },
          {"computeDrivenJacobian: S is 2 x 2, expected " + n + " x " + std::to_string(nd)});
  refuses("computeTreePointJacobian J", [&] { computeTreePointJacobian(s.m, s.data, 1, Vector3::Zero(), wrong); },
          {"expected 3 x " + n});
  refuses("computeTreeFrameJacobian J", [&] { computeTreeFrameJacobian(s.m, s.data, 1, wrong); }, {"expected 6 x " + n});
  refuses("computePointJacobian J", [&] { computePointJacobian(s.m, s.task, s.data, 1, Vector3::Zero(), wrong); },
          {"expected 3 x " + std::to_string(nd)});
  refuses("computeFrameJacobian J", [&] { computeFrameJacobian(s.m, s.task, s.data, 1, wrong); },
          {"expected 6 x " + std::to_string(nd)});
}

TEST_CASE("a Data of another Model or task, and a task of another Model, are refused", "[arguments]")
{
  Setup s;
  Data other_model(s.fb.model, s.fb.task);
  Data other_task(s.m, s.other_task);
  Data tree_only(s.m);
  const std::vector<std::string> model = {"the Data was made for another Model"};
  const std::vector<std::string> task = {"the Data was made for another task"};
  refuses("Data with a task of another Model", [&] { Data d(s.m, s.fb.task); }, {"Data: the task was made for another Model"});
  refuses("updatePlacements", [&] { updatePlacements(s.m, other_model, s.q); }, model);
  refuses("updateVelocities", [&] { updateVelocities(s.m, other_model, s.qd); }, model);
  refuses("updateAccelerations", [&] { updateAccelerations(s.m, other_model, s.qd, s.qdd); }, model);
  refuses("solveLoopClosure, other Model", [&] { (void)solveLoopClosure(s.m, s.task, other_model, s.q); }, model);
  refuses("solveLoopClosure, other task", [&] { (void)solveLoopClosure(s.m, s.task, other_task, s.q); }, task);
  refuses("solveLoopClosure, no task", [&] { (void)solveLoopClosure(s.m, s.task, tree_only, s.q); }, {"the Data was made without a task"});
  refuses("solveLoopClosure, task of another Model", [&] { (void)solveLoopClosure(s.m, s.fb.task, s.data, s.q); },
          {"solveLoopClosure: the task was made for another Model"});
  refuses("solveLoopVelocity", [&] { solveLoopVelocity(s.m, s.task, other_task, s.qd); }, task);
  refuses("solveLoopAcceleration", [&] { solveLoopAcceleration(s.m, s.task, other_task, s.qd, s.qdd); }, task);
  refuses("analyzeKinematics", [&] {
    VectorX q = s.q;
    (void)analyzeKinematics(s.m, s.task, other_task, q, s.qd, s.qdd);
  }, task);
  refuses("checkMobility", [&] { (void)checkMobility(s.m, s.fb.task, s.q); }, {"checkMobility: the task was made for another Model"});
  refuses("computeDynamics", [&] { computeDynamics(s.m, s.task, other_task); }, task);
  refuses("checkDynamics", [&] { (void)checkDynamics(s.m, s.task, other_model, s.qd); }, {"another Model"});
  refuses("staticIndeterminacy", [&] { (void)staticIndeterminacy(s.m, s.task, other_task); }, task);
  refuses("pointState", [&] { (void)pointState(s.m, other_model, 1, Vector3::Zero()); }, model);
  Eigen::MatrixXd J(6 * s.m.nloops(), s.nv), S(s.nv, s.task.nd());
  refuses("computeLoopJacobian", [&] { computeLoopJacobian(s.m, other_model, J); }, model);
  refuses("computeDrivenJacobian", [&] { computeDrivenJacobian(s.m, s.task, other_task, S); }, task);
}

TEST_CASE("indices out of range and unclosed loops are refused", "[arguments]")
{
  Setup s;
  const std::string links = std::to_string(s.m.nlinks());
  Eigen::MatrixXd Jp(3, s.nv), Jf(6, s.nv);
  refuses("pointState link", [&] { (void)pointState(s.m, s.data, s.m.nlinks(), Vector3::Zero()); },
          {"pointState: link " + links + " is out of range [0, " + links + ")"});
  refuses("angularVelocity", [&] { (void)angularVelocity(s.data, -1); }, {"angularVelocity: link -1"});
  refuses("angularAcceleration", [&] { (void)angularAcceleration(s.data, 99); }, {"angularAcceleration: link 99"});
  refuses("computeTreePointJacobian link", [&] { computeTreePointJacobian(s.m, s.data, 99, Vector3::Zero(), Jp); }, {"link 99"});
  refuses("computeTreeFrameJacobian link", [&] { computeTreeFrameJacobian(s.m, s.data, -2, Jf); }, {"link -2"});
  refuses("computeDynamics load", [&] {
    Load l;
    l.link = 42;
    computeDynamics(s.m, s.task, s.data, {l});
  }, {"computeDynamics: load link 42"});
  // Placements at an arbitrary q do not close the loops: what needs a closure refuses.
  updatePlacements(s.m, s.data, s.q);
  CHECK(!s.data.closed);
  Eigen::MatrixXd S(s.nv, s.task.nd());
  const std::vector<std::string> unclosed = {"the loops of this Data are not closed"};
  refuses("computeDynamics", [&] { computeDynamics(s.m, s.task, s.data); }, unclosed);
  refuses("solveLoopVelocity", [&] { solveLoopVelocity(s.m, s.task, s.data, s.qd); }, unclosed);
  refuses("solveLoopAcceleration", [&] { solveLoopAcceleration(s.m, s.task, s.data, s.qd, s.qdd); }, unclosed);
  refuses("computeDrivenJacobian", [&] { computeDrivenJacobian(s.m, s.task, s.data, S); }, unclosed);
  // Points and loads given to the loaders' checks: ModelError, itself an std::invalid_argument.
  refuses("checkPoints", [&] { checkPoints(s.m, std::vector<Point>{{"p", 99, Vector3::Zero()}}); }, {"point 'p'"});
  refuses("checkLoads", [&] {
    Load l;
    checkLoads(s.m, {l});
  }, {"a load on the ground link has no effect"});
}
