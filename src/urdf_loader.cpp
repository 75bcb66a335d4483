// URDF robots (DESIGN.md section 4, "URDF"): links, inertials and tree joints through urdfdom,
// loop-closing joints from the URDF+ <loop> and <loop_joint> elements (which urdfdom ignores)
// through a second XML pass with tinyxml2. The only translation unit that includes urdfdom.
//
// Order of work, so that each defect gets the clearest message:
//   0. the file: a regular file within the input size limit (input_file.hpp).
//   1. tinyxml2 parse: well-formedness, with the line number; the nesting depth; every element
//      that looks like a loop closure or a coupling in a form not read is refused, with its line
//      (checkClosureForms), so that such a robot is never read as an open tree.
//   2. XML pass over <link> and <joint>: printable names, supported types, a link that is the
//      child of two <joint>s (urdfdom silently keeps one of them and corrupts the tree), a cycle
//      of parent links, and inertials whose numbers are not numbers. urdfdom gets only what it
//      handles cleanly: it leaks the links of a cycle (shared pointers that hold each other).
//   3. urdfdom parse with console_bridge captured: every error it logs is fatal, even where it
//      carries on (a <mass/> without value drops the whole inertial). It parses the document
//      printed back without what the analysis does not use (visuals, collisions, materials) and
//      with a missing <limit> effort or velocity filled in (relaxForUrdfdom), each defect of
//      these a warning (<mixedloop/warnings.hpp>) with its line in the file as written.
//   4. Links in file order, tree joints parents before children, then the loop elements, so that
//      the loop elements become the cut joints of the builder.

#include <mixedloop/errors.hpp>
#include <mixedloop/io.hpp>

#include "input_file.hpp"
#include <mixedloop/warnings.hpp>

#include <console_bridge/console.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace mixedloop {
namespace {

/// Control characters of the message (a name quoted in it, urdfdom's words) are written as \xNN.
[[noreturn]] void fail(const std::string& file, const std::string& what)
{
  throw InputError(file + ": " + detail::printableName(what));
}

/// "FILE: line N: what", for an element of the document.
[[noreturn]] void failAt(const std::string& file, const tinyxml2::XMLElement* e, const std::string& what)
{
  fail(file, "line " + std::to_string(e->GetLineNum()) + ": " + what);
}

/// A warning "FILE: line N: what" to the caller's WarningCollector (<mixedloop/warnings.hpp>).
void warnAt(const std::string& file, const tinyxml2::XMLElement* e, const std::string& what)
{
  detail::warn(file + ": " + detail::printableName("line " + std::to_string(e->GetLineNum()) + ": " + what));
}

/// What urdfdom logged during one parse.
struct UrdfdomLog {
  std::vector<std::string> errors;
  std::vector<std::string> warnings;
};

/// console_bridge has one process-wide handler, and `restorePreviousOutputHandler` swaps the
/// current and the previous one, so the handler installed for a parse stays reachable as the
/// "previous" handler afterwards. Hence one handler for the life of the process (never
/// destroyed): while a parse runs it collects into that parse's log; otherwise it prints as
/// console_bridge's standard handler does.
class CapturingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* filename,
           int line) override
  {
    // console_bridge calls this under its own lock; the sink is set before the handler is
    // installed and cleared after it is removed.
    UrdfdomLog* sink = sink_.load();
    if (!sink) {
      standard_.log(text, level, filename, line);
      return;
    }
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR)
      sink->errors.push_back(text);
    else if (level == console_bridge::CONSOLE_BRIDGE_LOG_WARN)
      sink->warnings.push_back(text);
  }
  void setSink(UrdfdomLog* sink) { sink_.store(sink); }

 private:
  std::atomic<UrdfdomLog*> sink_{nullptr};
  console_bridge::OutputHandlerSTD standard_;
};

CapturingHandler& capturingHandler()
{
  static CapturingHandler* h = new CapturingHandler;  // intentionally never destroyed
  return *h;
}

/// Installs the capturing handler and lowers the log level to warnings for the scope of one
/// parse; restores the previous handler and level. Callers hold urdfdomMutex().
class ScopedCapture {
 public:
  explicit ScopedCapture(UrdfdomLog& log) : level_(console_bridge::getLogLevel())
  {
    capturingHandler().setSink(&log);
    console_bridge::useOutputHandler(&capturingHandler());
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  }
  ~ScopedCapture()
  {
    console_bridge::setLogLevel(level_);
    console_bridge::restorePreviousOutputHandler();
    capturingHandler().setSink(nullptr);
  }
  ScopedCapture(const ScopedCapture&) = delete;
  ScopedCapture& operator=(const ScopedCapture&) = delete;

 private:
  console_bridge::LogLevel level_;
};

