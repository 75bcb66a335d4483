// The open-loop equivalent (open_loop.hpp) and the comparison run (compare.hpp).
//
// - The definition on the thesis robot, the palletizing arm and variants of it: which links are
//   dropped (loop links that carry nothing, and links welded to them), which are kept (a load on a
//   loop link keeps it), which joints are driven, how the actuators correspond.
// - Consistency: the kept links of the equivalent have, at the mixed-loop run's q, qd, qdd, the
//   placements, twists and accelerations of the mixed-loop run (1e-12).
// - Validation: runComparison's open-loop efforts against Orocos KDL's recursive Newton-Euler on
//   the serial chain written from the configuration's JSON (kdl_config_chain.hpp), 1e-9 relative;
//   its mixed-loop efforts are runInMemory's reaction efforts, exactly; the peak and RMS.
// - Argument checks, and the equivalent of a float Model.

#include <mixedloop/compare.hpp>
#include <mixedloop/open_loop.hpp>
#include <mixedloop/run_arrays.hpp>

#include "test_paths.hpp"
#include "catch.hpp"
#include "support/kdl_config_chain.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

using namespace mixedloop;
using nlohmann::json;

namespace {

std::string sourcePath(const std::string& rel) { return std::string(MIXEDLOOP_SOURCE_DIR) + "/" + rel; }

json readJson(const std::string& path)
{
  json j;
  std::ifstream(path) >> j;
  return j;
}

RunConfig fromJson(const json& j, const std::string& name)
{
  return parseRunConfig(j.dump(), name, sourcePath("data/examples"));
}

std::vector<std::string> linkNames(const Model& m, const std::vector<int>& links)
{
  std::vector<std::string> n;
  for (int l : links) n.push_back(m.links[static_cast<std::size_t>(l)].name);
  return n;
}

std::vector<std::string> jointNames(const Model& m, const std::vector<int>& joints)
{
  std::vector<std::string> n;
  for (int j : joints) n.push_back(m.joints[static_cast<std::size_t>(j)].name);
  return n;
}

std::vector<std::string> variableNames(const Model& m, const std::vector<int>& vars)
{
  std::vector<std::string> n;
  for (int v : vars) n.push_back(m.joints[static_cast<std::size_t>(m.variables[static_cast<std::size_t>(v)].joint)].name);
  return n;
}

using Names = std::vector<std::string>;

/// Runs the comparison and checks it against KDL on `chain` and against runInMemory; returns the
/// worst relative difference from KDL.
double checkAgainstKdl(const RunConfig& config, const json& cfg, const Names& chain_joints)
{
  const CompareResult r = runComparison(config);
  INFO(r.outcome.message);
  REQUIRE(r.outcome.ok());
  REQUIRE(r.steps == config.steps);
  const auto chain = mixedloop_test::kdlChainFromConfig(cfg, chain_joints);
  const RunArrays run = runInMemory(config, {Table::Reactions});
  const TableArray& reactions = run.table(Table::Reactions);
  const int effort_col = static_cast<int>(std::find(reactions.layout.number_columns.begin(),
                                                    reactions.layout.number_columns.end(), "effort") -
                                          reactions.layout.number_columns.begin());
  // The mixed-loop motion, step by step, as the run loop makes it.
  const Model& m = config.model;
  Data data(m, config.actuation);
  VectorX q = config.q_start, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
  const auto n = r.actuators.variables.size();
  double worst = 0;
  for (int step = 1; step <= r.steps; ++step) {
    setDrivenState(config.motion, step, q, qd, qdd);
    REQUIRE(analyzeKinematics(m, config.actuation, data, q, qd, qdd, config.solver));
    std::vector<double> kq, kqd, kqdd;
    for (const auto& name : chain.joints) {
      const int v = m.joints[static_cast<std::size_t>(m.findJoint(name))].var_theta;
      kq.push_back(q[v]);
      kqd.push_back(qd[v]);
      kqdd.push_back(qdd[v]);
    }
    const std::vector<double> tau = chain.torques(kq, kqd, kqdd);
    double big = 0;
    for (double t : tau) big = std::max(big, std::abs(t));
    for (std::size_t i = 0; i < n; ++i) {
      const int v = r.actuators.variables[i];
      const std::string name = variableNames(m, {v})[0];
      INFO("step " << step << ", joint " << name);
      if (r.actuators.mixed[i]) {
        CHECK(r.mixed(step - 1, static_cast<int>(i)) ==
              reactions.at(step - 1, m.variables[static_cast<std::size_t>(v)].joint, effort_col));
      } else {
        CHECK(std::isnan(r.mixed(step - 1, static_cast<int>(i))));
      }
      const auto k = static_cast<std::size_t>(std::find(chain.joints.begin(), chain.joints.end(), name) - chain.joints.begin());
      CHECK(bool(r.actuators.open[i]) == (k < chain.joints.size()));
      if (!r.actuators.open[i]) {
        CHECK(std::isnan(r.open(step - 1, static_cast<int>(i))));
        continue;
      }
      const double e = r.open(step - 1, static_cast<int>(i));
      INFO("open-loop effort " << e << ", KDL " << tau[k]);
      CHECK(std::abs(e - tau[k]) <= 1e-9 * big);
      worst = std::max(worst, std::abs(e - tau[k]) / big);
    }
  }
  // Peak |effort| (first step reaching it) and RMS of every column.
  for (std::size_t i = 0; i < n; ++i)
    for (int robot = 0; robot < 2; ++robot) {
      const EffortSummary& s = robot == 0 ? r.summary_mixed[i] : r.summary_open[i];
      const bool is = robot == 0 ? r.actuators.mixed[i] : r.actuators.open[i];
      if (!is) {
        CHECK(std::isnan(s.peak));
        CHECK(s.peak_step == 0);
        continue;
      }
      double peak = -1, sum = 0;
      int at = 0;
      for (int k = 0; k < r.steps; ++k) {
        const double e = robot == 0 ? r.mixed(k, static_cast<int>(i)) : r.open(k, static_cast<int>(i));
        if (std::abs(e) > peak) {
          peak = std::abs(e);
          at = k + 1;
        }
        sum += e * e;
      }
      CHECK(s.peak == peak);
      CHECK(s.peak_step == at);
      CHECK(std::abs(s.rms - std::sqrt(sum / r.steps)) <= 1e-14 * peak);
    }
  return worst;
}

}  // namespace

