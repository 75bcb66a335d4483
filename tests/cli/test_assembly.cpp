// Assembly without estimates (issue 12, items 5 and 6): findAssemblies against the closed forms
// of a four-bar, a five-bar and a spatial RSUR loop whose zero poses are not assembled; the
// branches `mlrobot check` lists; motion.assembly (each branch gives the tables of a run from
// estimates near it); a loop that closes nowhere gets a message about the closure, not about
// mobility; a wrong driven pair gets both faults and the joints that would do.

#include "test_paths.hpp"
#include "catch.hpp"
#include "cli/run_command.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/run_arrays.hpp>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

using namespace mixedloop;
using mixedloop_test::has;

namespace {

const double kPi = 3.14159265358979323846;
const double kDeg = kPi / 180;
const std::string kData = std::string(MIXEDLOOP_SOURCE_DIR) + "/tests/data/assembly/";
const std::string kOut = std::string(MIXEDLOOP_BINARY_DIR) + "/assembly_out";

mixedloop_test::CommandResult mlrobot(const std::vector<std::string>& args, const std::string& tag)
{
  return mixedloop_test::runProgramIn(kOut, MIXEDLOOP_MLROBOT, args, tag);
}

nlohmann::json readJson(const std::string& path)
{
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

RunConfig parse(const nlohmann::json& j, const std::string& name)
{
  return parseRunConfig(j.dump(), kData + name, kData);
}

double wrap(double a) { return a - 2 * kPi * std::floor((a + kPi) / (2 * kPi)); }

/// The closed poses at step 1 of a configuration, by findAssemblies; `seconds` its wall time
/// (the best of 5).
AssemblyResult branchesOf(const RunConfig& c, double* seconds = nullptr)
{
  VectorX q = c.q_start, qd = VectorX::Zero(c.model.nv()), qdd = qd;
  setDrivenState(c.motion, 1, q, qd, qdd);
  Data data(c.model, c.actuation);
  AssemblyResult a;
  double best = 1e300;
  for (int i = 0; i < (seconds ? 5 : 1); ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    a = findAssemblies(c.model, c.actuation, data, q, c.solver);
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  if (seconds) *seconds = best;
  return a;
}

int var(const Model& m, const std::string& joint) { return m.joints[static_cast<std::size_t>(m.findJoint(joint))].var_theta; }

/// The two intersections of the circles (p, r1) and (q, r2) in the plane.
std::vector<Eigen::Vector2d> circles(const Eigen::Vector2d& p, double r1, const Eigen::Vector2d& q, double r2)
{
  const double d = (q - p).norm();
  const double a = (r1 * r1 - r2 * r2 + d * d) / (2 * d);
  const double h = std::sqrt(r1 * r1 - a * a);
  const Eigen::Vector2d u = (q - p) / d, n(-u.y(), u.x());
  return {p + a * u + h * n, p + a * u - h * n};
}

double angleOf(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }

/// The angles of a closed-form branch found among the poses (each unknown within tol, modulo 2 pi).
bool found(const Model& m, const AssemblyResult& a, const std::vector<std::pair<std::string, double>>& expected,
           double tol, double& worst)
{
  for (const auto& p : a.poses) {
    double w = 0;
    for (const auto& [joint, value] : expected) w = std::max(w, std::abs(wrap(p.q[var(m, joint)] - value)));
    if (w <= tol) {
      worst = std::max(worst, w);
      return true;
    }
  }
  return false;
}

/// "branch k: 'j2' X deg, ..." lines of `mlrobot check`: per branch, joint -> value (file units).
std::vector<std::map<std::string, double>> listedBranches(const std::string& out)
{
  std::vector<std::map<std::string, double>> b;
  std::istringstream in(out);
  std::string line;
  const std::regex value("'([^']+)' (-?[0-9.e+-]+) (deg|rad|m)");
  while (std::getline(in, line)) {
    if (line.rfind("  branch ", 0) != 0) continue;
    std::map<std::string, double> v;
    for (auto it = std::sregex_iterator(line.begin(), line.end(), value); it != std::sregex_iterator(); ++it)
      v[(*it)[1]] = std::stod((*it)[2]);
    b.push_back(v);
  }
  return b;
}

/// Every number of every table of a and b within 1e-9 max(1, |a|, |b|), except step 1's solver
/// iterations (Newton from other starts); returns the largest relative difference.
double compareTables(const RunArrays& a, const RunArrays& b)
{
  REQUIRE(a.outcome.ok());
  REQUIRE(b.outcome.ok());
  double worst = 0;
  for (std::size_t t = 0; t < kTableCount; ++t) {
    const TableArray& x = a.tables[t];
    const TableArray& y = b.tables[t];
    REQUIRE(x.values.size() == y.values.size());
    const int cols = x.layout.columns(), rows = x.layout.rows();
    for (int s = 0; s < x.steps; ++s)
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
          if (static_cast<Table>(t) == Table::Solver && c == kSolverIterations) continue;
          const double u = x.at(s, r, c), v = y.at(s, r, c);
          if (std::isnan(u) && std::isnan(v)) continue;
          const double d = std::abs(u - v) / std::max({1.0, std::abs(u), std::abs(v)});
          INFO("table " << tableName(static_cast<Table>(t)) << " step " << (s + 1) << " row " << r << " column " << c
                        << ": " << u << " against " << v);
          CHECK(d <= 1e-9);
          worst = std::max(worst, d);
        }
  }
  return worst;
}

/// Each branch chosen by motion.assembly against a run from estimates 0.5 degrees off it.
void eachBranchAsFromEstimates(const std::string& name)
{
  const nlohmann::json base = readJson(kData + name);
  const RunConfig c = parse(base, name);
  const AssemblyResult a = branchesOf(c);
  REQUIRE(!a.poses.empty());
  double worst = 0;
  for (std::size_t b = 0; b < a.poses.size(); ++b) {
    INFO(name << " branch " << (b + 1));
    nlohmann::json chosen = base;
    chosen["motion"]["assembly"] = static_cast<int>(b + 1);
    nlohmann::json near = base;
    for (int v : c.actuation.unknown_variables) {
      const auto& j = c.model.joints[static_cast<std::size_t>(c.model.variables[static_cast<std::size_t>(v)].joint)];
      const double to_unit = c.units.angle == AngleUnit::Degree ? 1 / kDeg : 1.0;
      near["motion"]["estimates"][j.name] = (a.poses[b].q[v] + 0.5 * kDeg) * to_unit;
    }
    const RunArrays x = runInMemory(parse(chosen, name));
    const RunArrays y = runInMemory(parse(near, name));
    worst = std::max(worst, compareTables(x, y));
  }
  std::printf("%s: %zu branches, each against a run from estimates 0.5 deg off it: largest difference %.3g (tolerance 1e-9)\n",
              name.c_str(), a.poses.size(), worst);
}

}  // namespace

TEST_CASE("a four-bar without estimates: both closed-form branches, listed by mlrobot check")
{
  const RunConfig c = loadRunConfig(kData + "four_bar.json");
  double seconds = 0;
  const AssemblyResult a = branchesOf(c, &seconds);
  std::printf("four-bar: findAssemblies, %d starts, in %.3g ms (best of 5; not asserted)\n", a.starts, 1e3 * seconds);
  REQUIRE(a.poses.size() == 2);
  // Closed form (DH, frames at the distal ends): B on the crank, D = (-ground, 0), C where the
  // coupler and rocker circles meet; relative angles from the absolute ones.
  const double a1 = 1.5, a2 = 3.5, a3 = 3.0, a4 = 4.0, phi1 = 40 * kDeg;
  const Eigen::Vector2d B(a1 * std::cos(phi1), a1 * std::sin(phi1)), D(-a4, 0);
  double worst = 0;
  const auto listed = listedBranches(mlrobot({"check", kData + "four_bar.json"}, "check_four_bar").out);
  REQUIRE(listed.size() == 2);
  for (const Eigen::Vector2d& C : circles(B, a2, D, a3)) {
    const double phi2 = angleOf(C - B), phi3 = angleOf(D - C);
    const std::vector<std::pair<std::string, double>> cf{{"j2", phi2 - phi1}, {"j3", phi3 - phi2}, {"j4", -phi3}};
    CHECK(found(c.model, a, cf, 1e-9, worst));
    bool in_list = false;
    for (const auto& l : listed) {
      bool all = true;
      for (const auto& [joint, value] : cf) all = all && std::abs(wrap((l.at(joint) - value / kDeg) * kDeg)) < 1e-8;
      in_list = in_list || all;
    }
    CHECK(in_list);
  }
  std::printf("four-bar: both branches against the closed form, largest error %.3g rad (tolerance 1e-9)\n", worst);
}

TEST_CASE("a five-bar driven at two joints, without estimates: both closed-form branches")
{
  const RunConfig c = loadRunConfig(kData + "five_bar.json");
  double seconds = 0;
  const AssemblyResult a = branchesOf(c, &seconds);
  std::printf("five-bar: findAssemblies, %d starts, in %.3g ms (best of 5; not asserted)\n", a.starts, 1e3 * seconds);
  REQUIRE(a.poses.size() == 2);
  const double a1 = 1, a2 = 2, a3 = 2, a4 = 1, a5 = 1.5, t1 = 100 * kDeg, t5 = 120 * kDeg;
  const Eigen::Vector2d B(a1 * std::cos(t1), a1 * std::sin(t1));
  const Eigen::Vector2d F(-a5, 0);
  const double phi4 = -t5;
  const Eigen::Vector2d E = F - a4 * Eigen::Vector2d(std::cos(phi4), std::sin(phi4));
  double worst = 0;
  for (const Eigen::Vector2d& C : circles(B, a2, E, a3)) {
    const double phi2 = angleOf(C - B), phi3 = angleOf(E - C);
    CHECK(found(c.model, a, {{"j2", phi2 - t1}, {"j3", phi3 - phi2}, {"j4", phi4 - phi3}}, 1e-9, worst));
  }
  std::printf("five-bar: both branches against the closed form, largest error %.3g rad (tolerance 1e-9)\n", worst);
  const auto listed = listedBranches(mlrobot({"check", kData + "five_bar.json"}, "check_five_bar").out);
  CHECK(listed.size() == 2);
}

TEST_CASE("a spatial RSUR loop without estimates: every branch puts the rod's end on a closed-form point, both are reached")
{
  const RunConfig c = loadRunConfig(kData + "spatial_rsur.json");
  double seconds = 0;
  const AssemblyResult a = branchesOf(c, &seconds);
  std::printf("spatial RSUR: findAssemblies, %d starts, in %.3g ms (best of 5; not asserted)\n", a.starts, 1e3 * seconds);
  REQUIRE(a.poses.size() >= 2);
  // The rod's end C is on the rocker's circle (plane x = 0, centre (0, 2, 2), radius 2) and 3
  // from the crank's tip B = (cos phi, sin phi, 0): 4 (2 - sin phi) cos psi + 8 sin psi = 4 sin phi - 4.
  const double phi = 30 * kDeg;
  const double A = 4 * (2 - std::sin(phi)), Bc = 8, K = 4 * std::sin(phi) - 4;
  std::vector<Eigen::Vector3d> cf;
  for (double sign : {1.0, -1.0}) {
    const double psi = std::atan2(Bc, A) + sign * std::acos(K / std::hypot(A, Bc));
    cf.emplace_back(0, 2 + 2 * std::cos(psi), 2 + 2 * std::sin(psi));
  }
  Data d(c.model);
  std::vector<int> hits(2, 0);
  double worst = 0;
  const int rocker = c.model.findLink("rocker");
  for (const auto& p : a.poses) {
    updatePlacements(c.model, d, p.q);
    const Eigen::Vector3d C = d.oMi[static_cast<std::size_t>(rocker)].translation();
    const double e0 = (C - cf[0]).norm(), e1 = (C - cf[1]).norm();
    const int k = e0 < e1 ? 0 : 1;
    ++hits[static_cast<std::size_t>(k)];
    worst = std::max(worst, std::min(e0, e1));
  }
  CHECK(worst < 1e-9);
  CHECK(hits[0] > 0);
  CHECK(hits[1] > 0);
  std::printf("spatial RSUR: %zu joint-space branches (%d and %d on the two closed-form points), largest distance %.3g (tolerance 1e-9)\n",
              a.poses.size(), hits[0], hits[1], worst);
  const auto r = mlrobot({"check", kData + "spatial_rsur.json"}, "check_spatial");
  CHECK(r.exit_code == 0);
  CHECK(listedBranches(r.out).size() == a.poses.size());
}

TEST_CASE("each branch picked by motion.assembly gives the tables of a run from estimates near it")
{
  eachBranchAsFromEstimates("four_bar.json");
  eachBranchAsFromEstimates("five_bar.json");
  eachBranchAsFromEstimates("spatial_rsur.json");
}

TEST_CASE("motion.assembly: \"nearest\" over the estimates given, a branch out of range or a bad value exit 3")
{
  const nlohmann::json base = readJson(kData + "four_bar.json");
  const AssemblyResult a = branchesOf(parse(base, "four_bar.json"));
  REQUIRE(a.poses.size() == 2);
  for (int b = 0; b < 2; ++b) {
    // A partial estimate: j3 alone, near branch b's j3 (the branches differ in its sign).
    nlohmann::json j = base;
    j["motion"]["assembly"] = "nearest";
    j["motion"]["estimates"] = {{"j3", a.poses[static_cast<std::size_t>(b)].q[2] / kDeg + 10}};
    const RunConfig c = parse(j, "four_bar.json");
    const RunArrays x = runInMemory(c, {Table::Joints});
    REQUIRE(x.outcome.ok());
    CHECK(std::abs(wrap(x.tables[0].at(0, 2, 0) * kDeg - a.poses[static_cast<std::size_t>(b)].q[2])) < 1e-9);
  }
  std::filesystem::create_directories(kOut);
  auto write = [&](const nlohmann::json& j, const std::string& file) {
    std::ofstream(kOut + "/" + file) << j.dump(1);
    return kOut + "/" + file;
  };
  nlohmann::json three = base;
  three["motion"]["assembly"] = 3;
  const std::string p3 = write(three, "branch3.json");
  for (const char* cmd : {"run", "check"}) {
    const auto r = mlrobot({cmd, p3, "-o", kOut + "/o3"}, "branch3");
    const auto rc = std::string(cmd) == "check" ? mlrobot({cmd, p3}, "branch3c") : r;
    INFO(rc.err);
    CHECK(rc.exit_code == 3);
    CHECK(has(rc.err, p3 + ": motion.assembly: branch 3 asked for, but the assembly search found 2 branches"));
  }
  for (const auto& bad : {nlohmann::json("near"), nlohmann::json(0), nlohmann::json(1.5), nlohmann::json(true)}) {
    nlohmann::json j = base;
    j["motion"]["assembly"] = bad;
    const auto r = mlrobot({"check", write(j, "bad.json")}, "bad");
    INFO(bad.dump() << ": " << r.err);
    CHECK(r.exit_code == 3);
    CHECK(has(r.err, "motion.assembly"));
  }
}

TEST_CASE("without estimates a Drake-style four-bar assembles; a loop that closes nowhere gets a message about the closure")
{
  const auto drake = mlrobot({"check", kData + "drake_four_bar.json"}, "drake");
  INFO(drake.out << drake.err);
  CHECK(drake.exit_code == 0);
  CHECK(has(drake.out, "mobility at step 1: ok"));
  CHECK(!has(drake.out, "under-determined"));
  CHECK(listedBranches(drake.out).size() == 2);
  CHECK(mlrobot({"run", kData + "drake_four_bar.json", "-o", kOut + "/drake"}, "drake_run").exit_code == 0);
  for (const char* cmd : {"check", "run"}) {
    const auto r = mlrobot({cmd, kData + "out_of_range.json", "-o", kOut + "/range"}, "range");
    const auto rc = std::string(cmd) == "check" ? mlrobot({cmd, kData + "out_of_range.json"}, "range_c") : r;
    INFO(cmd << ": " << rc.out << rc.err);
    CHECK(rc.exit_code == 4);
    CHECK(has(rc.err, "no assembled pose at the step-1 driven values"));
    // How far the closest start stayed open is where its damped Newton stopped (a local minimum
    // of the residual), not a property of the mechanism: only its form is checked.
    CHECK(has(rc.err, "the closest stayed open by "));
    CHECK(has(rc.err, " at loop 'j4' (scaled residual "));
    CHECK(has(rc.err, "the step-1 driven values are outside the mechanism's range"));
    CHECK(!has(rc.err, "determined"));  // no mobility verdict
  }
}

TEST_CASE("a driven pair that is not independent gets both faults and the joints that would do")
{
  for (const char* cmd : {"check", "run"}) {
    const auto r = std::string(cmd) == "check" ? mlrobot({cmd, kData + "driven_wrong.json"}, "wrong_c")
                                               : mlrobot({cmd, kData + "driven_wrong.json", "-o", kOut + "/wrong"}, "wrong");
    INFO(r.err);
    CHECK(r.exit_code == 3);
    CHECK(has(r.err, "loop 'j5' is both under-determined and over-determined"));
    CHECK(has(r.err, "drive 1 fewer of its joints, e.g. release 'j"));
    CHECK(std::regex_search(r.err, std::regex("largest first: '(j1|j5)' \\([0-9.]+\\), '(j1|j5)' \\([0-9.]+\\)\\);")));
    CHECK(has(r.err, "drive 1 more of its joints, e.g. 'j"));
    CHECK(std::regex_search(r.err, std::regex("largest first: '(j3|j4)' \\(0.71\\), '(j3|j4)' \\(0.71\\)\\)")));
  }
  // The five-bar of data/invalid driven at one joint: under-determined only, every unknown free.
  const auto u = mlrobot({"check", std::string(MIXEDLOOP_SOURCE_DIR) + "/data/invalid/under_determined.json"}, "under");
  CHECK(u.exit_code == 3);
  CHECK(has(u.err, "is under-determined"));
  CHECK(!has(u.err, "over-determined"));
  CHECK(has(u.err, "drive 1 more of its joints, e.g. '"));
  for (const char* j : {"'j2' (", "'j3' (", "'j4' (", "'j5' ("}) CHECK(has(u.err, j));
}

TEST_CASE("following the mobility advice gives a determined loop")
{
  for (const std::string path : {std::string(MIXEDLOOP_SOURCE_DIR) + "/data/invalid/under_determined.json",
                                 kData + "driven_wrong.json"}) {
    INFO(path);
    const RunConfig c = loadRunConfig(path);
    const Model& m = c.model;
    // A closed pose of the mechanism: every loop joint released.
    const Actuation free = makeActuation(m, {});
    Data data(m, free);
    const AssemblyResult a = findAssemblies(m, free, data, c.q_start, c.solver);
    REQUIRE(!a.poses.empty());
    const VectorX& q = a.poses.front().q;
    const MobilityReport r = checkMobility(m, c.actuation, q);
    REQUIRE(!r);
    CHECK(r.under_determined);
    CHECK(static_cast<int>(r.drive_set.size()) == r.unknowns - r.rank_unknown);
    CHECK(static_cast<int>(r.release_set.size()) == r.rank_all - r.rank_unknown);
    std::vector<std::string> driven;
    for (int v : c.actuation.driven_variables)
      if (std::find(r.release_set.begin(), r.release_set.end(), v) == r.release_set.end())
        driven.push_back(m.joints[static_cast<std::size_t>(m.variables[static_cast<std::size_t>(v)].joint)].name);
    for (int v : r.drive_set) driven.push_back(m.joints[static_cast<std::size_t>(m.variables[static_cast<std::size_t>(v)].joint)].name);
    const Actuation fixed = makeActuation(m, driven);
    CHECK(checkMobility(m, fixed, q).kind == MobilityReport::Kind::Ok);
    // Every other suggested joint does as well as the first (any unknown with a share).
    for (int v : r.would_drive) {
      std::vector<std::string> alt(driven.begin(), driven.end() - static_cast<long>(r.drive_set.size()));
      if (r.drive_set.size() != 1) break;
      alt.push_back(m.joints[static_cast<std::size_t>(m.variables[static_cast<std::size_t>(v)].joint)].name);
      CHECK(checkMobility(m, makeActuation(m, alt), q).kind == MobilityReport::Kind::Ok);
    }
  }
}

TEST_CASE("a 6-SPS Gough-Stewart platform: mlrobot check names its six idle leg spins, and poses that differ by "
          "spins alone are one branch")
{
  const std::string path = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/stewart_sps.json";
  const auto r = mlrobot({"check", path}, "check_stewart");
  REQUIRE(r.exit_code == 0);
  CHECK(has(r.out, "idle spins: 6 ("));
  for (int i = 1; i <= 6; ++i) {
    const std::string n = std::to_string(i);
    CHECK(has(r.out, "  'cylinder" + n + "', 'piston" + n + "' about the line through spherical joints 'base" + n +
                         "' and 'top" + n + "'"));
  }
  CHECK(has(r.out, "mobility at step 1: ok"));
  // Every branch is another platform pose (a spin moves no platform), and the estimates' branch
  // is the design pose.
  const RunConfig c = loadRunConfig(path);
  const AssemblyResult a = branchesOf(c);
  REQUIRE(a.poses.size() >= 2);
  CHECK(listedBranches(r.out).size() == a.poses.size());
  Data d(c.model);
  const int platform = c.model.findLink("platform");
  std::vector<Eigen::Isometry3d> poses;
  for (const auto& p : a.poses) {
    updatePlacements(c.model, d, p.q);
    poses.push_back(d.oMi[static_cast<std::size_t>(platform)]);
  }
  double closest = 1e300, home = 1e300;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    home = std::min(home, (poses[i].translation() - Eigen::Vector3d(0, 0, 0.9)).norm() +
                              (poses[i].linear() - Eigen::Matrix3d::Identity()).norm());
    for (std::size_t k = 0; k < i; ++k)
      closest = std::min(closest, (poses[i].translation() - poses[k].translation()).norm() +
                                      (poses[i].linear() - poses[k].linear()).norm());
  }
  CHECK(home < 1e-9);
  CHECK(closest > 1e-3);
  std::printf("6-SPS Stewart platform: %zu branches, platform poses at least %.3g apart\n", a.poses.size(), closest);
}