std::mutex& urdfdomMutex()
{
  static std::mutex m;
  return m;
}

std::string joinMessages(const std::vector<std::string>& v)
{
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : "; ") + s;
  return out;
}

/// Three finite numbers separated by white space ("x y z"), as URDF writes vectors.
Vector3 parseVector3(const std::string& file, const std::string& element, const char* attribute,
                     const char* text)
{
  Vector3 v;
  const char* p = text;
  for (int i = 0; i < 3; ++i) {
    char* end = nullptr;
    errno = 0;
    const double x = std::strtod(p, &end);
    if (end == p)
      fail(file, element + ": " + attribute + " '" + text + "': expected 3 numbers");
    if (!std::isfinite(x) || errno == ERANGE)
      fail(file, element + ": " + attribute + " '" + text + "': numbers must be finite");
    v[i] = x;
    p = end;
  }
  while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') ++p;
  if (*p != '\0') fail(file, element + ": " + attribute + " '" + text + "': expected 3 numbers");
  return v;
}

/// xyz / rpy attributes of `e` (absent: zero), as a transform.
Transform parsePose(const std::string& file, const std::string& element,
                    const tinyxml2::XMLElement* e)
{
  Vector3 xyz = Vector3::Zero();
  Vector3 rpy = Vector3::Zero();
  if (e) {
    if (const char* t = e->Attribute("xyz")) xyz = parseVector3(file, element, "xyz", t);
    if (const char* t = e->Attribute("rpy")) rpy = parseVector3(file, element, "rpy", t);
  }
  return xyzRpy<double>(xyz, rpy);
}

bool parseJointType(const std::string& t, JointType& out)
{
  if (t == "revolute" || t == "continuous") {
    out = JointType::Revolute;
    return true;
  }
  if (t == "prismatic") {
    out = JointType::Prismatic;
    return true;
  }
  if (t == "fixed") {
    out = JointType::Fixed;
    return true;
  }
  return false;
}

const char* const kSupportedTypes = "expected revolute, continuous, prismatic or fixed";

/// A loop-closing joint read from <loop> or <loop_joint>.
struct LoopElement {
  std::string what;  ///< "loop 'l1'" or "loop_joint 'l1'", for messages
  std::string name;
  JointType type = JointType::Revolute;
  std::string parent;
  std::string child;
  Transform origin = Transform::Identity();        ///< joint frame in the parent link
  Transform child_origin = Transform::Identity();  ///< joint frame in the child link
  Vector3 axis = Vector3::UnitX();
  Vector3 axis2 = Vector3::UnitY();  ///< a universal loop joint's <axis2>
};

const char* const kLoopTypes = "expected revolute, continuous, prismatic, fixed, universal or spherical";

/// The types of a loop element: the tree joints' and the joints of several axes.
bool parseLoopType(const std::string& t, JointType& out)
{
  if (t == "spherical") {
    out = JointType::Spherical;
    return true;
  }
  if (t == "universal") {
    out = JointType::Universal;
    return true;
  }
  return parseJointType(t, out);
}

std::string attributeOrEmpty(const tinyxml2::XMLElement* e, const char* name)
{
  const char* v = e ? e->Attribute(name) : nullptr;
  return v ? std::string(v) : std::string();
}

/// Common part of <loop> and <loop_joint>: name, type, axis.
LoopElement readLoopHead(const std::string& file, const tinyxml2::XMLElement* e)
{
  LoopElement l;
  const std::string kind = e->Name();
  l.name = attributeOrEmpty(e, "name");
  if (l.name.empty())
    fail(file, kind + " (line " + std::to_string(e->GetLineNum()) + "): missing attribute 'name'");
  l.what = kind + " '" + l.name + "'";
  const char* type = e->Attribute("type");
  if (!type) failAt(file, e, l.what + ": missing attribute 'type' (" + kLoopTypes + ")");
  if (!parseLoopType(type, l.type))
    failAt(file, e, l.what + ": unsupported type '" + type + "' (" + kLoopTypes +
                        "): loop closures of this type are not read yet");
  const auto readAxis = [&](const char* tag, Vector3& out) {
    const tinyxml2::XMLElement* a = e->FirstChildElement(tag);
    if (!a) return false;
    const char* xyz = a->Attribute("xyz");
    if (!xyz) failAt(file, a, l.what + ": <" + tag + "> without attribute 'xyz'");
    out = parseVector3(file, l.what + ": " + tag, "xyz", xyz);
    return true;
  };
  const bool has_axis = readAxis("axis", l.axis);
  if (has_axis && l.type == JointType::Spherical)
    failAt(file, e, l.what + ": a spherical joint has no <axis> (it turns about every axis through its origin)");
  const bool has_axis2 = readAxis("axis2", l.axis2);
  if (has_axis2 && l.type != JointType::Universal)
    failAt(file, e, l.what + ": <axis2> is read only for a universal loop joint");
  if (l.type == JointType::Universal && (!has_axis || !has_axis2))
    failAt(file, e, l.what + ": a universal loop joint needs <axis> and <axis2> (its second axis, in the frame after the first rotation)");
  return l;
}

