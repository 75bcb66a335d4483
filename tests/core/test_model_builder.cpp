// Model building (model_builder.hpp, model.hpp): placements, the spanning tree and cut joints,
// loops with their joints and signs, loop groups, and every error of a bad description.

#include "support/common.hpp"
#include "support/mechanisms.hpp"

#include <mixedloop/io.hpp>

#include <set>

using namespace mixedloop;
using namespace mixedloop::test;

namespace {

std::vector<std::string> jointNames(const Model& m, const std::vector<int>& js)
{
  std::vector<std::string> out;
  for (int j : js) out.push_back(m.joints[static_cast<std::size_t>(j)].name);
  return out;
}

std::set<std::string> variableJoints(const Model& m, const std::vector<int>& vars)
{
  std::set<std::string> out;
  for (int v : vars) out.insert(m.joints[static_cast<std::size_t>(m.variables[static_cast<std::size_t>(v)].joint)].name);
  return out;
}

/// Expects `f` to throw ModelError about `entity` with `index`, its message containing `text`.
template <typename F> void expectModelError(F&& f, Entity entity, int index, const std::string& text)
{
  try {
    f();
    FAIL("no ModelError; expected one about '" << text << "'");
  } catch (const ModelError& e) {
    INFO("message: " << e.what());
    CHECK(e.entity() == entity);
    CHECK(e.index() == index);
    CHECK(std::string(e.what()).find(text) != std::string::npos);
  }
}

/// The message of the InputError that the JSON loader throws for a one-link robot (link "l1" on
/// joint "j1") with the top-level entries `extra` ("" if it throws none): the loader resolves the
/// link names of points and loads.
std::string loaderError(const std::string& extra)
{
  const std::string text = R"({"mlrobot": 1, "links": [{"name": "l1"}],
    "joints": [{"name": "j1", "type": "revolute", "parent": "ground", "child": "l1", "dh": {"a": 1.0}}],
    )" + extra + R"(,
    "motion": {"steps": 1, "driven": [{"joint": "j1", "position": 0}]}})";
  try {
    (void)parseRunConfig(text, "test.json", "");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

using S2 = std::set<std::string>;
using V2 = std::vector<std::string>;

}  // namespace

TEST_CASE("dhPlacement and originAxisPlacement give pre * Rz(q) * post as documented", "[model_builder]")
{
  const double a = 0.7, alpha = -0.4, theta = 0.25, s = 0.3, q = 1.1;
  const auto dh = dhPlacement(a, alpha, theta, s);
  const Transform expect = Eigen::AngleAxisd(theta + q, Vector3::UnitZ()) * Eigen::Translation3d(0, 0, s) *
                           Eigen::Translation3d(a, 0, 0) * Eigen::AngleAxisd(alpha, Vector3::UnitX());
  CHECK((dh.first * spatial::rotZ(q) * dh.second).isApprox(expect, 1e-15));

  const Transform origin = xyzRpy<double>({0.1, -0.2, 0.3}, {0.5, 0.2, -0.7});
  const Transform child_origin = xyzRpy<double>({0.4, 0.0, -0.1}, {-0.1, 0.3, 0.2});
  for (const Vector3& axis : {Vector3(0, 0, 1), Vector3(0, 0, -2), Vector3(1, 0, 0), Vector3(0.3, -0.4, 0.2)}) {
    INFO("axis " << axis.transpose());
    const auto oa = originAxisPlacement(origin, axis, child_origin);
    const Transform e = origin * Eigen::AngleAxisd(q, axis.normalized()) * child_origin.inverse();
    CHECK((oa.first * spatial::rotZ(q) * oa.second).isApprox(e, 1e-14));
    Transform slide = Transform::Identity();
    slide.translation().z() = q;
    const Transform es = origin * Eigen::Translation3d(axis.normalized() * q) * child_origin.inverse();
    CHECK((oa.first * slide * oa.second).isApprox(es, 1e-14));
  }
  CHECK_THROWS_AS(originAxisPlacement(origin, Vector3(0, 0, 0)), std::invalid_argument);
  CHECK_THROWS_AS(originAxisPlacement(origin, Vector3(std::nan(""), 0, 1)), std::invalid_argument);
}

