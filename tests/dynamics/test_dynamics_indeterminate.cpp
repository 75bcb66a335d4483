// The statically indeterminate components of a planar loop's reactions (an out-of-plane load on a
// planar four-bar: the force along the normal and the moments about in-plane axes), and the rule
// that chooses them: the least squares over the reactions of every joint of the loop, moments about
// each joint's origin divided by the loop size L (dynamics.hpp).
//
// 1. Order independence (validation of the property the rule is for): tests/data/statics holds one
//    four-bar twice, its joints in two orders, so that j3 closes the loop in one file and j4 in
//    the other. Every joint's reaction and effort must agree (1e-10 of the largest reaction); the
//    out-of-plane components are checked to be present, so that a rule tied to the cut joint (the
//    minimum norm of its wrench, which sets them to zero at the cut) fails here.
// 2. Optimality (validation by a system derived by hand): a self-stress Z (a wrench with no
//    component along the normal's moment, i.e. (fz, mx, my) in the loop's plane frame) added
//    around the loop, +Z at the joints the loop passes from parent to child and -Z at j4 (passed
//    from child to parent), keeps every link in balance and every joint's effort unchanged: it is
//    exactly what the statics cannot decide. The reactions' sum of squares must be stationary in Z
//    (its central differences, exact for a quadratic, are zero to rounding: 1e-12 of a reaction). The signs and the
//    self-stress are written here from the mechanism's drawing, not from the library's tables.
// 3. What the reactions table names as a convention (validation by the same hand-written system):
//    the `indeterminate` column at each joint must list exactly the components that the
//    hand-written self-stresses change there (fz, mx, my at every joint of the four-bar, in the
//    base frame and in the link frames, whose z is the plane's normal); on the thesis robot only
//    its five-bar's joints, not the open chain's; on a determinate spatial loop nothing.

#include "catch.hpp"
#include "support/test_paths.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/mixedloop.hpp>
#include <mixedloop/table_values.hpp>

#include <map>
#include <string>

using namespace mixedloop;

namespace {

struct StepReactions {
  std::map<std::string, Vector6> reaction;  ///< by joint name: moment about its origin, base frame
  std::map<std::string, Vector3> origin;
  std::map<std::string, double> effort;
  double loop_size = 0;
};

/// Runs every step of a configuration through the library and keeps each step's reactions.
std::vector<StepReactions> runSteps(const std::string& file)
{
  const RunConfig c = loadRunConfig(std::string(MIXEDLOOP_TEST_DATA_DIR) + "/statics/" + file);
  const Model& m = c.model;
  Data data(m, c.actuation);
  VectorX q = c.q_start, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
  std::vector<StepReactions> out;
  for (int step = 1; step <= c.steps; ++step) {
    for (const auto& d : c.motion) {
      q[d.variable] = d.position + (step - 1) * d.increment;
      qd[d.variable] = d.velocity;
      qdd[d.variable] = d.acceleration;
    }
    INFO(file << " step " << step);
    REQUIRE(analyzeKinematics(m, c.actuation, data, q, qd, qdd));
    computeDynamics(m, c.actuation, data, c.loads);
    StepReactions s;
    for (int j = 0; j < m.njoints(); ++j) {
      const auto& jt = m.joints[static_cast<std::size_t>(j)];
      s.reaction[jt.name] = data.reaction[static_cast<std::size_t>(j)];
      s.origin[jt.name] = data.oMi[static_cast<std::size_t>(jt.parent)] * jt.pre.translation();
      s.effort[jt.name] = data.effort[jt.var_theta];
    }
    s.loop_size = data.groups[0].scale;
    out.push_back(s);
  }
  return out;
}

double largestReaction(const StepReactions& s)
{
  double big = 0;
  for (const auto& [name, r] : s.reaction) big = std::max(big, r.norm());
  return big;
}

/// The reactions' sum of squares, (force, moment about the joint origin / L), with the
/// self-stress z = (fz, mx, my) about the base origin added around the loop.
double sumOfSquares(const StepReactions& s, const Vector3& z)
{
  static const std::map<std::string, double> sign = {{"j1", 1}, {"j2", 1}, {"j3", 1}, {"j4", -1}};
  const Vector3 f(0, 0, z[0]), m0(z[1], z[2], 0);
  double sum = 0;
  for (const auto& [name, r] : s.reaction) {
    const Vector3& p = s.origin.at(name);
    const double sg = sign.at(name);
    const Vector3 force = r.head<3>() + sg * f;
    const Vector3 moment = r.tail<3>() + sg * (m0 - p.cross(f));
    sum += force.squaredNorm() + (moment / s.loop_size).squaredNorm();
  }
  return sum;
}

}  // namespace

