// The URDF loader (src/urdf_loader.cpp, DESIGN.md section 4 "URDF"), tested directly:
// - the four-bar and the thesis robot of data/urdf/ give, step by step, the same joint values,
//   link and point kinematics as the same mechanisms built by hand in Denavit-Hartenberg form;
// - what it reads: inertials (a rotated inertial origin turns the tensor into the link frame),
//   joint types, origin and axis placements, default axis, <loop> and <loop_joint> (the two forms
//   agree), the order of the joints (tree first, parents before children, then the loops, which
//   become the cut joints);
// - every defect of the issue gets an InputError naming the file and the element, urdfdom's own
//   complaints included, and nothing reaches the terminal through console_bridge;
// - an element that looks like a loop closure or a coupling and is not read is refused with its
//   line, while the plain extensions (<gazebo>, <transmission>, <ros2_control>) are not; what
//   the analysis does not use (visuals, collisions, materials, limit effort and velocity) is
//   skipped or defaulted with one warning per defect, and changes nothing in the model.

#include "test_paths.hpp"
#include "catch.hpp"

#include <mixedloop/io.hpp>
#include <mixedloop/mixedloop.hpp>

#include <mixedloop/warnings.hpp>

#include <console_bridge/console.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

using namespace mixedloop;
namespace fs = std::filesystem;

