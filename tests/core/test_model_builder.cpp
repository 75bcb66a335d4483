// Model building (model_builder.hpp, model.hpp): placements, the spanning tree and cut joints,
// loops with their joints and signs, loop groups, and every error of a bad description.

#include "support/common.hpp"
#include "support/mechanisms.hpp"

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
    const Model m = fourBar<double>(d, Placement::Dh);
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
    CHECK(variableJoints(m, m.unknown_variables) == S2{"A", "B", "O4"});
    CHECK(m.links[static_cast<std::size_t>(m.findLink("rocker"))].depth == 3);
  }
  SECTION("two branches from ground, cut joint between moving links: child side has sign -1")
  {
    const Model m = fourBar<double>(d, Placement::OriginAxis);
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
    const Model m = fourBar<double>(d, Placement::OriginAxisFromGround);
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
    const Model m = thesisRobot<double>().model;
    REQUIRE(m.loops.size() == 1);
    const auto& l = m.loops[0];
    CHECK(l.name == "11");
    CHECK(l.child_link == m.findLink("1"));
    CHECK(l.ancestor == m.findLink("1"));
    CHECK(jointNames(m, l.joints) == V2{"2", "3", "4", "10", "11"});  // joint 1 is outside the loop
    CHECK(variableJoints(m, m.unknown_variables) == S2{"3", "4", "10"});
    REQUIRE(m.groups.size() == 1);
    CHECK(variableJoints(m, m.groups[0].driven) == S2{"2", "11"});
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
    const Model m = spatialLoop<double>(rcccSpec());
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
    const Model m = w.model<double>();
    REQUIRE(m.loops.size() == 2);
    CHECK(jointNames(m, m.loops[0].joints) == V2{"O2", "A", "B", "O4"});
    CHECK(jointNames(m, m.loops[1].joints) == V2{"O2", "A", "B", "C", "D", "O6"});
    REQUIRE(m.groups.size() == 1);
    CHECK(m.groups[0].loops == std::vector<int>{0, 1});
    CHECK(m.groups[0].rows() == 12);
    CHECK(variableJoints(m, m.groups[0].unknowns) == S2{"A", "B", "O4", "C", "D", "O6"});
    CHECK(variableJoints(m, m.groups[0].driven) == S2{"O2"});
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
    b.setDriven("O2");
    const Model m = b.build();
    REQUIRE(m.loops.size() == 2);
    REQUIRE(m.groups.size() == 2);
    CHECK(variableJoints(m, m.groups[0].unknowns) == S2{"A1", "O4", "B1"});
    CHECK(variableJoints(m, m.groups[1].unknowns) == S2{"A2", "O5", "B2"});
    CHECK(variableJoints(m, m.groups[0].driven) == S2{"O2"});
    CHECK(variableJoints(m, m.groups[1].driven) == S2{"O2"});
    CHECK(m.loops[0].group == 0);
    CHECK(m.loops[1].group == 1);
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
    b.addPoint("P", "l1", Vector3::Zero());
    expectModelError([&] { b.addPoint("P", "l2", Vector3::Zero()); }, Entity::Point, 1, "duplicate point name 'P'");
  }
  SECTION("unknown links")
  {
    ModelBuilder b;
    b.addLink("l1");
    expectModelError([&] { joint(b, "j1", "nowhere", "l1"); }, Entity::Joint, 0, "unknown parent link 'nowhere'");
    expectModelError([&] { joint(b, "j1", "ground", "nothing"); }, Entity::Joint, 0, "unknown child link 'nothing'");
    expectModelError([&] { joint(b, "j1", "l1", "l1"); }, Entity::Joint, 0, "to itself");
    expectModelError([&] { b.addPoint("P", "nothing", Vector3::Zero()); }, Entity::Point, 0, "unknown link 'nothing'");
    expectModelError([&] { b.addLoad("nothing", Vector3::Zero(), Vector3::Zero(), Vector3::Zero()); },
                     Entity::Load, 0, "unknown link 'nothing'");
    expectModelError([&] { b.addLoad("ground", Vector3::Zero(), Vector3::Zero(), Vector3::Zero()); },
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
    expectModelError([&] { b.addPoint("P", "l1", Vector3(0, std::nan(""), 0)); }, Entity::Point, 0, "not finite");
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
    b.setDriven("j1");
    b.setDriven("j2");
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
    b.setDriven("j1");
    expectModelError([&] { b.build(); }, Entity::Joint, 1, "joint 'j2' is neither driven, fixed, nor in a loop");
    b.setDriven("j2");
    CHECK_NOTHROW(b.build());
  }
  SECTION("driving a fixed, unknown, or already driven joint")
  {
    ModelBuilder b;
    for (const char* l : {"l1", "l2"}) b.addLink(l);
    joint(b, "j1", "ground", "l1");
    joint(b, "j2", "l1", "l2", JointType::Fixed);
    expectModelError([&] { b.setDriven("j2", 4); }, Entity::Joint, 4, "joint 'j2' is fixed and cannot be driven");
    expectModelError([&] { b.setDriven("j9", 5); }, Entity::Joint, 5, "unknown joint 'j9'");
    b.setDriven("j1", 0);
    expectModelError([&] { b.setDriven("j1", 1); }, Entity::Joint, 1, "driven twice");
  }
}

TEST_CASE("model.cast keeps the topology and converts the values", "[model_builder][cast]")
{
  const Model m = thesisRobot<double>(true).model;
  const ModelTpl<float> f = m.cast<float>();
  CHECK(f.name == m.name);
  REQUIRE(f.links.size() == m.links.size());
  REQUIRE(f.joints.size() == m.joints.size());
  CHECK(f.tree_order == m.tree_order);
  CHECK(f.unknown_variables == m.unknown_variables);
  CHECK(f.driven_variables == m.driven_variables);
  REQUIRE(f.loops.size() == m.loops.size());
  CHECK(f.loops[0].joints == m.loops[0].joints);
  CHECK(f.loops[0].variable_signs == m.loops[0].variable_signs);
  CHECK(f.loops[0].length_scale == float(m.loops[0].length_scale));
  CHECK(f.groups[0].unknowns == m.groups[0].unknowns);
  for (std::size_t j = 0; j < m.joints.size(); ++j) {
    CHECK(f.joints[j].name == m.joints[j].name);
    CHECK(f.joints[j].post.matrix().isApprox(m.joints[j].post.matrix().cast<float>()));
    CHECK(f.joints[j].driven == m.joints[j].driven);
  }
  REQUIRE(f.points.size() == m.points.size());
  CHECK(f.points[1].position.isApprox(m.points[1].position.cast<float>()));
}