TEST_CASE("A planar four-bar under out-of-plane loads: the same reactions at every joint whichever joint closes the loop")
{
  const auto a = runSteps("four_bar_cut_j3.json");
  const auto b = runSteps("four_bar_cut_j4.json");
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO("step " << k + 1);
    const double big = largestReaction(a[k]);
    REQUIRE(big > 1);
    CHECK(std::abs(a[k].loop_size - b[k].loop_size) < 1e-12 * a[k].loop_size);
    for (const auto& [name, ra] : a[k].reaction) {
      INFO("joint " << name << "\n cut at j3: " << ra.transpose() << "\n cut at j4: " << b[k].reaction.at(name).transpose());
      CHECK((ra - b[k].reaction.at(name)).norm() < 1e-10 * big);
      CHECK(std::abs(a[k].effort.at(name) - b[k].effort.at(name)) < 1e-10 * big);
      // The out-of-plane components are really there (fz, mx, my of the plane z = 0): the two
      // files would disagree under a rule tied to the cut joint.
      CHECK(std::abs(ra[2]) + std::abs(ra[3]) + std::abs(ra[4]) > 1e-2 * big);
    }
  }
}

TEST_CASE("A planar four-bar under out-of-plane loads: the reactions' sum of squares is stationary under the self-stresses the statics cannot decide")
{
  for (const char* file : {"four_bar_cut_j3.json", "four_bar_cut_j4.json"}) {
    for (const auto& s : runSteps(file)) {
      const double big = largestReaction(s);
      // Central differences of a quadratic are exact for any h; a large one keeps the rounding
      // of the sums (about 1e-15 of big^2) small against the slope.
      const double h = big;
      for (int k = 0; k < 3; ++k) {
        Vector3 dz = Vector3::Zero();
        dz[k] = h;
        const double slope = (sumOfSquares(s, dz) - sumOfSquares(s, -dz)) / (2 * h);
        // A slope of one reaction's size would be a gross miss; rounding leaves about 1e-15 of it.
        INFO(file << ", self-stress component " << k << ": slope " << slope << ", reaction size " << big);
        CHECK(std::abs(slope) < 1e-12 * big);
      }
    }
  }
}

namespace {

/// The `indeterminate` texts of the reactions table of every step of a configuration, by joint
/// name, in the table's frame `frame`.
std::vector<std::map<std::string, std::string>> conventionColumn(const std::string& path, OutputFrame frame)
{
  const RunConfig c = loadRunConfig(path);
  const Model& m = c.model;
  Data data(m, c.actuation);
  const TableValues tv(m, c.points, c.units, frame);
  const TableLayout& layout = tv.layout(Table::Reactions);
  const int column = layout.columns() - 1;
  REQUIRE(layout.number_columns[static_cast<std::size_t>(column)] == "indeterminate");
  StepValues values = tv.makeStepValues();
  VectorX q = c.q_start, qd = VectorX::Zero(m.nv()), qdd = VectorX::Zero(m.nv());
  std::vector<std::map<std::string, std::string>> out;
  for (int step = 1; step <= std::min(c.steps, 12); ++step) {
    setDrivenState(c.motion, step, q, qd, qdd);
    INFO(path << " step " << step);
    REQUIRE(analyzeKinematics(m, c.actuation, data, q, qd, qdd));
    computeDynamics(m, c.actuation, data, c.loads);
    computeReactionFreedoms(m, c.actuation, data);
    tv.fillStep(data, q, qd, qdd, DynamicsReport{}, values);
    std::map<std::string, std::string> texts;
    for (int j = 0; j < m.njoints(); ++j) {
      const double code = values.of(Table::Reactions)[j * layout.columns() + column];
      REQUIRE(code >= 0);
      REQUIRE(code < 64);
      texts[m.joints[static_cast<std::size_t>(j)].name] = layout.codes[static_cast<std::size_t>(column)][static_cast<std::size_t>(code)];
    }
    out.push_back(texts);
  }
  return out;
}

/// The components (fx fy fz mx my mz) that the hand-written self-stresses (fz, mx, my about the
/// base origin, +-) change at a joint whose origin is p, as the table would name them.
std::string changedByHand(const Vector3& p)
{
  static const char* names[6] = {"fx", "fy", "fz", "mx", "my", "mz"};
  Vector6 changed = Vector6::Zero();
  for (int k = 0; k < 3; ++k) {
    Vector3 z = Vector3::Zero();
    z[k] = 1;
    const Vector3 f(0, 0, z[0]), m0(z[1], z[2], 0);
    changed.head<3>() += f.cwiseAbs();
    changed.tail<3>() += (m0 - p.cross(f)).cwiseAbs();
  }
  std::string text;
  for (int c = 0; c < 6; ++c)
    if (changed[c] > 1e-12) text += (text.empty() ? "" : " ") + std::string(names[c]);
  return text;
}

}  // namespace

