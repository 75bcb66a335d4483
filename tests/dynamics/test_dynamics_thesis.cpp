// Fit-consistency regression on the thesis example (Appendix B): the forces and torques that the
// 1985 program printed for the open-chain joints 6, 7, 8, reproduced to their 3 printed
// significant digits on every printed step. Reference values come only from
// tests/data/kulkarni1985/joint_forces.csv and joint_torques.csv (copies of reference/appendix_b).
//
// What this does and does not show: the inertial data of links 6, 7, 8 (mass 10, centre of mass
// (-2, 0, 0), Izz 1, 1, 0) and the sign convention of the print's Izz * alpha terms (the factors
// c_L below) were both identified from these same printed numbers (config.json: "identified from
// the printed forces and torques"). Reproducing the print therefore confirms that the library,
// with the fitted data and convention, still gives what the fit was made to give: a regression
// test of that fit's consistency, not an independent validation of the dynamics (for that see
// test_dynamics_kdl, test_dynamics_planar, test_dynamics_reactions and the virtual-work check in
// test_dynamics_statics). Only the kinematic data and the program's loop state are independent of
// the fit, and the inertial data of the loop's links (1, 2, 3, 4, 5, 10) are presumed and do not
// reach joints 6, 7, 8.
//
// The robot: reference/appendix_b, both from data/kulkarni1985/config.json (which must give the
// inertial data and gravity below) and as built here (thesis_robot.hpp), with links 6, 7, 8 of
// mass 10, centre of mass (-2, 0, 0) in their distal frames, Izz 1, 1, 0, and gravity
// (0, +32.2, 0) with inch lengths (appendix_b/README.md, "Dynamics"; params.json
// "dynamics_conventions").
//
// The 1985 program's conventions (fitted to the print, see above), converted here from the
// library's reaction R_j (the wrench of link j-1 on link j, moment about joint j's origin o_j,
// base frame):
// - printed force at joint j = the force that the outer links exert on link j-1, resolved in link
//   j-1's frame (the DH frame at joint j): R_{j-1}^T * (-f_j);
// - printed torque at joint j = the moment about o_j of the outer links on link j-1, except that
//   the program's Izz * alpha terms enter with the sign opposite to D'Alembert's principle, and
//   that link 8's alpha term is 0 in the print. The physical moment -m_j,z contains
//   -sum(Izz_L alpha_L) over the outboard links L; the print has +Izz_L alpha_L for L = 6, 7 and
//   nothing for link 8. So printed T_j = -m_j,z + sum over outboard L of c_L Izz_L alpha_L, with
//   c_L = 2, and c_8 = 1 (which only matters if link 8 is given an Izz: the brief's is 0).
// Checked on joint 8, step 1: printed (6020, -4560), -3570; the library gives (6018.25, -4557.12),
// -3565.96.
//
// One comparison is asserted (see compareWithPrint): the library's dynamics on the 1985 program's
// own loop state (its closed-loop table) must give every printed value to half a unit of its
// third digit, within what the reconstruction leaves open (g = 32.2 +- 0.02, propagated value by
// value). The library's whole analysis (its own loop solution) is only measured against the
// print and reported: the 1985 program's single-precision loop accelerations (about 1e-4
// relative) separate the two, and a bound of half a unit plus that measured separation would
// follow from the first check by the triangle inequality, so it would assert nothing more.
// Measured (WARN lines): worst |difference| / (half a unit) 1.004 on the program's loop state,
// 1.76 with the library's own loop solution: without the allowances, 2 and 4 of the 39 values
// respectively land just outside half a unit.

#include "test_paths.hpp"
#include "catch.hpp"
#include "support/dynamics_reference.hpp"

#include <mixedloop/io.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

using namespace mixedloop;
using namespace mixedloop::test::dyn;