TEST_CASE("open-loop equivalent of the thesis robot: link 10 and the cut joint 11 go, every other joint is driven")
{
  const RunConfig c = loadRunConfig(sourcePath("data/kulkarni1985/config.json"));
  const OpenLoopEquivalent eq = makeOpenLoopEquivalent(c.model, c.loads);
  CHECK(linkNames(c.model, eq.dropped_links) == Names{"10"});
  CHECK(jointNames(c.model, eq.dropped_joints) == Names{"10", "11"});
  CHECK(eq.dropped_mass == 10);
  CHECK(eq.model.nloops() == 0);
  CHECK(linkNames(eq.model, [&] { std::vector<int> a; for (int l = 1; l < eq.model.nlinks(); ++l) a.push_back(l); return a; }()) ==
        Names{"1", "2", "3", "4", "5", "6", "7", "8"});
  CHECK(variableNames(eq.model, eq.task.driven_variables) == Names{"1", "2", "3", "4", "6", "7", "8"});
  CHECK(eq.task.nu() == 0);
  for (int l = 1; l < eq.model.nlinks(); ++l) {
    const auto& a = eq.model.links[static_cast<std::size_t>(l)];
    const auto& b = c.model.links[static_cast<std::size_t>(eq.link_of[static_cast<std::size_t>(l)])];
    CHECK(a.name == b.name);
    CHECK(a.inertia.mass == b.inertia.mass);
  }
  CHECK(eq.model.gravity == c.model.gravity);

  const ActuatorCorrespondence a = actuatorCorrespondence(c.model, c.actuation, eq);
  CHECK(variableNames(c.model, a.variables) == Names{"1", "2", "3", "4", "6", "7", "8", "11"});
  CHECK(a.loop_set == std::vector<int>{-1, -1, 0, 0, -1, -1, -1, 0});
  REQUIRE(a.loop_sets.size() == 1);
  CHECK(variableNames(c.model, a.loop_sets[0].mixed) == Names{"11"});
  CHECK(variableNames(c.model, a.loop_sets[0].open) == Names{"3", "4"});
}