TEST_CASE("topology: tree joints, cut joints, loops and their signs", "[model_builder][topology]")
{
  const FourBarDims d;
  SECTION("serial DH four-bar closing into ground")
  {
    const Mechanism<double> mech = fourBar<double>(d, Placement::Dh);
    const Model& m = mech.model;
    CHECK(m.links[static_cast<std::size_t>(m.findLink("rocker"))].tree_joint == m.findJoint("B"));
    CHECK(m.joints[static_cast<std::size_t>(m.findJoint("O4"))].cut);
    REQUIRE(m.loops.size() == 1);
    const auto& l = m.loops[0];
    CHECK(l.name == "O4");
    CHECK(l.parent_link == m.findLink("rocker"));
    CHECK(l.child_link == 0);
    CHECK(l.ancestor == 0);
    CHECK(jointNames(m, l.joints) == V2{"O2", "A", "B", "O4"});
    CHECK(l.signs == std::vector<int>{1, 1, 1, 1});
    CHECK(variableJoints(m, mech.task.unknown_variables) == S2{"A", "B", "O4"});
    CHECK(m.links[static_cast<std::size_t>(m.findLink("rocker"))].depth == 3);
  }
  SECTION("two branches from ground, cut joint between moving links: child side has sign -1")
  {
    const Model m = fourBar<double>(d, Placement::OriginAxis).model;
    REQUIRE(m.loops.size() == 1);
    const auto& l = m.loops[0];
    CHECK(l.name == "B");
    CHECK(l.parent_link == m.findLink("coupler"));
    CHECK(l.child_link == m.findLink("rocker"));
    CHECK(jointNames(m, l.joints) == V2{"O4", "O2", "A", "B"});
    CHECK(l.signs == std::vector<int>{-1, 1, 1, 1});
    CHECK(l.variable_signs == std::vector<int>{-1, 1, 1, 1});
  }
  SECTION("the tree joint is the first joint, in order, that names the link as child")
  {
    // O4 (ground -> rocker) comes after B (coupler -> rocker) in the list.
    const Model m = fourBar<double>(d, Placement::OriginAxisFromGround).model;
    CHECK(m.links[static_cast<std::size_t>(m.findLink("rocker"))].tree_joint == m.findJoint("B"));
    CHECK(!m.joints[static_cast<std::size_t>(m.findJoint("B"))].cut);
    CHECK(m.joints[static_cast<std::size_t>(m.findJoint("O4"))].cut);
    REQUIRE(m.loops.size() == 1);
    CHECK(m.loops[0].name == "O4");
    // O4: ground -> rocker; child side is the path to the rocker, all of it.
    CHECK(jointNames(m, m.loops[0].joints) == V2{"O2", "A", "B", "O4"});
    CHECK(m.loops[0].signs == std::vector<int>{-1, -1, -1, 1});
  }
  SECTION("thesis robot: the loop closes into the moving link 1")
  {
    const ThesisRobot<double> r = thesisRobot<double>();
    const Model& m = r.model;
    REQUIRE(m.loops.size() == 1);
    const auto& l = m.loops[0];
    CHECK(l.name == "11");
    CHECK(l.child_link == m.findLink("1"));
    CHECK(l.ancestor == m.findLink("1"));
    CHECK(jointNames(m, l.joints) == V2{"2", "3", "4", "10", "11"});  // joint 1 is outside the loop
    CHECK(variableJoints(m, r.task.unknown_variables) == S2{"3", "4", "10"});
    REQUIRE(r.task.groups.size() == 1);
    CHECK(variableJoints(m, r.task.groups[0].driven) == S2{"2", "11"});
    CHECK(m.joints[static_cast<std::size_t>(m.findJoint("5"))].nq() == 0);  // fixed
    // Parents before children in the tree order.
    std::vector<bool> placed(m.links.size(), false);
    placed[0] = true;
    for (int j : m.tree_order) {
      const auto& jt = m.joints[static_cast<std::size_t>(j)];
      CHECK(placed[static_cast<std::size_t>(jt.parent)]);
      placed[static_cast<std::size_t>(jt.child)] = true;
    }
    CHECK(std::all_of(placed.begin(), placed.end(), [](bool b) { return b; }));
  }
  SECTION("spatial loop: a cylindrical joint has two variables, theta then s")
  {
    const Model m = spatialLoop<double>(rcccSpec()).model;
    const auto& c2 = m.joints[static_cast<std::size_t>(m.findJoint("C2"))];
    CHECK(c2.nq() == 2);
    CHECK(c2.var_s == c2.var_theta + 1);
    CHECK(m.variables[static_cast<std::size_t>(c2.var_s)].kind == VariableKind::S);
    CHECK(m.loops[0].variables.size() == 7);
  }
}