namespace {

struct PrintedRow {
  int step = 0;
  std::string joint;
  Vector3 value;
};

/// Fields of one CSV line (RFC 4180 quotes).
std::vector<std::string> csvFields(const std::string& line)
{
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        out.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        out.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

/// step,joint,x,y,z,note tables.
std::vector<PrintedRow> readPrinted(const std::string& file, const std::vector<std::string>& header)
{
  const std::string path = std::string(MIXEDLOOP_TEST_DATA_DIR) + "/kulkarni1985/" + file;
  std::ifstream in(path);
  INFO(path);
  REQUIRE(in.good());
  std::string line;
  REQUIRE(std::getline(in, line));
  REQUIRE(csvFields(line) == header);
  std::vector<PrintedRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = csvFields(line);
    REQUIRE(f.size() == header.size());
    rows.push_back({std::stoi(f[0]), f[1], Vector3(std::stod(f[2]), std::stod(f[3]), std::stod(f[4]))});
  }
  return rows;
}

/// Half a unit of the third significant digit of a printed value.
double printTolerance(double printed)
{
  if (printed == 0) return 0;
  return 0.5 * std::pow(10.0, std::floor(std::log10(std::abs(printed))) - 2);
}

struct Converted {
  Vector3 force;  // in link j-1's frame
  double torque;
};

/// The library's result at joint j in the 1985 program's conventions (see the file's comment).
Converted toProgram(const Model& m, const Data& data, int joint)
{
  const auto& jt = m.joints[static_cast<std::size_t>(joint)];
  const Vector6& R = data.reaction[static_cast<std::size_t>(joint)];
  const Matrix3 parent = data.oMi[static_cast<std::size_t>(jt.parent)].linear();
  Converted c;
  c.force = parent.transpose() * Vector3(-R.head<3>());
  c.torque = -R[5];
  for (int l : subtree(m, jt.child)) {
    const auto& link = m.links[static_cast<std::size_t>(l)];
    const double factor = link.name == "8" ? 1.0 : 2.0;
    c.torque += factor * link.inertia.inertia(2, 2) * data.a[static_cast<std::size_t>(l)][5];
  }
  return c;
}

struct LoopRow {
  double q_deg, qd, qdd;
};

/// The 1985 program's closed-loop table (7 printed digits): joints 3, 4, 10 per step.
std::map<std::pair<int, std::string>, LoopRow> readLoopTable()
{
  const std::string path = std::string(MIXEDLOOP_TEST_DATA_DIR) + "/kulkarni1985/closed_loop_joints.csv";
  std::ifstream in(path);
  INFO(path);
  REQUIRE(in.good());
  std::string line;
  REQUIRE(std::getline(in, line));
  REQUIRE(csvFields(line) == std::vector<std::string>{"step", "joint", "q_deg", "qd", "qdd", "iterations", "note"});
  std::map<std::pair<int, std::string>, LoopRow> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = csvFields(line);
    REQUIRE(f.size() == 7);
    rows[{std::stoi(f[0]), f[1]}] = {std::stod(f[2]), std::stod(f[3]), std::stod(f[4])};
  }
  return rows;
}

struct Outcome {
  int compared = 0;
  double worst_print_state = 0;  // largest |difference| / print tolerance, on the program's loop state
  double worst_exact = 0;        // the same with the library's own loop solution
  int outside_print_state = 0;   // values beyond half a unit, before the allowances
  int outside_exact = 0;
};