TEST_CASE("an idle rod whose mass is off its line, or that carries a load with a moment about it, gets a warning")
{
  // Two balls carry no moment about the rod's line: the hold supplies it (README "Idle freedoms").
  const std::string heavy = std::string(MIXEDLOOP_SOURCE_DIR) + "/tests/data/idle/rssr_heavy_coupler.json";
  for (const char* cmd : {"check", "run"}) {
    INFO(cmd);
    const auto r = mlrobot({cmd, heavy}, std::string("heavy_") + cmd);
    CHECK(r.exit_code == 0);
    CHECK(has(r.err, "mlrobot: warning: " + heavy + ": 'coupler' spins idly about the line through spherical joints "
                                                    "'j2' and 'j3', which carry no moment about it, but the centre of "
                                                    "mass of 'coupler' is "));
    CHECK(has(r.err, "'coupler' has a moment of inertia "));
    CHECK(has(r.err, "load 1 has a moment "));
  }
  // The thin legs of the 6-SPS platform need none: no warning.
  const auto ok = mlrobot({"check", std::string(MIXEDLOOP_SOURCE_DIR) + "/data/examples/stewart_sps.json"}, "stewart_quiet");
  CHECK(ok.exit_code == 0);
  CHECK(!has(ok.err, "warning"));
}