TEST_CASE("open-loop equivalent: the kept links move as in the mixed-loop run")
{
  for (const char* file : {"data/kulkarni1985/config.json", "data/examples/palletizing_arm.json"}) {
    INFO(file);
    const RunConfig c = loadRunConfig(sourcePath(file));
    const OpenLoopEquivalent eq = makeOpenLoopEquivalent(c.model, c.loads);
    Data data(c.model, c.actuation), open(eq.model, eq.task);
    VectorX q = c.q_start, qd = VectorX::Zero(c.model.nv()), qdd = VectorX::Zero(c.model.nv());
    VectorX qo(eq.model.nv()), qdo(eq.model.nv()), qddo(eq.model.nv());
    double worst = 0;
    for (int step = 1; step <= c.steps; ++step) {
      setDrivenState(c.motion, step, q, qd, qdd);
      REQUIRE(analyzeKinematics(c.model, c.actuation, data, q, qd, qdd, c.solver));
      openLoopState(eq, q, qo);
      openLoopState(eq, qd, qdo);
      openLoopState(eq, qdd, qddo);
      REQUIRE(analyzeKinematics(eq.model, eq.task, open, qo, qdo, qddo));
      for (int l = 1; l < eq.model.nlinks(); ++l) {
        const auto ml = static_cast<std::size_t>(eq.link_of[static_cast<std::size_t>(l)]);
        const auto ol = static_cast<std::size_t>(l);
        worst = std::max(worst, (open.oMi[ol].matrix() - data.oMi[ml].matrix()).cwiseAbs().maxCoeff());
        worst = std::max(worst, (open.v[ol] - data.v[ml]).cwiseAbs().maxCoeff() / (1 + data.v[ml].norm()));
        worst = std::max(worst, (open.a[ol] - data.a[ml]).cwiseAbs().maxCoeff() / (1 + data.a[ml].norm()));
      }
    }
    CHECK(worst < 1e-12);
    WARN(file << ": kept links against the mixed-loop run, largest difference " << worst);
  }
}