/// The side of a loop element naming a link: <predecessor link>, <link1 link>, ...
std::string readLoopLink(const std::string& file, const LoopElement& l,
                         const tinyxml2::XMLElement* side, const char* side_name,
                         const std::set<std::string>& links)
{
  if (!side) fail(file, l.what + ": missing <" + side_name + ">");
  const std::string link = attributeOrEmpty(side, "link");
  if (link.empty()) fail(file, l.what + ": <" + side_name + "> without attribute 'link'");
  if (!links.count(link)) fail(file, l.what + ": unknown " + side_name + " link '" + link + "'");
  return link;
}

std::vector<LoopElement> readLoops(const std::string& file, const tinyxml2::XMLElement* robot,
                                   const std::set<std::string>& links)
{
  std::vector<LoopElement> loops;
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    const std::string kind = e->Name();
    if (kind == "loop") {
      LoopElement l = readLoopHead(file, e);
      const tinyxml2::XMLElement* pred = e->FirstChildElement("predecessor");
      const tinyxml2::XMLElement* succ = e->FirstChildElement("successor");
      l.parent = readLoopLink(file, l, pred, "predecessor", links);
      l.child = readLoopLink(file, l, succ, "successor", links);
      l.origin = parsePose(file, l.what + ": predecessor origin", pred->FirstChildElement("origin"));
      l.child_origin =
          parsePose(file, l.what + ": successor origin", succ->FirstChildElement("origin"));
      loops.push_back(l);
    } else if (kind == "loop_joint") {
      LoopElement l = readLoopHead(file, e);
      const tinyxml2::XMLElement* l1 = e->FirstChildElement("link1");
      const tinyxml2::XMLElement* l2 = e->FirstChildElement("link2");
      l.parent = readLoopLink(file, l, l1, "link1", links);
      l.child = readLoopLink(file, l, l2, "link2", links);
      l.origin = parsePose(file, l.what + ": link1", l1);
      l.child_origin = parsePose(file, l.what + ": link2", l2);
      loops.push_back(l);
    }
  }
  return loops;
}

Transform toTransform(const urdf::Pose& p)
{
  Transform t = Transform::Identity();
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  t.linear() = Eigen::Quaterniond(w, x, y, z).normalized().toRotationMatrix();
  t.translation() = Vector3(p.position.x, p.position.y, p.position.z);
  return t;
}

/// Link mass properties in the link frame: the inertial origin's xyz is the centre of mass, its
/// rotation turns the tensor into the link frame, I_link = R I R^T.
Inertia toInertia(const urdf::Link& link)
{
  Inertia in;
  if (!link.inertial) return in;
  const urdf::Inertial& u = *link.inertial;
  const Transform o = toTransform(u.origin);
  Matrix3 i;
  i << u.ixx, u.ixy, u.ixz,  //
      u.ixy, u.iyy, u.iyz,   //
      u.ixz, u.iyz, u.izz;
  in.mass = u.mass;
  in.com = o.translation();
  in.inertia = o.linear() * i * o.linear().transpose();
  return in;
}

/// tinyxml2's error in words: "mismatched element: XMLElement name=joint" for its
/// "Error=XML_ERROR_MISMATCHED_ELEMENT ErrorID=14 (0xe) Line number=13: XMLElement name=joint".
std::string xmlErrorText(const tinyxml2::XMLDocument& doc)
{
  std::string what = doc.ErrorName() ? doc.ErrorName() : "error";
  const std::string prefix = "XML_ERROR_";
  if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
  for (char& c : what) c = c == '_' ? ' ' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const std::string full = doc.ErrorStr() ? doc.ErrorStr() : "";
  const std::string marker = "Line number=";
  const auto at = full.find(marker);
  if (at != std::string::npos) {
    const auto colon = full.find(": ", at);
    if (colon != std::string::npos) what += ": " + full.substr(colon + 2);
  }
  return what;
}

/// "link (line 7)" or "joint 'j2'": an element of the URDF for messages.
std::string elementText(const tinyxml2::XMLElement* e)
{
  const char* name = e->Attribute("name");
  if (name && *name) return std::string(e->Name()) + " '" + name + "'";
  return std::string(e->Name()) + " (line " + std::to_string(e->GetLineNum()) + ")";
}