/// Two comparisons per printed value:
/// - "print state" (checked): the library's dynamics on the 1985 program's own loop state (q, qd,
///   qdd of joints 3, 4, 10 from its closed-loop table; driven joints as prescribed) must
///   reproduce the print to half a unit of its third significant digit, plus the value's
///   uncertainty from g +- 0.02;
/// - "exact" (measured only, Outcome::worst_exact and outside_exact): the library's whole analysis
///   (its own loop solution). The 1985 program's loop accelerations differ from the exact ones by
///   up to about 1e-4 relative (single precision: see the closed-loop table, and
///   appendix_b/README.md: "4-5 digits in qdd"), which moves the printed forces and torques by up
///   to about a third of a unit of their third digit. A check |exact - print| <= tol + u +
///   |exact - print state| cannot fail once the first one passes (triangle inequality), so there
///   is none.
Outcome compareWithPrint(const Model& m, const Actuation& task, const std::vector<DrivenMotion>& motion,
                         const VectorX& q_start, int steps)
{
  const auto forces = readPrinted("joint_forces.csv", {"step", "joint", "fx", "fy", "fz", "note"});
  const auto torques = readPrinted("joint_torques.csv", {"step", "joint", "tx", "ty", "tz", "note"});
  const auto loop = readLoopTable();
  // The reconstruction's gravity is 32.2 +- 0.02 (appendix_b/params.json, "gravity"): the same
  // robot with g = 32.22 gives the uncertainty that this leaves in each printed value.
  // (A copy keeps the Model's identity, so the same task serves it.)
  Model m_g = m;
  m_g.gravity *= (32.2 + 0.02) / 32.2;
  Data data(m, task), data_p(m, task), data_g(m_g, task);
  VectorX q = q_start, qd = VectorX::Zero(m.nv()), qdd = qd;
  std::map<std::pair<int, std::string>, Converted> exact, printed_state, printed_state_g;
  for (int step = 1; step <= steps; ++step) {
    setDrivenState(motion, step, q, qd, qdd);
    REQUIRE(analyzeKinematics(m, task, data, q, qd, qdd));
    computeDynamics(m, task, data);
    const DynamicsReport rep = checkDynamics(m, task, data, qd);
    CHECK(rep.wrench_imbalance < 1e-9);
    CHECK(rep.power_residual < 1e-9);
    VectorX qp = q, qdp = qd, qddp = qdd;
    for (const char* j : {"3", "4", "10"}) {
      const int v = m.joints[static_cast<std::size_t>(m.findJoint(j))].var_theta;
      REQUIRE(loop.count({step, j}));
      const LoopRow& row = loop.at({step, j});
      INFO("step " << step << ", loop joint " << j);
      REQUIRE(std::abs(row.q_deg * kDeg - q[v]) < 1e-4);  // the same branch and solution
      REQUIRE(std::abs(row.qdd - qdd[v]) < 1e-3 * std::abs(qdd[v]));
      qp[v] = row.q_deg * kDeg;
      qdp[v] = row.qd;
      qddp[v] = row.qdd;
    }
    // The program's loop state closes the loop to its 7 printed digits, not to the solver's
    // tolerance: the dynamics is evaluated on it on purpose, so these Data are marked closed by
    // hand (updatePlacements alone leaves a model with loops unclosed).
    updatePlacements(m, data_p, qp);
    updateVelocities(m, data_p, qdp);
    updateAccelerations(m, data_p, qdp, qddp);
    data_p.closed = true;
    computeDynamics(m, task, data_p);
    updatePlacements(m_g, data_g, qp);
    updateVelocities(m_g, data_g, qdp);
    updateAccelerations(m_g, data_g, qdp, qddp);
    data_g.closed = true;
    computeDynamics(m_g, task, data_g);
    for (const char* j : {"6", "7", "8"}) {
      exact[{step, j}] = toProgram(m, data, m.findJoint(j));
      printed_state[{step, j}] = toProgram(m, data_p, m.findJoint(j));
      printed_state_g[{step, j}] = toProgram(m_g, data_g, m.findJoint(j));
    }
  }
  Outcome out;
  auto compare = [&](const char* what, const PrintedRow& row, int k, double ex, double ps, double pg) {
    const double p = row.value[k];
    const double u = std::abs(pg - ps);
    INFO(what << " at joint " << row.joint << ", step " << row.step << ", component " << k << ": printed " << p
              << ", ours " << ex << ", ours on the program's loop state " << ps << " (+- " << u
              << " for g +- 0.02)");
    const double tol = printTolerance(p);
    if (tol == 0) {  // the z components of this planar robot
      CHECK(std::abs(ex) < 1e-9);
      CHECK(std::abs(ps) < 1e-9);
      return;
    }
    CHECK(std::abs(ps - p) <= tol + u);
    out.worst_print_state = std::max(out.worst_print_state, std::abs(ps - p) / tol);
    if (std::abs(ps - p) > tol) ++out.outside_print_state;
    if (std::abs(ex - p) > tol) ++out.outside_exact;
    out.worst_exact = std::max(out.worst_exact, std::abs(ex - p) / tol);
    ++out.compared;
  };
  for (const auto& row : forces) {
    if (row.joint != "6" && row.joint != "7" && row.joint != "8") continue;
    REQUIRE(exact.count({row.step, row.joint}));
    for (int k = 0; k < 3; ++k)
      compare("force", row, k, exact[{row.step, row.joint}].force[k], printed_state[{row.step, row.joint}].force[k],
              printed_state_g[{row.step, row.joint}].force[k]);
  }
  for (const auto& row : torques) {
    if (row.joint != "6" && row.joint != "7" && row.joint != "8") continue;
    REQUIRE(exact.count({row.step, row.joint}));
    compare("torque", row, 2, exact[{row.step, row.joint}].torque, printed_state[{row.step, row.joint}].torque,
            printed_state_g[{row.step, row.joint}].torque);
  }
  return out;
}

}  // namespace