TEST_CASE("open-loop equivalent: a link welded to a loop link goes with it; a load on a loop link keeps it")
{
  json cfg = readJson(sourcePath("data/examples/palletizing_arm.json"));
  SECTION("a counterweight welded to the crank is dropped with it")
  {
    cfg["links"].push_back({{"name", "counterweight"}, {"mass", 6}, {"com", {0, 0, 0}}});
    cfg["joints"].push_back({{"name", "weld"}, {"type", "fixed"}, {"parent", "crank"}, {"child", "counterweight"},
                             {"origin", {{"xyz", {-0.2, 0, 0}}, {"rpy", {0, 0, 0}}}}, {"axis", {0, 0, 1}}});
    const RunConfig c = fromJson(cfg, "counterweight.json");
    const OpenLoopEquivalent eq = makeOpenLoopEquivalent(c.model, c.loads);
    CHECK(linkNames(c.model, eq.dropped_links) == Names{"crank", "rod", "counterweight"});
    CHECK(eq.dropped_mass == 13);
    CHECK(variableNames(eq.model, eq.task.driven_variables) == Names{"base", "shoulder", "elbow", "wrist"});
  }
  SECTION("a load on the rod keeps the rod and the crank, both driven")
  {
    cfg["loads"].push_back({{"link", "rod"}, {"point", {0.5, 0, 0}}, {"force", {0, 0, -30}}, {"moment", {0, 0, 0}}});
    const RunConfig c = fromJson(cfg, "rod_load.json");
    const OpenLoopEquivalent eq = makeOpenLoopEquivalent(c.model, c.loads);
    CHECK(eq.dropped_links.empty());
    CHECK(jointNames(c.model, eq.dropped_joints) == Names{"rod_forearm"});
    CHECK(variableNames(eq.model, eq.task.driven_variables) ==
          Names{"base", "shoulder", "elbow", "wrist", "forearm_drive", "crank_rod"});
    REQUIRE(eq.loads.size() == 3);
    CHECK(eq.model.links[static_cast<std::size_t>(eq.loads[2].link)].name == "rod");
    const ActuatorCorrespondence a = actuatorCorrespondence(c.model, c.actuation, eq);
    REQUIRE(a.loop_sets.size() == 1);
    CHECK(a.loop_sets[0].mixed.empty());
    CHECK(variableNames(c.model, a.loop_sets[0].open) == Names{"elbow", "crank_rod"});
  }
  SECTION("keep_links keeps a loop link; an unknown name is refused")
  {
    const RunConfig c = fromJson(cfg, "arm.json");
    const OpenLoopEquivalent eq = makeOpenLoopEquivalent(c.model, c.loads, {"crank"});
    CHECK(linkNames(c.model, eq.dropped_links) == Names{"rod"});
    CHECK_THROWS_AS(makeOpenLoopEquivalent(c.model, c.loads, {"nosuch"}), ModelError);
    CompareOptions options;
    options.keep_links = {"nosuch"};
    CHECK_THROWS_WITH(runComparison(c, options), "arm.json: no link 'nosuch' to keep in the open-loop equivalent");
  }
}

TEST_CASE("runComparison: the thesis robot's open-loop efforts against KDL")
{
  const std::string path = sourcePath("data/kulkarni1985/config.json");
  const double worst = checkAgainstKdl(loadRunConfig(path), readJson(path), {"1", "2", "3", "4", "5", "6", "7", "8"});
  WARN("thesis robot (library): open-loop efforts against KDL, worst relative difference " << worst);
}

TEST_CASE("runComparison: the palletizing arm's open-loop efforts against KDL, also with more steps and accelerations")
{
  const std::string path = sourcePath("data/examples/palletizing_arm.json");
  json cfg = readJson(path);
  double worst = checkAgainstKdl(loadRunConfig(path), cfg, {"base", "shoulder", "elbow", "wrist"});
  cfg["motion"]["steps"] = 30;  // the crank meets the upper arm's direction (a dead point) at step 41
  cfg["motion"]["driven"][0]["acceleration"] = -3.0;
  cfg["motion"]["driven"][3]["velocity"] = 2.5;
  cfg["gravity"] = {0.3, -0.2, -9.81};
  worst = std::max(worst, checkAgainstKdl(fromJson(cfg, "arm30.json"), cfg, {"base", "shoulder", "elbow", "wrist"}));
  WARN("palletizing arm (library): open-loop efforts against KDL, worst relative difference " << worst);
}