/// Refuses a name attribute with control characters (&#10; in the XML is a newline).
void checkName(const std::string& file, const tinyxml2::XMLElement* e, const char* attribute,
               const std::string& owner)
{
  const char* v = e ? e->Attribute(attribute) : nullptr;
  if (!v) return;
  const std::string defect = detail::nameDefect(v);
  if (!defect.empty()) fail(file, owner + ": " + attribute + ": " + defect);
}

/// The deepest nesting of elements (the root is level 1), walked without recursion; stops early
/// past `limit`.
int elementDepth(const tinyxml2::XMLElement* root, int limit)
{
  int depth = 1, deepest = 1;
  const tinyxml2::XMLElement* e = root;
  while (e) {
    if (const tinyxml2::XMLElement* c = e->FirstChildElement()) {
      e = c;
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
      continue;
    }
    while (e && e != root && !e->NextSiblingElement()) {
      const tinyxml2::XMLNode* parent = e->Parent();
      e = parent ? parent->ToElement() : nullptr;
      --depth;
    }
    if (!e || e == root) break;
    e = e->NextSiblingElement();
  }
  return deepest;
}

/// A finite number, the whole attribute ("1.5", " 2 "), as urdfdom reads inertials.
bool finiteNumber(const char* text, double& x)
{
  char* end = nullptr;
  errno = 0;
  x = std::strtod(text, &end);
  if (end == text) return false;
  while (*end == ' ' || *end == '\t' || *end == '\n' || *end == '\r') ++end;
  return *end == '\0' && errno != ERANGE && std::isfinite(x);
}

/// The numbers of an <inertial>: a <mass value> and the six <inertia> attributes, where given,
/// must be finite numbers. (A <mass> without value, a missing attribute or element, are left to
/// urdfdom, which refuses them cleanly and says so.)
void checkInertial(const std::string& file, const tinyxml2::XMLElement* link)
{
  const tinyxml2::XMLElement* in = link->FirstChildElement("inertial");
  if (!in) return;
  const std::string owner = "link '" + attributeOrEmpty(link, "name") + "': <inertial>";
  if (in->NextSiblingElement("inertial")) fail(file, owner + ": more than one <inertial>");
  double x = 0;
  if (const tinyxml2::XMLElement* m = in->FirstChildElement("mass"))
    if (const char* v = m->Attribute("value"))
      if (!finiteNumber(v, x))
        fail(file, owner + ": <mass> value '" + v + "': expected a finite number");
  if (const tinyxml2::XMLElement* i = in->FirstChildElement("inertia")) {
    for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
      const char* v = i->Attribute(a);
      if (v && !finiteNumber(v, x)) fail(file, owner + ": <inertia> " + a + " '" + v + "': expected a finite number");
    }
  }
  if (const tinyxml2::XMLElement* o = in->FirstChildElement("origin"))
    (void)parsePose(file, owner + ": <origin>", o);
}

/// A cycle of parent links through the <joint>s (each link's one parent joint in
/// `parent_joint_of`, its parent link in `parent_of`): urdfdom would build it and leak it. The
/// message names the links that the cycles cut off from the root and the joints of the first
/// cycle.
void checkParentCycles(const std::string& file, const std::vector<std::string>& link_order,
                       const std::map<std::string, std::string>& parent_joint_of,
                       const std::map<std::string, std::string>& parent_of)
{
  enum State { Unknown, OnWalk, Rooted, Lost };
  std::map<std::string, State> state;
  std::string cycle;  // "joints 'j2', 'j3' form a cycle of parent links ('b' -> 'c' -> 'b')"
  for (const auto& start : link_order) {
    std::vector<std::string> walk;
    std::string l = start;
    State end = Rooted;
    while (true) {
      State& st = state[l];
      if (st == Rooted || st == Lost) {
        end = st;
        break;
      }
      if (st == OnWalk) {
        end = Lost;
        if (cycle.empty()) {
          std::string links = "'" + l + "'", joints;
          for (auto it = std::find(walk.begin(), walk.end(), l); it != walk.end(); ++it) {
            joints += (joints.empty() ? "'" : ", '") + parent_joint_of.at(*it) + "'";
            links += " -> '" + parent_of.at(*it) + "'";
          }
          const bool one = joints.find(',') == std::string::npos;
          cycle = (one ? "joint " : "joints ") + joints + (one ? " forms" : " form") +
                  " a cycle of parent links (" + links + ")";
        }
        break;
      }
      st = OnWalk;
      walk.push_back(l);
      const auto p = parent_of.find(l);
      if (p == parent_of.end()) break;  // a link without a parent joint: a root
      l = p->second;
    }
    for (const auto& w : walk) state[w] = end;
  }
  if (cycle.empty()) return;
  std::string lost, roots;
  int nroots = 0;
  for (const auto& l : link_order) {
    if (state[l] == Lost) lost += (lost.empty() ? "'" : ", '") + l + "'";
    if (!parent_of.count(l)) {
      roots = l;
      ++nroots;
    }
  }
  const std::string tail = ": the <joint>s of a URDF must form a tree; declare a loop-closing joint as <loop>";
  if (nroots == 1)
    fail(file, "not connected to the root link '" + roots + "' through <joint>s: " + lost + " (" + cycle + ")" + tail);
  fail(file, cycle + tail);
}