TEST_CASE("The reactions table names the components that are a convention: those the self-stresses change")
{
  for (const char* file : {"four_bar_cut_j3.json", "four_bar_cut_j4.json"}) {
    const std::string path = std::string(MIXEDLOOP_TEST_DATA_DIR) + "/statics/" + file;
    const auto steps = runSteps(file);
    for (const OutputFrame frame : {OutputFrame::Base, OutputFrame::Link}) {
      const auto table = conventionColumn(path, frame);
      REQUIRE(table.size() == steps.size());
      for (std::size_t k = 0; k < table.size(); ++k)
        for (const auto& [name, text] : table[k]) {
          INFO(file << " step " << k + 1 << " joint " << name << (frame == OutputFrame::Link ? " (link frame)" : ""));
          CHECK(text == changedByHand(steps[k].origin.at(name)));
          CHECK(text == "fz mx my");
        }
    }
  }
  // The thesis robot: its five-bar (2, 3, 4, 10, 11) under the planar loads has the same three;
  // joint 1 under it and the open chain (6, 7, 8) are determined.
  for (const auto& texts : conventionColumn(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/kulkarni1985/config.json", OutputFrame::Base))
    for (const auto& [name, text] : texts) {
      INFO("thesis robot, joint " << name);
      const bool in_loop = name == "2" || name == "3" || name == "4" || name == "10" || name == "11";
      CHECK(text == (in_loop ? "fz mx my" : ""));
    }
  // A spatial loop (seven joints, six unknowns) is determinate: nothing is a convention.
  for (const auto& texts : conventionColumn(std::string(MIXEDLOOP_SOURCE_DIR) + "/data/urdf/spatial_loop.json", OutputFrame::Base))
    for (const auto& [name, text] : texts) {
      INFO("spatial loop, joint " << name);
      CHECK(text.empty());
    }
}

TEST_CASE("The indeterminate column is empty, not an error, when computeReactionFreedoms did not run")
{
  const RunConfig c = loadRunConfig(std::string(MIXEDLOOP_TEST_DATA_DIR) + "/statics/four_bar_cut_j3.json");
  Data data(c.model, c.actuation);
  const TableValues tv(c.model, c.points, c.units, OutputFrame::Base);
  StepValues values = tv.makeStepValues();
  VectorX q = c.q_start, qd = VectorX::Zero(c.model.nv()), qdd = VectorX::Zero(c.model.nv());
  setDrivenState(c.motion, 1, q, qd, qdd);
  REQUIRE(analyzeKinematics(c.model, c.actuation, data, q, qd, qdd));
  computeDynamics(c.model, c.actuation, data, c.loads);
  computeReactionFreedoms(c.model, c.actuation, data);
  computeDynamics(c.model, c.actuation, data, c.loads);  // a new step's dynamics: no longer current
  tv.fillStep(data, q, qd, qdd, DynamicsReport{}, values);
  const int columns = tv.layout(Table::Reactions).columns();
  for (int j = 0; j < c.model.njoints(); ++j) CHECK(std::isnan(values.of(Table::Reactions)[j * columns + columns - 1]));
  CHECK(tv.firstNonFinite(values).empty());
}