TEST_CASE("open-loop equivalent: the actuators' power differs by the dropped links' energy rate")
{
  // Mixed: sum(effort qd) + P_loads = d/dt(energy of every link); open-loop: the same over the
  // kept links, which move alike and bear every load. So the difference of the two actuator
  // powers is the rate of change of the dropped links' kinetic and potential energy, computed
  // here from their mass properties and the mixed-loop run's twists.
  for (const char* file : {"data/kulkarni1985/config.json", "data/examples/palletizing_arm.json"}) {
    INFO(file);
    const RunConfig c = loadRunConfig(sourcePath(file));
    const Model& m = c.model;
    const OpenLoopEquivalent eq = makeOpenLoopEquivalent(m, c.loads);
    REQUIRE(!eq.dropped_links.empty());
    Data data(m, c.actuation), open(eq.model, eq.task);
    VectorX q = c.q_start, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
    VectorX qo(eq.model.nv()), qdo(eq.model.nv()), qddo(eq.model.nv());
    double worst = 0;
    for (int step = 1; step <= c.steps; ++step) {
      setDrivenState(c.motion, step, q, qd, qdd);
      REQUIRE(analyzeKinematics(m, c.actuation, data, q, qd, qdd, c.solver));
      computeDynamics(m, c.actuation, data, c.loads);
      openLoopState(eq, q, qo);
      openLoopState(eq, qd, qdo);
      openLoopState(eq, qdd, qddo);
      REQUIRE(analyzeKinematics(eq.model, eq.task, open, qo, qdo, qddo));
      computeDynamics(eq.model, eq.task, open, eq.loads);
      double p_mixed = 0, p_open = 0, scale = 0;
      for (int v : c.actuation.driven_variables) {
        p_mixed += data.effort[v] * qd[v];
        scale += std::abs(data.effort[v] * qd[v]);
      }
      for (int v : eq.task.driven_variables) {
        p_open += open.effort[v] * qdo[v];
        scale += std::abs(open.effort[v] * qdo[v]);
      }
      double rate = 0;
      for (int l : eq.dropped_links) {
        const auto& in = m.links[static_cast<std::size_t>(l)].inertia;
        const Transform& T = data.oMi[static_cast<std::size_t>(l)];
        const Vector6& V = data.v[static_cast<std::size_t>(l)];
        const Vector6& A = data.a[static_cast<std::size_t>(l)];
        const Vector3 w = V.tail<3>(), alpha = A.tail<3>();
        const Vector3 x = T * in.com;                       // centre of mass, base frame
        const Vector3 vc = V.head<3>() + w.cross(x);
        const Vector3 ac = A.head<3>() + alpha.cross(x) + w.cross(vc);
        const Matrix3 Iw = T.linear() * in.inertia * T.linear().transpose();
        const double term = in.mass * vc.dot(ac - m.gravity) + w.dot(Iw * alpha);
        rate += term;
        scale += std::abs(in.mass * vc.dot(ac)) + std::abs(in.mass * vc.dot(m.gravity)) + std::abs(w.dot(Iw * alpha));
      }
      const double diff = std::abs((p_mixed - p_open) - rate) / scale;
      INFO("step " << step << ": mixed power " << p_mixed << ", open-loop " << p_open << ", dropped links' energy rate " << rate);
      CHECK(diff < 1e-12);
      worst = std::max(worst, diff);
    }
    WARN(file << ": actuator powers against the dropped links' energy rate, largest relative difference " << worst);
  }
}

TEST_CASE("open-loop equivalent: argument checks, and a float Model")
{
  const RunConfig c = loadRunConfig(sourcePath("data/examples/palletizing_arm.json"));
  const OpenLoopEquivalent eq = makeOpenLoopEquivalent(c.model, c.loads);
  VectorX wrong(3), out(eq.model.nv());
  CHECK_THROWS_AS(openLoopState(eq, wrong, out), std::invalid_argument);
  VectorX q = VectorX::Zero(c.model.nv()), small(2);
  CHECK_THROWS_AS(openLoopState(eq, q, small), std::invalid_argument);
  const RunConfig other = loadRunConfig(sourcePath("data/kulkarni1985/config.json"));
  CHECK_THROWS_AS(actuatorCorrespondence(c.model, other.actuation, eq), std::invalid_argument);

  const ModelTpl<float> mf = c.model.cast<float>();
  std::vector<LoadTpl<float>> lf;
  for (const auto& l : c.loads) lf.push_back(l.cast<float>());
  const OpenLoopEquivalentTpl<float> ef = makeOpenLoopEquivalent(mf, lf);
  CHECK(ef.dropped_links == eq.dropped_links);
  CHECK(ef.model.nv() == eq.model.nv());
}