// ---- Closures and couplings in forms the reader does not read (README "What the URDF reader
// reads, skips and refuses"). A robot whose loop is written in such a form would otherwise be
// read as the open tree of its <joint>s, and run.

std::string lowercase(std::string s)
{
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// "<drake:ball_constraint> 'tip_loop'": an element as written (its name attribute, if any).
std::string tagText(const tinyxml2::XMLElement* e)
{
  const char* name = e->Attribute("name");
  return "<" + std::string(e->Name()) + ">" + (name && *name ? " '" + std::string(name) + "'" : "");
}

/// The words that make an element name look like a loop closure or a coupling.
const char* const kClosureWords[] = {"constraint", "closure", "loop", "coupling", "mimic"};

/// Why element `e` is refused, or "" for an element that does not look like a closure or a
/// coupling, or that the reader reads (<loop> and <loop_joint> children of <robot>). The rule:
/// any element, at any depth, whose name contains one of kClosureWords (case-insensitive), and an
/// SDFormat <joint> directly inside <gazebo>.
std::string closureRefusal(const tinyxml2::XMLElement* e, const tinyxml2::XMLElement* robot)
{
  const std::string name = lowercase(e->Name());
  const tinyxml2::XMLElement* parent = e->Parent() ? e->Parent()->ToElement() : nullptr;
  const std::string parent_name = parent ? std::string(parent->Name()) : std::string();
  const bool top = parent == robot;
  const std::string not_read = tagText(e) + ": loop closures in this form are not read yet";
  if (name == "joint" && lowercase(parent_name) == "gazebo")
    return tagText(e) + " inside <gazebo>: loop closures in this form are not read yet (an SDFormat "
           "joint for Gazebo, beside the URDF's tree; write it as a URDF+ <loop_joint> child of <robot>)";
  const char* word = nullptr;
  for (const char* w : kClosureWords)
    if (name.find(w) != std::string::npos) {
      word = w;
      break;
    }
  if (!word) return "";
  if (top && (name == "loop" || name == "loop_joint")) return "";  // read (readLoops)
  if (name == "loop" || name == "loop_joint")
    return tagText(e) + " inside <" + parent_name + ">: a loop element is read only as a child of <robot>";
  if (name == "mimic" && lowercase(parent_name) == "joint") {
    const std::string joint = attributeOrEmpty(parent, "name");
    const std::string leader = attributeOrEmpty(e, "joint");
    return "joint '" + joint + "': <mimic> is not supported: a coupling (joint '" + joint +
           "' follows joint '" + leader + "'), and couplings are not read yet; drive both joints instead";
  }
  if (name == "drake:ball_constraint")
    return not_read + " (a point constraint: a spherical joint between two bodies; write it as a URDF+ "
                      "<loop_joint>, for a planar loop a revolute one about the loop's normal)";
  if (name == "drake:weld_constraint")
    return not_read + " (a weld between two bodies; write it as a URDF+ <loop_joint type=\"fixed\">)";
  if (name == "constraint" && top)
    return not_read + " (the older URDF+ form; write it as a URDF+ <loop> with the same <predecessor> and "
                      "<successor>, and the type and axis of the closing joint)";
  if (name == "coupling")
    return tagText(e) + ": couplings (a linear relation between joint variables) are not read yet; drive "
                        "the coupled joints instead";
  return tagText(e) + ": looks like a loop closure or a coupling (its name contains '" + word +
         "'), which the reader does not read, so the robot would be read as an open tree; loop closures "
         "are read as URDF+ <loop> and <loop_joint> children of <robot>";
}

/// Refuses the first element below `e`, in document order, that closureRefusal refuses. The
/// nesting depth is bounded (detail::kMaxNestingDepth) before this recursion runs.
void checkClosureForms(const std::string& file, const tinyxml2::XMLElement* e,
                       const tinyxml2::XMLElement* robot)
{
  for (const tinyxml2::XMLElement* c = e->FirstChildElement(); c; c = c->NextSiblingElement()) {
    const std::string why = closureRefusal(c, robot);
    if (!why.empty()) failAt(file, c, why);
    checkClosureForms(file, c, robot);
  }
}

// ---- What the analysis does not use, taken out before urdfdom sees the document: visuals,
// collisions and materials (urdfdom refuses a file for an unnamed <material>), and the <limit>
// attributes effort and velocity (urdfdom requires both). Each defect of these is a warning.

/// urdfdom on `xml`, every message it logs captured into `log` (an exception counts as an error).
urdf::ModelInterfaceSharedPtr runUrdfdom(const std::string& xml, UrdfdomLog& log)
{
  std::lock_guard<std::mutex> lock(urdfdomMutex());
  ScopedCapture capture(log);
  try {
    return urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    log.errors.push_back(e.what());
  }
  return nullptr;
}

std::string printed(const tinyxml2::XMLDocument& doc)
{
  tinyxml2::XMLPrinter printer;
  doc.Print(&printer);
  return printer.CStr();
}

/// What urdfdom says against `e` (a <visual> or <collision> of link `link`, or a top-level
/// <material> when `link` is empty), parsed alone in a robot of its own: its first error, or "".
std::string urdfdomComplaint(const tinyxml2::XMLElement* e, const std::string& link)
{
  tinyxml2::XMLDocument probe;
  tinyxml2::XMLElement* robot = probe.NewElement("robot");
  robot->SetAttribute("name", "probe");
  probe.InsertEndChild(robot);
  tinyxml2::XMLElement* probe_link = probe.NewElement("link");
  probe_link->SetAttribute("name", "probe");
  (link.empty() ? static_cast<tinyxml2::XMLNode*>(robot) : probe_link)->InsertEndChild(e->DeepClone(&probe));
  robot->InsertEndChild(probe_link);
  UrdfdomLog log;
  (void)runUrdfdom(printed(probe), log);
  if (log.errors.empty()) return "";
  std::string what = log.errors.front();
  const std::string placeholder = "[probe]";
  const auto at = what.find(placeholder);
  if (at != std::string::npos) what.replace(at, placeholder.size(), "[" + link + "]");
  return what;
}

/// Removes from the document what the analysis does not use, and fills in the <limit>
/// attributes that urdfdom requires, with one warning per defect: an unnamed or a duplicate
/// <material>, a <visual>, <collision> or <material> that urdfdom refuses, a missing effort or
/// velocity. Everything that places a joint or a mass stays for urdfdom and the checks above.
void relaxForUrdfdom(const std::string& file, tinyxml2::XMLElement* robot)
{
  std::map<std::string, int> material_line;  // top-level material name -> its first line
  tinyxml2::XMLElement* next = nullptr;
  for (tinyxml2::XMLElement* e = robot->FirstChildElement(); e; e = next) {
    next = e->NextSiblingElement();
    const std::string kind = e->Name();
    if (kind == "material") {
      const char* name = e->Attribute("name");
      if (!name) {
        warnAt(file, e, "<material> without a name: skipped; materials are not used by the analysis");
      } else if (!material_line.emplace(name, e->GetLineNum()).second) {
        warnAt(file, e, tagText(e) + " is defined twice (first at line " + std::to_string(material_line[name]) +
                            "): skipped; materials are not used by the analysis");
      } else {
        const std::string why = urdfdomComplaint(e, "");
        if (!why.empty())
          warnAt(file, e, tagText(e) + " is refused by urdfdom (" + why +
                              "): skipped; materials are not used by the analysis");
      }
      robot->DeleteChild(e);
    } else if (kind == "link") {
      const std::string link = attributeOrEmpty(e, "name");
      tinyxml2::XMLElement* next_part = nullptr;
      for (tinyxml2::XMLElement* part = e->FirstChildElement(); part; part = next_part) {
        next_part = part->NextSiblingElement();
        const std::string part_kind = part->Name();
        if (part_kind != "visual" && part_kind != "collision") continue;
        tinyxml2::XMLElement* next_material = nullptr;
        for (tinyxml2::XMLElement* m = part->FirstChildElement("material"); m; m = next_material) {
          next_material = m->NextSiblingElement("material");
          if (m->Attribute("name")) continue;
          warnAt(file, m, "<material> without a name, in a <" + part_kind + "> of link '" + link +
                              "': skipped; materials are not used by the analysis");
          part->DeleteChild(m);
        }
        const std::string why = urdfdomComplaint(part, link);
        if (!why.empty())
          warnAt(file, part, "<" + part_kind + "> of link '" + link + "' is refused by urdfdom (" + why +
                                 "): skipped; " + part_kind + "s are not used by the analysis");
        e->DeleteChild(part);
      }
    } else if (kind == "joint") {
      if (tinyxml2::XMLElement* limit = e->FirstChildElement("limit")) {
        for (const char* attribute : {"effort", "velocity"}) {
          if (limit->Attribute(attribute)) continue;
          warnAt(file, limit, "<limit> of joint '" + attributeOrEmpty(e, "name") + "' has no " + attribute +
                                  "; not used by the analysis");
          limit->SetAttribute(attribute, "0");
        }
      }
    }
  }
}

}  // namespace