TEST_CASE("loop groups: loops sharing an unknown are solved together, sharing a driven joint is not enough",
          "[model_builder][groups]")
{
  {
    const WattSixBar w;
    const Mechanism<double> mech = w.mechanism<double>();
    const Model& m = mech.model;
    const Actuation& task = mech.task;
    REQUIRE(m.loops.size() == 2);
    CHECK(jointNames(m, m.loops[0].joints) == V2{"O2", "A", "B", "O4"});
    CHECK(jointNames(m, m.loops[1].joints) == V2{"O2", "A", "B", "C", "D", "O6"});
    REQUIRE(task.groups.size() == 1);
    CHECK(task.groups[0].loops == std::vector<int>{0, 1});
    CHECK(task.groups[0].rows() == 12);
    CHECK(variableJoints(m, task.groups[0].unknowns) == S2{"A", "B", "O4", "C", "D", "O6"});
    CHECK(variableJoints(m, task.groups[0].driven) == S2{"O2"});
  }
  {
    // Two four-bars driven by one crank: they share only the driven joint.
    ModelBuilder b;
    for (const char* l : {"crank", "c1", "r1", "c2", "r2"}) b.addLink(l);
    const Vector3 z = Vector3::UnitZ();
    addOriginAxis(b, "O2", JointType::Revolute, "ground", "crank", Transform::Identity(), z);
    addOriginAxis(b, "A1", JointType::Revolute, "crank", "c1", translationXyz(1, 0, 0), z);
    addOriginAxis(b, "O4", JointType::Revolute, "ground", "r1", translationXyz(4, 0, 0), z);
    addOriginAxis(b, "B1", JointType::Revolute, "c1", "r1", translationXyz(3.5, 0, 0), z, translationXyz(3, 0, 0));
    addOriginAxis(b, "A2", JointType::Revolute, "crank", "c2", translationXyz(-1, 0, 0), z);
    addOriginAxis(b, "O5", JointType::Revolute, "ground", "r2", translationXyz(-4, 0, 0), z);
    addOriginAxis(b, "B2", JointType::Revolute, "c2", "r2", translationXyz(3.5, 0, 0), z, translationXyz(3, 0, 0));
    const Model m = b.build();
    const Actuation task = makeActuation(m, {"O2"});
    REQUIRE(m.loops.size() == 2);
    REQUIRE(task.groups.size() == 2);
    CHECK(variableJoints(m, task.groups[0].unknowns) == S2{"A1", "O4", "B1"});
    CHECK(variableJoints(m, task.groups[1].unknowns) == S2{"A2", "O5", "B2"});
    CHECK(variableJoints(m, task.groups[0].driven) == S2{"O2"});
    CHECK(variableJoints(m, task.groups[1].driven) == S2{"O2"});
    CHECK(task.loop_group[0] == 0);
    CHECK(task.loop_group[1] == 1);
  }
}