namespace {

const std::string kData = std::string(MIXEDLOOP_SOURCE_DIR) + "/data/urdf";
constexpr double kDeg = 3.14159265358979323846 / 180.0;

/// Writes a URDF text into the build tree and returns its path.
std::string writeUrdf(const std::string& name, const std::string& text)
{
  const fs::path dir = fs::path(MIXEDLOOP_BINARY_DIR) / "urdf_loader_files";
  fs::create_directories(dir);
  const fs::path p = dir / (name + ".urdf");
  std::ofstream(p) << text;
  return p.string();
}

/// The message of the InputError that loading `text` throws ("" if it does not throw).
std::string loadError(const std::string& name, const std::string& text, std::string* path = nullptr)
{
  const std::string p = writeUrdf(name, text);
  if (path) *path = p;
  try {
    (void)loadUrdfBuilder(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

/// Two links joined by one joint, the joint element given.
std::string twoLinks(const std::string& joint, const std::string& link_b = "<link name=\"b\"/>")
{
  return "<robot name=\"r\"><link name=\"a\"/>" + link_b + joint + "</robot>";
}

struct Drive {
  std::string joint;
  double position, increment, velocity, acceleration;  // radians
};

/// Everything the step tables would hold, keyed by name, for comparison between two models of
/// the same mechanism.
struct StepState {
  std::map<std::string, Vector3> joints;  ///< (q, qd, qdd) of each joint variable
  std::map<std::string, Vector6> links;   ///< (w, alpha), base frame
  std::map<std::string, std::vector<Vector3>> points;  ///< x, v, a in the base frame
  int iterations = 0;
};

/// A point of interest on the named link.
Point pointOn(const Model& m, const std::string& name, const std::string& link, const Vector3& position)
{
  const int l = m.findLink(link);
  REQUIRE(l >= 0);
  return Point{name, l, position};
}

/// Runs `steps` steps of the task that drives the joints of `drives`.
std::vector<StepState> runSteps(const Model& m, const std::vector<Point>& points,
                                const std::vector<Drive>& drives,
                                const std::map<std::string, double>& estimates, int steps)
{
  std::vector<std::string> driven;
  for (const auto& d : drives) driven.push_back(d.joint);
  const Actuation task = makeActuation(m, driven);
  std::vector<DrivenMotion> motion;
  for (const auto& d : drives) {
    const int v = m.joints[static_cast<std::size_t>(m.findJoint(d.joint))].var_theta;
    REQUIRE(v >= 0);
    motion.push_back({v, d.position, d.increment, d.velocity, d.acceleration});
  }
  Data data(m, task);
  VectorX q = VectorX::Zero(m.nv()), qd = q, qdd = q;
  for (const auto& [name, value] : estimates) {
    const int j = m.findJoint(name);
    REQUIRE(j >= 0);
    const auto& jt = m.joints[static_cast<std::size_t>(j)];
    q[jt.var_theta >= 0 ? jt.var_theta : jt.var_s] = value;
  }
  std::vector<StepState> out;
  for (int k = 1; k <= steps; ++k) {
    setDrivenState(motion, k, q, qd, qdd);
    const LoopClosureResult res = analyzeKinematics(m, task, data, q, qd, qdd);
    INFO("step " << k << ": " << toString(res.status));
    REQUIRE(res.status == SolveStatus::Ok);
    StepState s;
    for (int v = 0; v < m.nv(); ++v) {
      const auto& var = m.variables[static_cast<std::size_t>(v)];
      s.joints[m.joints[static_cast<std::size_t>(var.joint)].name + "." + toString(var.kind)] =
          Vector3(q[v], qd[v], qdd[v]);
    }
    for (int l = 1; l < m.nlinks(); ++l) {
      Vector6 x;
      x << angularVelocity(data, l), angularAcceleration(data, l);
      s.links[m.links[static_cast<std::size_t>(l)].name] = x;
    }
    for (const auto& p : points) {
      const PointState ps = pointState(m, data, p);
      s.points[p.name] = {ps.position, ps.velocity, ps.acceleration};
    }
    for (const auto& lr : data.loops) s.iterations += lr.iterations;
    out.push_back(s);
  }
  return out;
}

/// Both runs hold the same entities with the same values. The tolerance is relative to the
/// largest magnitude of the compared quantity over the run: 1e-9, well above the differences
/// that the two chains of frame products and the Newton tolerance (1e-12 on the scaled loop
/// residual) leave, far below anything a user would read.
void compareRuns(const std::vector<StepState>& a, const std::vector<StepState>& b)
{
  REQUIRE(a.size() == b.size());
  double sj = 0, sl = 0, sp = 0;
  for (const auto& s : a) {
    for (const auto& [n, x] : s.joints) sj = std::max(sj, x.cwiseAbs().maxCoeff());
    for (const auto& [n, x] : s.links) sl = std::max(sl, x.cwiseAbs().maxCoeff());
    for (const auto& [n, x] : s.points)
      for (const auto& v : x) sp = std::max(sp, v.cwiseAbs().maxCoeff());
  }
  REQUIRE(sj > 0);
  REQUIRE(sl > 0);
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO("step " << k + 1);
    REQUIRE(a[k].joints.size() == b[k].joints.size());
    for (const auto& [n, x] : a[k].joints) {
      INFO("joint " << n << ": " << x.transpose() << " vs " << b[k].joints.at(n).transpose());
      CHECK((x - b[k].joints.at(n)).cwiseAbs().maxCoeff() <= 1e-9 * sj);
    }
    REQUIRE(a[k].links.size() == b[k].links.size());
    for (const auto& [n, x] : a[k].links) {
      INFO("link " << n << ": " << x.transpose() << " vs " << b[k].links.at(n).transpose());
      CHECK((x - b[k].links.at(n)).cwiseAbs().maxCoeff() <= 1e-9 * sl);
    }
    REQUIRE(a[k].points.size() == b[k].points.size());
    for (const auto& [n, x] : a[k].points)
      for (std::size_t i = 0; i < 3; ++i) {
        INFO("point " << n << " quantity " << i << ": " << x[i].transpose() << " vs "
                      << b[k].points.at(n)[i].transpose());
        CHECK((x[i] - b[k].points.at(n)[i]).cwiseAbs().maxCoeff() <= 1e-9 * sp);
      }
  }
}

void addDh(ModelBuilder& b, const std::string& name, const std::string& parent,
           const std::string& child, double a, double alpha = 0.0,
           JointType type = JointType::Revolute)
{
  const auto pl = dhPlacement(a, alpha, 0.0, 0.0);
  b.addJoint(name, type, parent, child, pl.first, pl.second);
}

Inertia inertia(double m, const Vector3& com, const Matrix3& i)
{
  Inertia in;
  in.mass = m;
  in.com = com;
  in.inertia = i;
  return in;
}

Matrix3 diag(double x, double y, double z) { return Vector3(x, y, z).asDiagonal(); }

/// parent_T_child of joint j at variable value q.
Transform jointTransform(const Model& m, const std::string& name, double q)
{
  const auto& j = m.joints[static_cast<std::size_t>(m.findJoint(name))];
  VectorX qs = VectorX::Zero(m.nv());
  if (j.var_theta >= 0) qs[j.var_theta] = q;
  if (j.var_s >= 0) qs[j.var_s] = q;
  return j.pre * jointMotion(j, qs) * j.post;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("four-bar URDF: same kinematics as the four-bar built by hand in DH form")
{
  ModelBuilder u = loadUrdfBuilder(kData + "/fourbar.urdf");
  CHECK(u.current().links.front().name == "base");
  CHECK(u.current().name == "fourbar");
  const Model mu = u.build();
  // URDF link frames at the joint: DH point x = p is at URDF x = p + a.
  const std::vector<Point> pu{pointOn(mu, "P", "coupler", {1.5, 0.8, 0}), pointOn(mu, "R", "rocker", {1.25, 0, 0})};
  REQUIRE(mu.loops.size() == 1);
  CHECK(mu.loops[0].name == "j4");
  CHECK(mu.joints[static_cast<std::size_t>(mu.findJoint("j4"))].cut);
  CHECK(mu.joints[static_cast<std::size_t>(mu.findJoint("j4"))].child == 0);

  ModelBuilder d;  // the same four-bar, thesis convention (frames at the distal end)
  d.addLink("crank");
  d.addLink("coupler");
  d.addLink("rocker");
  addDh(d, "j1", "ground", "crank", 1);
  addDh(d, "j2", "crank", "coupler", 3);
  addDh(d, "j3", "coupler", "rocker", 2.5);
  addDh(d, "j4", "rocker", "ground", 2);
  const Model md = d.build();
  const std::vector<Point> pd{pointOn(md, "P", "coupler", {-1.5, 0.8, 0}), pointOn(md, "R", "rocker", {-1.25, 0, 0})};

  const std::vector<Drive> drive{{"j1", 60 * kDeg, 5 * kDeg, 2, 0.5}};
  const std::map<std::string, double> est{{"j2", 85 * kDeg}, {"j3", 125 * kDeg}, {"j4", 90 * kDeg}};
  const auto ru = runSteps(mu, pu, drive, est, 12);
  const auto rd = runSteps(md, pd, drive, est, 12);
  compareRuns(ru, rd);
  // Not vacuous: the loop moves, and the coupler point travels.
  CHECK(std::abs(ru.back().joints.at("j2.theta")[0] - ru.front().joints.at("j2.theta")[0]) > 0.1);
  CHECK((ru.back().points.at("P")[0] - ru.front().points.at("P")[0]).norm() > 0.1);
}

TEST_CASE("thesis robot URDF: same kinematics as the thesis's DH model built by hand")
{
  const ModelBuilder u = loadUrdfBuilder(kData + "/kulkarni1985.urdf");
  const Model mu = u.build();
  const std::vector<Point> pu{pointOn(mu, "1", "8", {2.5, 0, 0}), pointOn(mu, "2", "7", {1, 0, 0}),
                              pointOn(mu, "3", "6", {1.95, 0, 0}), pointOn(mu, "4", "5", {1.75, 0, 0}),
                              pointOn(mu, "5", "2", {0.5, 0, 0})};
  REQUIRE(mu.loops.size() == 1);
  CHECK(mu.loops[0].name == "11");
  CHECK(mu.links[static_cast<std::size_t>(mu.loops[0].child_link)].name == "1");
  CHECK(mu.joints[static_cast<std::size_t>(mu.findJoint("5"))].type == JointType::Fixed);
  for (int l = 1; l < mu.nlinks(); ++l) {
    CHECK(mu.links[static_cast<std::size_t>(l)].inertia.mass == 10.0);
    CHECK(mu.links[static_cast<std::size_t>(l)].inertia.inertia(2, 2) == 1.0);
  }

  ModelBuilder d;
  for (const char* n : {"1", "2", "3", "4", "10", "5", "6", "7", "8"}) d.addLink(n);
  addDh(d, "1", "ground", "1", 3);
  addDh(d, "2", "1", "2", 2);
  addDh(d, "3", "2", "3", 4);
  addDh(d, "4", "3", "4", 4);
  addDh(d, "10", "4", "10", 4);
  addDh(d, "11", "10", "1", 2);
  addDh(d, "5", "4", "5", 2.75, 0, JointType::Fixed);
  addDh(d, "6", "5", "6", 3.45);
  addDh(d, "7", "6", "7", 2);
  addDh(d, "8", "7", "8", 2.5);
  const Model md = d.build();
  const std::vector<Point> pd{pointOn(md, "1", "8", {0, 0, 0}), pointOn(md, "2", "7", {-1, 0, 0}),
                              pointOn(md, "3", "6", {-1.5, 0, 0}), pointOn(md, "4", "5", {-1, 0, 0}),
                              pointOn(md, "5", "2", {-1.5, 0, 0})};

  const std::vector<Drive> drive{{"1", 160 * kDeg, 2 * kDeg, 10, 0},  {"2", 80 * kDeg, 1 * kDeg, 5, 0},
                                 {"11", 88 * kDeg, 1.1 * kDeg, 1, 0}, {"6", 40 * kDeg, 0.5 * kDeg, 6, 0},
                                 {"7", 64 * kDeg, 0.8 * kDeg, -4.5, 0}, {"8", 72 * kDeg, 0.9 * kDeg, 5, 0}};
  const std::map<std::string, double> est{{"3", 5 * kDeg}, {"4", 120 * kDeg}, {"10", 80 * kDeg}};
  const auto ru = runSteps(mu, pu, drive, est, 5);
  const auto rd = runSteps(md, pd, drive, est, 5);
  compareRuns(ru, rd);
  for (std::size_t k = 0; k < ru.size(); ++k) CHECK(ru[k].iterations == rd[k].iterations);
}

TEST_CASE("URDF inertials: mass, centre of mass, and a rotated inertial origin turned into the link frame")
{
  const double r = 0.3, p = -0.2, y = 0.5;
  Matrix3 i;
  i << 2.0, -0.1, 0.2,  //
      -0.1, 3.0, 0.05,  //
      0.2, 0.05, 4.0;
  const std::string text = twoLinks(
      "<joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/></joint>",
      "<link name=\"b\"><inertial><origin xyz=\"1 2 3\" rpy=\"0.3 -0.2 0.5\"/><mass value=\"2.5\"/>"
      "<inertia ixx=\"2\" ixy=\"-0.1\" ixz=\"0.2\" iyy=\"3\" iyz=\"0.05\" izz=\"4\"/></inertial></link>");
  const ModelBuilder b = loadUrdfBuilder(writeUrdf("inertial_rotated", text));
  const auto& link = b.current().links[static_cast<std::size_t>(b.current().findLink("b"))];
  CHECK(link.inertia.mass == 2.5);
  CHECK((link.inertia.com - Vector3(1, 2, 3)).norm() < 1e-15);
  const Matrix3 rot = spatial::rpy(r, p, y);
  const Matrix3 expected = rot * i * rot.transpose();
  CHECK((link.inertia.inertia - expected).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((link.inertia.inertia - i).cwiseAbs().maxCoeff() > 0.1);  // it did turn
  CHECK(std::abs(link.inertia.inertia.trace() - i.trace()) < 1e-13);

  // No inertial: a massless link.
  const ModelBuilder m = loadUrdfBuilder(writeUrdf(
      "massless", twoLinks("<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>")));
  CHECK(m.current().links[1].inertia.mass == 0.0);
  CHECK(m.current().links[1].inertia.inertia.isZero(0.0));
}

TEST_CASE("URDF joints: types, origin and axis placements, default and normalized axes")
{
  const std::string text = R"(<robot name="r">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/>
  <joint name="cont" type="continuous"><parent link="base"/><child link="l1"/>
    <origin xyz="0.1 0.2 0.3" rpy="0.4 0.5 0.6"/></joint>
  <joint name="rev" type="revolute"><parent link="l1"/><child link="l2"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 2"/><limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>
  <joint name="pri" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0 1 0" rpy="0 0 1.5707963267948966"/><axis xyz="0 -3 4"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="l3"/><child link="l4"/>
    <origin xyz="0 0 2" rpy="0.1 0 0"/></joint>
</robot>)";
  const ModelBuilder b = loadUrdfBuilder(writeUrdf("joint_types", text));
  const Model m = b.build();
  REQUIRE(m.njoints() == 4);
  CHECK(m.joints[0].type == JointType::Revolute);
  CHECK(m.joints[1].type == JointType::Revolute);
  CHECK(m.joints[2].type == JointType::Prismatic);
  CHECK(m.joints[3].type == JointType::Fixed);

  // parent_T_child = T(origin) * Motion(axis, q), the axis normalized, (1, 0, 0) when absent;
  // limits are read, not enforced (q = 2 is outside [-0.1, 0.1]).
  auto origin = [](const Vector3& xyz, const Vector3& rpy) { return xyzRpy<double>(xyz, rpy); };
  auto rot = [](const Vector3& axis, double q) {
    Transform t = Transform::Identity();
    t.linear() = Eigen::AngleAxisd(q, axis.normalized()).toRotationMatrix();
    return t;
  };
  auto slide = [](const Vector3& axis, double q) {
    Transform t = Transform::Identity();
    t.translation() = q * axis.normalized();
    return t;
  };
  const double q = 2.0;
  const Transform e_cont = origin({0.1, 0.2, 0.3}, {0.4, 0.5, 0.6}) * rot(Vector3::UnitX(), q);
  const Transform e_rev = origin({1, 0, 0}, {0, 0, 0}) * rot(Vector3(0, 0, 2), q);
  const Transform e_pri = origin({0, 1, 0}, {0, 0, 1.5707963267948966}) * slide(Vector3(0, -3, 4), q);
  const Transform e_fix = origin({0, 0, 2}, {0.1, 0, 0});
  CHECK((jointTransform(m, "cont", q).matrix() - e_cont.matrix()).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((jointTransform(m, "rev", q).matrix() - e_rev.matrix()).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((jointTransform(m, "pri", q).matrix() - e_pri.matrix()).cwiseAbs().maxCoeff() < 1e-14);
  CHECK((jointTransform(m, "fix", 0).matrix() - e_fix.matrix()).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("URDF+ loops: <loop> and <loop_joint> give the same cut joint, after the tree joints")
{
  // The tree joints are listed child-first and after the loop: the builder still gets the tree
  // joints parents first, then the loop-closing joint, which becomes the cut joint.
  const std::string tree = R"(
  <link name="ground"/><link name="crank"/><link name="coupler"/><link name="rocker"/>
  <joint name="j3" type="continuous"><parent link="coupler"/><child link="rocker"/><origin xyz="3 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="continuous"><parent link="crank"/><child link="coupler"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="j1" type="continuous"><parent link="ground"/><child link="crank"/><axis xyz="0 0 1"/></joint>)";
  const std::string loop = R"(<robot name="r">
  <loop name="j4" type="revolute">
    <predecessor link="rocker"><origin xyz="2.5 0 0" rpy="0 0 0.3"/></predecessor>
    <successor link="ground"><origin xyz="-2 0 0" rpy="0 0 0.1"/></successor>
    <axis xyz="0 0 1"/>
  </loop>)" + tree + "</robot>";
  const std::string loop_joint = "<robot name=\"r\">" + tree + R"(
  <loop_joint name="j4" type="continuous">
    <axis xyz="0 0 1"/>
    <link1 link="rocker" xyz="2.5 0 0" rpy="0 0 0.3"/>
    <link2 link="ground" xyz="-2 0 0" rpy="0 0 0.1"/>
  </loop_joint></robot>)";
  const ModelBuilder a = loadUrdfBuilder(writeUrdf("loop_form", loop));
  const ModelBuilder b = loadUrdfBuilder(writeUrdf("loop_joint_form", loop_joint));
  for (const ModelBuilder* x : {&a, &b}) {
    const Model& m = x->current();
    REQUIRE(m.njoints() == 4);
    CHECK(m.joints[0].name == "j1");
    CHECK(m.joints[1].name == "j2");
    CHECK(m.joints[2].name == "j3");
    CHECK(m.joints[3].name == "j4");
    CHECK(m.links[static_cast<std::size_t>(m.joints[3].parent)].name == "rocker");
    CHECK(m.joints[3].child == 0);
    const Model built = x->build();
    REQUIRE(built.loops.size() == 1);
    CHECK(built.joints[3].cut);
    // parent_T_child = origin * Motion(q) * child_origin^-1
    const double q = 0.7;
    const Transform expected = xyzRpy<double>({2.5, 0, 0}, {0, 0, 0.3}) * spatial::rotZ(q) *
                               xyzRpy<double>({-2, 0, 0}, {0, 0, 0.1}).inverse();
    CHECK((jointTransform(built, "j4", q).matrix() - expected.matrix()).cwiseAbs().maxCoeff() < 1e-14);
  }

  // Missing origins are the identity and a missing axis is (1, 0, 0); a fixed loop joint is
  // origin * child_origin^-1.
  const std::string defaults = "<robot name=\"r\">" + tree + R"(
  <loop name="j4" type="continuous"><predecessor link="rocker"/><successor link="ground"/></loop>
  <loop_joint name="j5" type="fixed"><link1 link="coupler" xyz="0 1 0"/><link2 link="crank" rpy="0 0 1"/></loop_joint>
  </robot>)";
  const ModelBuilder db = loadUrdfBuilder(writeUrdf("loop_defaults", defaults));
  const Model m = db.build();
  REQUIRE(m.njoints() == 5);
  CHECK(m.loops.size() == 2);
  const double q = 0.4;
  Transform ex = Transform::Identity();
  ex.linear() = Eigen::AngleAxisd(q, Vector3::UnitX()).toRotationMatrix();
  CHECK((jointTransform(m, "j4", q).matrix() - ex.matrix()).cwiseAbs().maxCoeff() < 1e-15);
  CHECK(m.joints[4].type == JointType::Fixed);
  const Transform ef = xyzRpy<double>({0, 1, 0}, {0, 0, 0}) * xyzRpy<double>({0, 0, 0}, {0, 0, 1}).inverse();
  CHECK((jointTransform(m, "j5", 0).matrix() - ef.matrix()).cwiseAbs().maxCoeff() < 1e-15);
}

TEST_CASE("bad URDF: InputError naming the file and the element")
{
  struct Case {
    const char* name;
    std::string text;
    std::vector<std::string> fragments;
  };
  const std::string j_ab =
      "<joint name=\"j1\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/></joint>";
  const std::vector<Case> cases = {
      {"not_well_formed", "<robot name=\"r\"><link name=\"a\">\n<link name=\"b\"/>\n</robot>\n",
       {"not well-formed XML (line "}},
      {"not_robot", "<model name=\"r\"><link name=\"a\"/></model>", {"expected a <robot> root element, found <model>"}},
      {"no_links", "<robot name=\"r\"></robot>", {"rejected by urdfdom", "No link elements found"}},
      {"missing_link", "<robot name=\"r\"><link name=\"a\"/>" + j_ab + "</robot>",
       {"rejected by urdfdom", "child link [b] of joint [j1] not found"}},
      {"two_parents",
       R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
          <joint name="ja" type="continuous"><parent link="a"/><child link="b"/></joint>
          <joint name="jb" type="continuous"><parent link="b"/><child link="c"/></joint>
          <joint name="jc" type="continuous"><parent link="a"/><child link="c"/></joint></robot>)",
       {"link 'c' is the child of joints 'jb' and 'jc': declare the loop-closing one as <loop>"}},
      {"no_root",
       R"(<robot name="r"><link name="a"/><link name="b"/>
          <joint name="ja" type="continuous"><parent link="a"/><child link="b"/></joint>
          <joint name="jb" type="continuous"><parent link="b"/><child link="a"/></joint></robot>)",
       {"no root link: every link is the child of a <joint>", "declare the loop-closing one as <loop>"}},
      {"two_roots", "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/></robot>",
       {"rejected by urdfdom", "Two root links found"}},
      {"revolute_without_limits", twoLinks("<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/></joint>"),
       {"rejected by urdfdom", "does not specify limits"}},
      {"floating", twoLinks("<joint name=\"j3\" type=\"floating\"><parent link=\"a\"/><child link=\"b\"/></joint>"),
       {"joint 'j3': unsupported type 'floating'"}},
      {"planar", twoLinks("<joint name=\"j3\" type=\"planar\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 1\"/></joint>"),
       {"joint 'j3': unsupported type 'planar'"}},
      {"no_type", twoLinks("<joint name=\"j3\"><parent link=\"a\"/><child link=\"b\"/></joint>"),
       {"joint 'j3': unsupported type ''"}},
      {"mimic", twoLinks("<joint name=\"j3\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/><mimic joint=\"j1\"/></joint>"),
       {"joint 'j3': <mimic> is not supported"}},
      {"zero_axis", twoLinks("<joint name=\"j1\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 0\"/></joint>"),
       {"joint 'j1'", "axis"}},
      {"mass_without_value",
       twoLinks(j_ab, "<link name=\"b\"><inertial><mass/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"),
       {"rejected by urdfdom", "mass element must have value attribute", "Link [b]"}},
      {"negative_mass",
       twoLinks(j_ab, "<link name=\"b\"><inertial><mass value=\"-1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"),
       {"link 'b': mass is negative"}},
      {"indefinite_inertia",
       twoLinks(j_ab, "<link name=\"b\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"-1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"),
       {"link 'b': inertia tensor is not positive semi-definite"}},
      {"non_finite_joint",
       twoLinks("<joint name=\"j1\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"1 0 1e999\"/></joint>"),
       {"rejected by urdfdom", "joint [j1]"}},
      {"disconnected",
       R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
          <joint name="j1" type="fixed"><parent link="c"/><child link="b"/></joint>
          <joint name="j2" type="fixed"><parent link="b"/><child link="c"/></joint></robot>)",
       {"not connected to the root link 'a'", "'b', 'c'"}},
      {"loop_unknown_successor",
       twoLinks(j_ab + "<loop name=\"l1\" type=\"continuous\"><predecessor link=\"b\"/><successor link=\"x\"/></loop>"),
       {"loop 'l1': unknown successor link 'x'"}},
      {"loop_unknown_predecessor",
       twoLinks(j_ab + "<loop name=\"l1\" type=\"continuous\"><predecessor link=\"y\"/><successor link=\"a\"/></loop>"),
       {"loop 'l1': unknown predecessor link 'y'"}},
      {"loop_joint_unknown_link",
       twoLinks(j_ab + "<loop_joint name=\"c1\" type=\"continuous\"><link1 link=\"b\"/><link2 link=\"zz\"/></loop_joint>"),
       {"loop_joint 'c1': unknown link2 link 'zz'"}},
      {"loop_missing_type",
       twoLinks(j_ab + "<loop name=\"l1\"><predecessor link=\"b\"/><successor link=\"a\"/></loop>"),
       {"loop 'l1': missing attribute 'type'"}},
      {"loop_planar",
       twoLinks(j_ab + "<loop name=\"l1\" type=\"planar\"><predecessor link=\"b\"/><successor link=\"a\"/></loop>"),
       {"loop 'l1': unsupported type 'planar'"}},
      {"loop_missing_successor",
       twoLinks(j_ab + "<loop name=\"l1\" type=\"continuous\"><predecessor link=\"b\"/></loop>"),
       {"loop 'l1': missing <successor>"}},
      {"loop_no_name",
       twoLinks(j_ab + "<loop type=\"continuous\"><predecessor link=\"b\"/><successor link=\"a\"/></loop>"),
       {"loop (line 1): missing attribute 'name'"}},
      {"loop_zero_axis",
       twoLinks(j_ab + "<loop name=\"l1\" type=\"continuous\"><predecessor link=\"b\"/><successor link=\"a\"/><axis xyz=\"0 0 0\"/></loop>"),
       {"loop 'l1': axis must be a non-zero finite vector"}},
      {"loop_non_finite",
       twoLinks(j_ab + "<loop name=\"l1\" type=\"continuous\"><predecessor link=\"b\"><origin xyz=\"0 nan 0\"/></predecessor><successor link=\"a\"/></loop>"),
       {"loop 'l1': predecessor origin: xyz '0 nan 0': numbers must be finite"}},
      {"loop_bad_vector",
       twoLinks(j_ab + "<loop_joint name=\"l1\" type=\"continuous\"><link1 link=\"b\" rpy=\"0 1\"/><link2 link=\"a\"/></loop_joint>"),
       {"loop_joint 'l1': link1: rpy '0 1': expected 3 numbers"}},
      {"loop_duplicate_name",
       twoLinks(j_ab + "<loop name=\"j1\" type=\"continuous\"><predecessor link=\"b\"/><successor link=\"a\"/></loop>"),
       {"loop 'j1': duplicate joint name 'j1'"}},
      {"loop_to_itself",
       twoLinks(j_ab + "<loop name=\"l1\" type=\"continuous\"><predecessor link=\"b\"/><successor link=\"b\"/></loop>"),
       {"loop 'l1': connects link 'b' to itself"}},
  };
  for (const auto& c : cases) {
    std::string path;
    const std::string msg = loadError(c.name, c.text, &path);
    INFO(c.name << ": " << msg);
    REQUIRE(!msg.empty());
    CHECK(msg.rfind(path + ": ", 0) == 0);  // names the file first
    CHECK(msg.find('\n') == std::string::npos);
    for (const auto& f : c.fragments) {
      INFO("fragment: " << f);
      CHECK(contains(msg, f));
    }
  }
  const std::string missing = std::string(MIXEDLOOP_BINARY_DIR) + "/no_such_robot.urdf";
  CHECK_THROWS_WITH(loadUrdfBuilder(missing), missing + ": cannot open the URDF file");
}

namespace {
struct CountingHandler : console_bridge::OutputHandler {
  void log(const std::string& text, console_bridge::LogLevel, const char*, int) override
  {
    ++count;
    last = text;
  }
  int count = 0;
  std::string last;
};
}  // namespace

TEST_CASE("urdfdom's console_bridge output is captured into the message, and the handler restored")
{
  CountingHandler mine;
  console_bridge::useOutputHandler(&mine);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  const std::string msg = loadError(
      "captured", twoLinks("<joint name=\"j1\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/></joint>",
                           "<link name=\"b\"><inertial><mass/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\" ixy=\"0\" ixz=\"0\" iyz=\"0\"/></inertial></link>"));
  // Captured even though the user had silenced console_bridge, and nothing reached the user's
  // handler.
  CHECK(contains(msg, "mass element must have value attribute"));
  CHECK(mine.count == 0);
  CHECK(console_bridge::getLogLevel() == console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  console_bridge::log(__FILE__, __LINE__, console_bridge::CONSOLE_BRIDGE_LOG_ERROR, "after %d", 1);
  CHECK(mine.count == 1);  // the previous handler is back
  CHECK(mine.last == "after 1");
  // A good file leaves no trace either.
  (void)loadUrdfBuilder(kData + "/fourbar.urdf");
  CHECK(mine.count == 1);
  // console_bridge's restore swaps the current and previous handlers: the loader's handler is
  // now the "previous" one, and must stay valid (it prints as the standard handler does).
  console_bridge::restorePreviousOutputHandler();
  CHECK(console_bridge::getOutputHandler() != nullptr);
  CHECK(console_bridge::getOutputHandler() != &mine);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
  console_bridge::log(__FILE__, __LINE__, console_bridge::CONSOLE_BRIDGE_LOG_INFO, "filtered");
  CHECK(mine.count == 1);
  // Leave no pointer to `mine` behind.
  console_bridge::useOutputHandler(console_bridge::getOutputHandler());
}

namespace {
/// The warnings of loading `text` (which must load), and the model.
std::vector<std::string> loadWarnings(const std::string& name, const std::string& text, ModelBuilder* out = nullptr)
{
  WarningCollector warnings;
  ModelBuilder b = loadUrdfBuilder(writeUrdf(name, text));
  if (out) *out = b;
  return warnings.warnings();
}
}  // namespace

TEST_CASE("URDF: closures and couplings in forms not read are refused with their line; plain extensions are not")
{
  const std::string j_ab =
      "<joint name=\"j1\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/></joint>\n";
  struct Case {
    const char* name;
    std::string element;  // on line 2 of the file
    std::vector<std::string> fragments;
  };
  const std::vector<Case> cases = {
      {"case_insensitive", "<Kinematic_LOOP name=\"k\"/>", {"line 2: <Kinematic_LOOP> 'k': looks like a loop closure", "contains 'loop'"}},
      {"coupling_word", "<joint_couplings/>", {"line 2: <joint_couplings>: looks like a loop closure or a coupling (its name contains 'coupling')"}},
      {"mimic_elsewhere", "<gazebo><plugin name=\"m\"><mimicJoint>b</mimicJoint></plugin></gazebo>", {"line 2: <mimicJoint>: looks like", "contains 'mimic'"}},
      {"loop_nested", "<gazebo><loop name=\"l\" type=\"revolute\"/></gazebo>", {"line 2: <loop> 'l' inside <gazebo>: a loop element is read only as a child of <robot>"}},
      {"constraint_nested", "<extra><constraint name=\"c\" type=\"position\"/></extra>", {"line 2: <constraint> 'c': looks like", "contains 'constraint'"}},
  };
  for (const auto& c : cases) {
    std::string path;
    const std::string msg = loadError(c.name, "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"/>\n" + c.element +
                                                  "\n" + j_ab + "</robot>", &path);
    INFO(c.name << ": " << msg);
    CHECK(msg.rfind(path + ": ", 0) == 0);
    for (const auto& f : c.fragments) {
      INFO("fragment: " << f);
      CHECK(contains(msg, f));
    }
  }

  // Plainly not closures: accepted, without a warning, and the model is the tree alone.
  const std::string extensions = R"(<robot name="r" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="a"/><link name="b"/>
  <joint name="j1" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
    <dynamics damping="0.1" friction="0"/></joint>
  <transmission name="t1"><type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="m1"><mechanicalReduction>1</mechanicalReduction></actuator></transmission>
  <ros2_control name="sys" type="system"><hardware><plugin>mock_components/GenericSystem</plugin></hardware>
    <joint name="j1"><command_interface name="effort"/><state_interface name="position"/></joint></ros2_control>
  <gazebo reference="b"><material>Gazebo/Red</material><mu1>0.2</mu1></gazebo>
  <gazebo><plugin name="gazebo_ros_control" filename="libgazebo_ros_control.so"><robotNamespace>/r</robotNamespace></plugin></gazebo>
</robot>)";
  ModelBuilder b("x");
  CHECK(loadWarnings("extensions", extensions, &b).empty());
  const Model m = b.build();
  CHECK(m.joints.size() == 1);
}

TEST_CASE("URDF: what the analysis does not use is skipped or defaulted, one warning per defect, the model unchanged")
{
  const std::string inertial =
      "<inertial><origin xyz=\"0.5 0 0\"/><mass value=\"2\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.3\"/></inertial>";
  const auto robot = [&](const std::string& extra_top, const std::string& link_parts, const std::string& limit) {
    return "<robot name=\"r\">\n" + extra_top + "<link name=\"a\"/>\n<link name=\"b\">" + inertial + "\n" + link_parts +
           "</link>\n<joint name=\"j1\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>"
           "<origin xyz=\"1 2 3\" rpy=\"0.1 0.2 0.3\"/><axis xyz=\"0 1 0\"/>\n" + limit + "</joint>\n</robot>\n";
  };
  const std::string complete = robot("", "", "<limit lower=\"-1\" upper=\"1\" effort=\"5\" velocity=\"2\"/>\n");
  CHECK(loadWarnings("complete", complete).empty());
  const std::string lenient = robot(
      "<material><color rgba=\"1 0 0 1\"/></material>\n"        // line 2: no name
      "<material name=\"m\"><color rgba=\"1 0 0 1\"/></material>\n"  // line 3
      "<material name=\"m\"><color rgba=\"0 1 0 1\"/></material>\n"  // line 4: defined twice
      "<material name=\"nocolor\"/>\n",                              // line 5: urdfdom refuses it
      "<visual><geometry><box size=\"1 1 1\"/></geometry><material><color rgba=\"1 0 0 1\"/></material></visual>\n"  // line 8
      "<visual><geometry><mesh/></geometry></visual>\n"                                                            // line 9
      "<collision><geometry><capsule radius=\"1\" length=\"2\"/></geometry></collision>\n"                         // line 10
      "<visual><geometry><sphere radius=\"1\"/></geometry><material name=\"m\"/></visual>\n",                      // line 11: fine
      "<limit lower=\"-1\" upper=\"1\"/>\n");  // line 14
  ModelBuilder lb("x"), cb("x");
  const std::vector<std::string> w = loadWarnings("lenient", lenient, &lb);
  (void)loadWarnings("complete", complete, &cb);
  const std::string f = fs::path(MIXEDLOOP_BINARY_DIR) / "urdf_loader_files" / "lenient.urdf";
  const std::vector<std::string> expected = {
      f + ": line 2: <material> without a name: skipped; materials are not used by the analysis",
      f + ": line 4: <material> 'm' is defined twice (first at line 3): skipped; materials are not used by the analysis",
      f + ": line 5: <material> 'nocolor' is refused by urdfdom (Material [nocolor] color has no rgba): skipped; "
          "materials are not used by the analysis",
      f + ": line 8: <material> without a name, in a <visual> of link 'b': skipped; materials are not used by the analysis",
      f + ": line 9: <visual> of link 'b' is refused by urdfdom (Mesh must contain a filename attribute): skipped; "
          "visuals are not used by the analysis",
      f + ": line 10: <collision> of link 'b' is refused by urdfdom (Unknown geometry type 'capsule'): skipped; "
          "collisions are not used by the analysis",
      f + ": line 14: <limit> of joint 'j1' has no effort; not used by the analysis",
      f + ": line 14: <limit> of joint 'j1' has no velocity; not used by the analysis",
  };
  CHECK(w == expected);
  // The same model as the complete file: placements, axis, inertia.
  const Model ml = lb.build(), mc = cb.build();
  REQUIRE(ml.joints.size() == 1);
  REQUIRE(mc.joints.size() == 1);
  CHECK(ml.joints[0].pre.matrix() == mc.joints[0].pre.matrix());
  CHECK(ml.joints[0].post.matrix() == mc.joints[0].post.matrix());
  REQUIRE(ml.links.size() == mc.links.size());
  for (std::size_t i = 0; i < ml.links.size(); ++i) {
    CHECK(ml.links[i].inertia.mass == mc.links[i].inertia.mass);
    CHECK(ml.links[i].inertia.com == mc.links[i].inertia.com);
    CHECK(ml.links[i].inertia.inertia == mc.links[i].inertia.inertia);
  }

  // What places a joint or a mass stays strict, and so do limit values that are given.
  CHECK(contains(loadError("bad_lower", robot("", "", "<limit lower=\"x\" upper=\"1\"/>\n")), "lower value (x) is not a valid float"));
  CHECK(contains(loadError("bad_visual_and_origin",
                           "<robot name=\"r\"><link name=\"a\"/><link name=\"b\"><visual><geometry><mesh/></geometry></visual></link>"
                           "<joint name=\"j1\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"1 0\"/></joint></robot>"),
                 "joint [j1]"));
}

TEST_CASE("spherical and universal <loop_joint>s are read; their malformed forms are refused")
{
  const std::string head = R"(<?xml version="1.0"?><robot name="r"><link name="base"/><link name="a"/><link name="b"/>
<joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
<joint name="j2" type="continuous"><parent link="a"/><child link="b"/><origin xyz="1 0 0"/><axis xyz="0 1 0"/></joint>
)";
  const auto model = [&](const std::string& loop) { return parseUrdfModel(head + loop + "</robot>", "r.urdf"); };
  const Model s = model(R"(<loop_joint name="c" type="spherical"><link1 link="b" xyz="1 0 0"/><link2 link="base" xyz="2 0 0"/></loop_joint>)");
  const auto& cs = s.joints[static_cast<std::size_t>(s.findJoint("c"))];
  CHECK(cs.type == JointType::Spherical);
  CHECK(cs.cut);
  CHECK(cs.nq() == 3);
  CHECK((cs.pre.translation() - Vector3(1, 0, 0)).norm() == 0);
  const Model u = model(R"(<loop_joint name="c" type="universal"><link1 link="b" xyz="1 0 0"/><link2 link="base" xyz="2 0 0"/>
<axis xyz="0 0 1"/><axis2 xyz="1 0 0"/></loop_joint>)");
  const auto& cu = u.joints[static_cast<std::size_t>(u.findJoint("c"))];
  CHECK(cu.type == JointType::Universal);
  CHECK(cu.nq() == 2);
  CHECK((cu.axis2 - Vector3(1, 0, 0)).norm() < 1e-15);  // the first axis is z: the pre frame's is the joint's
  const auto refused = [&](const std::string& loop, const std::string& what) {
    INFO(loop);
    CHECK_THROWS_WITH(model(loop), Catch::Matchers::Contains(what));
  };
  refused(R"(<loop_joint name="c" type="spherical"><link1 link="b"/><link2 link="base"/><axis xyz="0 0 1"/></loop_joint>)",
          "a spherical joint has no <axis>");
  refused(R"(<loop_joint name="c" type="universal"><link1 link="b"/><link2 link="base"/><axis xyz="0 0 1"/></loop_joint>)",
          "needs <axis> and <axis2>");
  refused(R"(<loop_joint name="c" type="universal"><link1 link="b"/><link2 link="base"/><axis xyz="0 0 1"/><axis2 xyz="0 0 3"/></loop_joint>)",
          "parallel");
  refused(R"(<loop_joint name="c" type="revolute"><link1 link="b"/><link2 link="base"/><axis xyz="0 0 1"/><axis2 xyz="1 0 0"/></loop_joint>)",
          "<axis2> is read only for a universal loop joint");
}