ModelBuilder parseUrdfBuilder(const std::string& text, const std::string& urdf_path)
{
  const std::string& file = urdf_path;

  // 1. Well-formedness, with a line number (urdfdom would only say that <robot> is missing).
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) == tinyxml2::XML_ELEMENT_DEPTH_EXCEEDED)
    fail(file, "XML elements nested deeper than " + std::to_string(TINYXML2_MAX_ELEMENT_DEPTH) +
                   " levels (line " + std::to_string(doc.ErrorLineNum()) + "; the nesting-depth limit is " +
                   std::to_string(detail::kMaxNestingDepth) + ")");
  if (doc.Error())
    fail(file, "not well-formed XML" +
                   (doc.ErrorLineNum() > 0 ? " (line " + std::to_string(doc.ErrorLineNum()) + ")"
                                           : std::string()) +
                   ": " + xmlErrorText(doc));
  tinyxml2::XMLElement* robot = doc.RootElement();
  if (!robot || std::string(robot->Name()) != "robot")
    fail(file, "expected a <robot> root element, found <" +
                   std::string(robot ? robot->Name() : "") + ">");
  if (elementDepth(robot, detail::kMaxNestingDepth) > detail::kMaxNestingDepth)
    fail(file, "XML elements nested deeper than " + std::to_string(detail::kMaxNestingDepth) +
                   " levels (the nesting-depth limit)");
  checkName(file, robot, "name", "robot");
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
    checkName(file, e, "name", std::string(e->Name()) + " (line " + std::to_string(e->GetLineNum()) + ")");
    for (const char* side : {"parent", "child", "predecessor", "successor", "link1", "link2"})
      checkName(file, e->FirstChildElement(side), "link", elementText(e) + ": <" + side + ">");
  }
  // Loop closures and couplings written in a form that is not read: refused, never a silent tree.
  checkClosureForms(file, robot, robot);

  // 2. <joint>s as written, in file order: types, and links with two parent joints.
  std::vector<std::string> joint_order;
  std::map<std::string, std::string> parent_joint_of;  // child link -> first joint naming it
  std::map<std::string, std::string> parent_of;        // child link -> that joint's parent link
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement("joint"); e;
       e = e->NextSiblingElement("joint")) {
    const std::string name = attributeOrEmpty(e, "name");
    if (name.empty())
      fail(file, "joint (line " + std::to_string(e->GetLineNum()) + "): missing attribute 'name'");
    const std::string type = attributeOrEmpty(e, "type");
    JointType jt;
    if (!parseJointType(type, jt))
      fail(file, "joint '" + name + "': unsupported type '" + type + "' (" + kSupportedTypes + ")");
    const std::string child = attributeOrEmpty(e->FirstChildElement("child"), "link");
    if (!child.empty()) {
      auto it = parent_joint_of.find(child);
      if (it != parent_joint_of.end())
        fail(file, "link '" + child + "' is the child of joints '" + it->second + "' and '" +
                       name + "': declare the loop-closing one as <loop>");
      parent_joint_of[child] = name;
      const std::string parent = attributeOrEmpty(e->FirstChildElement("parent"), "link");
      if (!parent.empty()) parent_of[child] = parent;
    }
    joint_order.push_back(name);
  }
  std::vector<std::string> link_order;
  for (const tinyxml2::XMLElement* e = robot->FirstChildElement("link"); e;
       e = e->NextSiblingElement("link")) {
    link_order.push_back(attributeOrEmpty(e, "name"));
    checkInertial(file, e);
  }
  if (!link_order.empty() &&
      std::all_of(link_order.begin(), link_order.end(),
                  [&](const std::string& l) { return parent_joint_of.count(l) > 0; }))
    fail(file, "no root link: every link is the child of a <joint>, so a <joint> closes a loop "
               "into the root: declare the loop-closing one as <loop>");
  checkParentCycles(file, link_order, parent_joint_of, parent_of);

  // 3. urdfdom, on the document without what the analysis does not use (warnings for its
  //    defects), every error it logs fatal.
  relaxForUrdfdom(file, robot);
  urdf::ModelInterfaceSharedPtr model;
  {
    UrdfdomLog log;
    model = runUrdfdom(printed(doc), log);
    if (!log.errors.empty() || !model) {
      const std::vector<std::string>& msgs = log.errors.empty() ? log.warnings : log.errors;
      fail(file, "rejected by urdfdom: " +
                     (msgs.empty() ? std::string("no model returned") : joinMessages(msgs)));
    }
  }
  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) fail(file, "no root link");

  ModelBuilder b(root->name);
  b.setName(model->getName());
  try {
    for (const auto& name : link_order) {
      if (name == root->name) continue;
      const urdf::LinkConstSharedPtr l = model->getLink(name);
      if (!l) fail(file, "link '" + name + "': not found by urdfdom");
      b.addLink(name, toInertia(*l));
    }
  } catch (const ModelError& e) {
    fail(file, e.what());
  }
  // The root is the ground: its inertial, if any, never moves and is not needed.

  // 4. Tree joints, parents before children (breadth first from the root, file order among
  //    siblings); a link that the walk never reaches hangs in a cycle of joints off the tree.
  std::map<std::string, std::vector<std::string>> joints_of_parent;
  for (const auto& jn : joint_order) {
    const urdf::JointConstSharedPtr j = model->getJoint(jn);
    if (!j) fail(file, "joint '" + jn + "': not found by urdfdom");
    joints_of_parent[j->parent_link_name].push_back(jn);
  }
  std::vector<std::string> frontier{root->name};
  std::set<std::string> reached{root->name};
  try {
    for (std::size_t f = 0; f < frontier.size(); ++f) {
      for (const auto& jn : joints_of_parent[frontier[f]]) {
        const urdf::Joint& j = *model->getJoint(jn);
        const std::string what = "joint '" + jn + "'";
        JointType type = JointType::Fixed;
        switch (j.type) {
          case urdf::Joint::REVOLUTE:
          case urdf::Joint::CONTINUOUS: type = JointType::Revolute; break;
          case urdf::Joint::PRISMATIC: type = JointType::Prismatic; break;
          case urdf::Joint::FIXED: type = JointType::Fixed; break;
          default: fail(file, what + ": unsupported type (" + kSupportedTypes + ")");
        }
        const Transform origin = toTransform(j.parent_to_joint_origin_transform);
        std::pair<Transform, Transform> placement{origin, Transform::Identity()};
        if (type != JointType::Fixed) {
          const Vector3 axis(j.axis.x, j.axis.y, j.axis.z);
          try {
            placement = originAxisPlacement<double>(origin, axis);
          } catch (const std::invalid_argument& e) {
            fail(file, what + ": " + e.what());
          }
        }
        b.addJoint(jn, type, j.parent_link_name, j.child_link_name, placement.first,
                   placement.second);
        if (reached.insert(j.child_link_name).second) frontier.push_back(j.child_link_name);
      }
    }
  } catch (const ModelError& e) {
    fail(file, e.what());
  }
  std::string lost;
  for (const auto& name : link_order)
    if (!reached.count(name)) lost += (lost.empty() ? "'" : ", '") + name + "'";
  if (!lost.empty())
    fail(file, "not connected to the root link '" + root->name + "' through <joint>s: " + lost);

  // 5. Loop-closing joints, in file order: the cut joints.
  const std::set<std::string> links(link_order.begin(), link_order.end());
  for (const LoopElement& l : readLoops(file, robot, links)) {
    if (l.parent == l.child) fail(file, l.what + ": connects link '" + l.parent + "' to itself");
    std::pair<Transform, Transform> placement{l.origin, l.child_origin.inverse()};
    Vector3 axis2 = Vector3::UnitX();
    if (l.type != JointType::Fixed && l.type != JointType::Spherical) {
      try {
        placement = originAxisPlacement<double>(l.origin, l.axis, l.child_origin);
        if (l.type == JointType::Universal) axis2 = secondAxisInJointFrame<double>(l.axis, l.axis2);
      } catch (const std::invalid_argument& e) {
        fail(file, l.what + ": " + e.what());
      }
    }
    try {
      b.addJoint(l.name, l.type, l.parent, l.child, placement.first, placement.second, axis2);
    } catch (const ModelError& e) {
      fail(file, l.what + ": " + e.what());
    }
  }
  return b;
}

Model loadUrdfModel(const std::string& urdf_path)
{
  const ModelBuilder builder = loadUrdfBuilder(urdf_path);
  try {
    return builder.build();
  } catch (const ModelError& e) {
    throw InputError(urdf_path + ": " + e.what());
  }
}

// The reading of a file and the parsing of its text, apart (the fuzz targets parse text).
ModelBuilder loadUrdfBuilder(const std::string& urdf_path)
{
  return parseUrdfBuilder(detail::readInputFile(urdf_path, "the URDF file"), urdf_path);
}

Model parseUrdfModel(const std::string& urdf_text, const std::string& urdf_path)
{
  const ModelBuilder builder = parseUrdfBuilder(urdf_text, urdf_path);
  try {
    return builder.build();
  } catch (const ModelError& e) {
    throw InputError(urdf_path + ": " + e.what());
  }
}

}  // namespace mixedloop