TEST_CASE("bad descriptions throw ModelError naming the element", "[model_builder][errors]")
{
  const auto placement = dhPlacement(1.0, 0.0, 0.0, 0.0);
  const auto joint = [&](ModelBuilder& b, const std::string& n, const std::string& p, const std::string& c,
                         JointType t = JointType::Revolute) {
    return b.addJoint(n, t, p, c, placement.first, placement.second);
  };
  SECTION("duplicate names")
  {
    ModelBuilder b;
    b.addLink("l1");
    expectModelError([&] { b.addLink("l1"); }, Entity::Link, 1, "duplicate link name 'l1'");
    expectModelError([&] { b.addLink("ground"); }, Entity::Link, 1, "duplicate link name 'ground'");
    expectModelError([&] { b.addLink(""); }, Entity::Link, 1, "empty");
    b.addLink("l2");
    joint(b, "j1", "ground", "l1");
    expectModelError([&] { joint(b, "j1", "l1", "l2"); }, Entity::Joint, 1, "duplicate joint name 'j1'");
    // Points of interest are checked against the model by checkPoints.
    const std::vector<Point> points{{"P", b.current().findLink("l1"), Vector3::Zero()},
                                    {"P", b.current().findLink("l2"), Vector3::Zero()}};
    expectModelError([&] { checkPoints(b.current(), points); }, Entity::Point, 1, "duplicate point name 'P'");
  }
  SECTION("unknown links")
  {
    ModelBuilder b;
    b.addLink("l1");
    expectModelError([&] { joint(b, "j1", "nowhere", "l1"); }, Entity::Joint, 0, "unknown parent link 'nowhere'");
    expectModelError([&] { joint(b, "j1", "ground", "nothing"); }, Entity::Joint, 0, "unknown child link 'nothing'");
    expectModelError([&] { joint(b, "j1", "l1", "l1"); }, Entity::Joint, 0, "to itself");
    // Points and loads name their links in the run configuration: the JSON loader resolves the
    // names (points[0], loads[0]: the element's index), checkLoads refuses the ground.
    {
      const std::string e = loaderError(R"("points": [{"name": "P", "link": "nothing"}])");
      INFO("message: " << e);
      CHECK(e.find("points[0]") != std::string::npos);
      CHECK(e.find("unknown link 'nothing'") != std::string::npos);
    }
    {
      const std::string e = loaderError(R"("loads": [{"link": "nothing"}])");
      INFO("message: " << e);
      CHECK(e.find("loads[0]") != std::string::npos);
      CHECK(e.find("unknown link 'nothing'") != std::string::npos);
    }
    expectModelError([&] { checkLoads(b.current(), std::vector<Load>{{0, Vector3::Zero(), Vector3::Zero(), Vector3::Zero(), false}}); },
                     Entity::Load, 0, "ground");
  }
  SECTION("non-finite values and bad inertia")
  {
    ModelBuilder b;
    b.addLink("l1");
    Transform bad = Transform::Identity();
    bad.translation().x() = std::numeric_limits<double>::infinity();
    expectModelError([&] { b.addJoint("j1", JointType::Revolute, "ground", "l1", bad, Transform::Identity()); },
                     Entity::Joint, 0, "not finite");
    expectModelError([&] { checkPoints(b.current(), std::vector<Point>{{"P", 1, Vector3(0, std::nan(""), 0)}}); },
                     Entity::Point, 0, "not finite");
    Inertia neg;
    neg.mass = -1;
    expectModelError([&] { b.addLink("m", neg); }, Entity::Link, 1, "mass is negative");
    Inertia asym;
    asym.mass = 1;
    asym.inertia << 1, 0.2, 0, 0, 1, 0, 0, 0, 1;
    expectModelError([&] { b.addLink("m", asym); }, Entity::Link, 1, "not symmetric");
    Inertia indefinite;
    indefinite.mass = 1;
    indefinite.inertia = Vector3(1, -1, 1).asDiagonal();
    expectModelError([&] { b.addLink("m", indefinite); }, Entity::Link, 1, "positive semi-definite");
  }
  SECTION("links not connected to ground")
  {
    ModelBuilder b;
    for (const char* l : {"l1", "f1", "f2"}) b.addLink(l);
    joint(b, "j1", "ground", "l1");
    joint(b, "j2", "f1", "f2");
    expectModelError([&] { b.build(); }, Entity::Link, 1, "'f1', 'f2'");
  }
  SECTION("a cycle of links away from ground is reported, not followed forever")
  {
    ModelBuilder b;
    for (const char* l : {"f1", "f2"}) b.addLink(l);
    joint(b, "j1", "f2", "f1");
    joint(b, "j2", "f1", "f2");
    expectModelError([&] { b.build(); }, Entity::Link, 0, "not connected to ground");
  }
  SECTION("a joint neither driven, fixed, nor in a loop")
  {
    ModelBuilder b;
    for (const char* l : {"l1", "l2", "l3"}) b.addLink(l);
    joint(b, "j1", "ground", "l1");
    joint(b, "j2", "l1", "l2");
    joint(b, "j3", "l2", "l3", JointType::Fixed);
    // An open tree with a free joint is a valid Model; the task that leaves j2 free is not.
    const Model m = b.build();
    expectModelError([&] { (void)makeActuation(m, {"j1"}); }, Entity::Joint, 1,
                     "joint 'j2' is neither driven, fixed, nor in a loop");
    CHECK_NOTHROW(makeActuation(m, {"j1", "j2"}));
  }
  SECTION("driving a fixed, unknown, or already driven joint")
  {
    // The error names the entry of the list of driven joints given to makeActuation.
    ModelBuilder b;
    for (const char* l : {"l1", "l2", "l3", "l4", "l5", "l6"}) b.addLink(l);
    joint(b, "j1", "ground", "l1");
    joint(b, "j2", "l1", "l2", JointType::Fixed);
    joint(b, "j3", "l2", "l3");
    joint(b, "j4", "l3", "l4");
    joint(b, "j5", "l4", "l5");
    joint(b, "j6", "l5", "l6");
    const Model m = b.build();
    expectModelError([&] { (void)makeActuation(m, {"j1", "j3", "j4", "j5", "j2"}); }, Entity::Driven, 4,
                     "joint 'j2' is fixed and cannot be driven");
    expectModelError([&] { (void)makeActuation(m, {"j1", "j3", "j4", "j5", "j6", "j9"}); }, Entity::Driven, 5,
                     "unknown joint 'j9'");
    expectModelError([&] { (void)makeActuation(m, {"j1", "j1"}); }, Entity::Driven, 1, "driven twice");
  }
}