TEST_CASE("Fit-consistency regression: the thesis robot built in the test reproduces the 1985 print of joints 6, 7, 8 that its inertial data were fitted to")
{
  Robot r = thesisRobot();
  r.build();
  const Run run = thesisRun(r);
  const Outcome o = compareWithPrint(r.model, r.task, run.driven, run.q_start, run.steps);
  // 4 force steps x 3 joints x 2 in-plane components, 5 torque steps x 3 joints.
  CHECK(o.compared == 4 * 3 * 2 + 5 * 3);
  WARN("thesis (built here): " << o.compared << " printed values; worst |difference| / (half a unit of the 3rd digit): "
                               << o.worst_print_state << " on the program's loop state, " << o.worst_exact
                               << " with the library's own (measured only); beyond half a unit: "
                               << o.outside_print_state << " and " << o.outside_exact);
}

TEST_CASE("Fit-consistency regression: the thesis robot of data/kulkarni1985/config.json reproduces the 1985 print of joints 6, 7, 8 that its inertial data were fitted to")
{
  const std::string path = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json";
  INFO(path);
  REQUIRE(std::filesystem::exists(path));
  RunConfig cfg;
  REQUIRE_NOTHROW(cfg = loadRunConfig(path));
  const Model& m = cfg.model;
  // The configuration gives the inertial data of links 6, 7, 8 and gravity (the values fitted to
  // the print, appendix_b/README.md): they must be these.
  for (const char* name : {"6", "7", "8"}) {
    const int l = m.findLink(name);
    REQUIRE(l > 0);
    const Inertia& li = m.links[static_cast<std::size_t>(l)].inertia;
    INFO("link " << name);
    REQUIRE(li.mass == 10);
    REQUIRE(li.com == Vector3(-2, 0, 0));
    REQUIRE(li.inertia(2, 2) == (std::string(name) == "8" ? 0.0 : 1.0));
  }
  REQUIRE((m.gravity - Vector3(0, 32.2, 0)).norm() < 1e-12);
  const Outcome o = compareWithPrint(m, cfg.actuation, cfg.motion, cfg.q_start, cfg.steps);
  CHECK(o.compared == 4 * 3 * 2 + 5 * 3);
  WARN("thesis (config.json): " << o.compared << " printed values; worst |difference| / (half a unit of the 3rd digit): "
                                << o.worst_print_state << " on the program's loop state, " << o.worst_exact
                                << " with the library's own (measured only); beyond half a unit: "
                                << o.outside_print_state << " and " << o.outside_exact);
}