TEST_CASE("model.cast keeps the topology and converts the values", "[model_builder][cast]")
{
  const ThesisRobot<double> r = thesisRobot<double>(true);
  const Model& m = r.model;
  const ModelTpl<float> f = m.cast<float>();
  const ActuationTpl<float> ft = r.task.cast<float>();
  CHECK(f.name == m.name);
  REQUIRE(f.links.size() == m.links.size());
  REQUIRE(f.joints.size() == m.joints.size());
  CHECK(f.tree_order == m.tree_order);
  CHECK(ft.unknown_variables == r.task.unknown_variables);
  CHECK(ft.driven_variables == r.task.driven_variables);
  REQUIRE(f.loops.size() == m.loops.size());
  CHECK(f.loops[0].joints == m.loops[0].joints);
  CHECK(f.loops[0].variable_signs == m.loops[0].variable_signs);
  CHECK(f.loops[0].length_scale == float(m.loops[0].length_scale));
  CHECK(ft.groups[0].unknowns == r.task.groups[0].unknowns);
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    CHECK(f.joints[j].name == m.joints[j].name);
    CHECK(f.joints[j].post.matrix().isApprox(m.joints[j].post.matrix().cast<float>()));
    for (int v : {m.joints[j].var_theta, m.joints[j].var_s})
      if (v >= 0) CHECK(ft.isDriven(v) == r.task.isDriven(v));
  }
  std::vector<PointTpl<float>> fp;
  for (const auto& p : r.points) fp.push_back(p.cast<float>());
  REQUIRE(fp.size() == r.points.size());
  CHECK(fp[1].position.isApprox(r.points[1].position.cast<float>()));
}
