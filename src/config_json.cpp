// Run configurations: JSON schema "mlrobot": 1 (DESIGN.md section 4), read strictly. Every error
// is an InputError "FILE: key.path: what"; the model is built through ModelBuilder and the task by
// makeActuation, whose ModelErrors are turned back into the key path of the element they name.
// One function per section of the file, called in parseRunConfig's order.

#include <mixedloop/errors.hpp>
#include <mixedloop/io.hpp>

#include "input_file.hpp"
#include "run_loop.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <initializer_list>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>
#include <tuple>
#include <utility>

namespace mixedloop {
namespace {

using nlohmann::json;

std::string child(const std::string& path, const std::string& key)
{
  return path.empty() ? key : path + "." + key;
}
std::string child(const std::string& path, std::size_t index)
{
  return path + "[" + std::to_string(index) + "]";
}

const char* typeName(const json& v)
{
  switch (v.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

/// Thrown by the tracker to stop the parse of a document nested deeper than kMaxNestingDepth.
struct TooDeep {
  std::string path;
};

/// Tracks where the parser is, to name the key path of a duplicate key or of a number that
/// nlohmann cannot represent (it throws out_of_range.406 for 1e999, with no position), and stops
/// the parse at the nesting-depth limit. Each open array or object keeps only its own key, count
/// and key set: memory is linear in the size and the depth of the document, and a path is built
/// only when a message needs it.
class PathTracker {
 public:
  void startObject() { push(false); }
  void startArray() { push(true); }
  void key(const std::string& key)
  {
    Frame& f = frames_.back();
    if (!f.keys.insert(key).second && duplicate_.empty()) duplicate_ = currentPath(&key);
    f.key = key;
  }
  void end()
  {
    frames_.pop_back();
    valueDone();
  }
  void valueDone()
  {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().count;
  }

  /// The key path of the value being parsed now.
  std::string currentPath() const { return currentPath(nullptr); }
  const std::string& duplicate() const { return duplicate_; }

 private:
  struct Frame {
    bool is_array = false;
    std::string key;
    std::size_t count = 0;
    std::set<std::string> keys;
  };
  std::vector<Frame> frames_;
  std::string duplicate_;

  /// The path of the current value, or with `key` of the innermost object instead of its last.
  std::string currentPath(const std::string* key) const
  {
    std::string path;
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      if (f.is_array)
        path = child(path, f.count);
      else
        path = child(path, (key && i + 1 == frames_.size()) ? *key : f.key);
    }
    return path;
  }
  void push(bool is_array)
  {
    if (frames_.size() >= static_cast<std::size_t>(detail::kMaxNestingDepth)) throw TooDeep{currentPath()};
    Frame f;
    f.is_array = is_array;
    frames_.push_back(std::move(f));
  }
};

/// nlohmann's DOM builder with the tracker beside it. (Not json::parse with a callback: its
/// callback parser scans the enclosing array at every object's end, quadratic in the number of
/// objects: 1e5 points took minutes.)
class TrackingSax {
 public:
  using DomParser = nlohmann::detail::json_sax_dom_parser<json>;
  TrackingSax(json& doc, PathTracker& tracker) : dom_(doc, true), tracker_(tracker) {}

  bool null() { return scalar(dom_.null()); }
  bool boolean(bool v) { return scalar(dom_.boolean(v)); }
  bool number_integer(json::number_integer_t v) { return scalar(dom_.number_integer(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return scalar(dom_.number_unsigned(v)); }
  bool number_float(json::number_float_t v, const std::string& s) { return scalar(dom_.number_float(v, s)); }
  bool string(std::string& v) { return scalar(dom_.string(v)); }
  bool binary(json::binary_t& v) { return scalar(dom_.binary(v)); }
  bool start_object(std::size_t n)
  {
    tracker_.startObject();
    return dom_.start_object(n);
  }
  bool key(std::string& k)
  {
    tracker_.key(k);
    return dom_.key(k);
  }
  bool end_object()
  {
    tracker_.end();
    return dom_.end_object();
  }
  bool start_array(std::size_t n)
  {
    tracker_.startArray();
    return dom_.start_array(n);
  }
  bool end_array()
  {
    tracker_.end();
    return dom_.end_array();
  }
  template <class Exception> bool parse_error(std::size_t pos, const std::string& token, const Exception& e)
  {
    return dom_.parse_error(pos, token, e);  // throws e
  }

 private:
  bool scalar(bool ok)
  {
    tracker_.valueDone();
    return ok;
  }
  DomParser dom_;
  PathTracker& tracker_;
};

/// The reader of one file: every error names the file and the key path.
class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  /// Control characters of the path and the message (a key or a name quoted in it) are written
  /// as \xNN: a message is one line, and nothing in a file can forge another.
  [[noreturn]] void fail(const std::string& path, const std::string& what) const
  {
    throw InputError(file_ + ": " +
                     (path.empty() ? detail::printableName(what)
                                   : detail::printableName(path) + ": " + detail::printableName(what)));
  }

  void expectObject(const json& v, const std::string& path) const
  {
    if (!v.is_object()) fail(path, std::string("expected an object, got ") + typeName(v));
  }
  void expectArray(const json& v, const std::string& path) const
  {
    if (!v.is_array()) fail(path, std::string("expected an array, got ") + typeName(v));
  }

  /// Every key of `v` must be one of `allowed`.
  void checkKeys(const json& v, const std::string& path,
                 std::initializer_list<const char*> allowed) const
  {
    expectObject(v, path);
    for (auto it = v.begin(); it != v.end(); ++it) {
      bool ok = false;
      for (const char* a : allowed) ok = ok || it.key() == a;
      if (!ok) {
        std::string list;
        for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
        fail(child(path, it.key()), "unknown key (expected one of: " + list + ")");
      }
    }
  }

  const json* find(const json& obj, const char* key) const
  {
    const auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }
  const json& require(const json& obj, const char* key, const std::string& path) const
  {
    const json* v = find(obj, key);
    if (!v) fail(path, std::string("missing required key '") + key + "'");
    return *v;
  }

  double number(const json& v, const std::string& path) const
  {
    if (!v.is_number()) fail(path, std::string("expected a number, got ") + typeName(v));
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(path, "number is not finite");
    return x;
  }
  double number(const json& obj, const char* key, const std::string& path, double dflt) const
  {
    const json* v = find(obj, key);
    return v ? number(*v, child(path, key)) : dflt;
  }
  long long integer(const json& v, const std::string& path) const
  {
    if (v.is_number_unsigned() && v.get<unsigned long long>() > 1000000000000ULL)
      fail(path, "integer out of range: " + v.dump());
    if (v.is_number_integer()) return v.get<long long>();  // signed and unsigned
    if (v.is_number_float()) fail(path, "expected an integer, got " + v.dump());
    fail(path, std::string("expected an integer, got ") + typeName(v));
  }
  std::string string(const json& v, const std::string& path) const
  {
    if (!v.is_string()) fail(path, std::string("expected a string, got ") + typeName(v));
    return v.get<std::string>();
  }
  std::string string(const json& obj, const char* key, const std::string& path,
                     const std::string& dflt) const
  {
    const json* v = find(obj, key);
    return v ? string(*v, child(path, key)) : dflt;
  }
  /// A required, non-empty name of printable characters.
  std::string name(const json& obj, const char* key, const std::string& path) const
  {
    const std::string p = child(path, key);
    std::string s = string(require(obj, key, path), p);
    if (s.empty()) fail(p, "name is empty");
    printable(s, p);
    return s;
  }
  /// Refuses NUL and control characters (a NUL would cut a path or a message, a newline would
  /// start a line of its own in the tables and on stderr).
  void printable(const std::string& s, const std::string& path, const char* noun = "name") const
  {
    const std::string defect = detail::nameDefect(s, noun);
    if (!defect.empty()) fail(path, defect);
  }
  template <int N> Eigen::Matrix<double, N, 1> vector(const json& v, const std::string& path) const
  {
    if (!v.is_array() || v.size() != static_cast<std::size_t>(N)) {
      const std::string got = v.is_array() ? "an array of " + std::to_string(v.size())
                                           : std::string(typeName(v));
      fail(path, "expected an array of " + std::to_string(N) + " numbers, got " + got);
    }
    Eigen::Matrix<double, N, 1> x;
    for (int i = 0; i < N; ++i)
      x[i] = number(v[static_cast<std::size_t>(i)], child(path, static_cast<std::size_t>(i)));
    return x;
  }
  Vector3 vector3(const json& obj, const char* key, const std::string& path,
                  const Vector3& dflt = Vector3::Zero()) const
  {
    const json* v = find(obj, key);
    return v ? vector<3>(*v, child(path, key)) : dflt;
  }
  /// The optional free-text note that data files may carry.
  void description(const json& obj, const std::string& path) const
  {
    if (const json* v = find(obj, "description")) string(*v, child(path, "description"));
  }

  const std::string& file() const { return file_; }

 private:
  std::string file_;
};


TransformTpl<double> readOrigin(const Reader& r, const json& obj, const char* key,
                                const std::string& path, double to_rad)
{
  const json* v = r.find(obj, key);
  if (!v) return TransformTpl<double>::Identity();
  const std::string p = child(path, key);
  r.checkKeys(*v, p, {"xyz", "rpy"});
  const Vector3 xyz = r.vector3(*v, "xyz", p);
  const Vector3 rpy = r.vector3(*v, "rpy", p) * to_rad;
  return xyzRpy<double>(xyz, rpy);
}

JointType readJointType(const Reader& r, const json& v, const std::string& path)
{
  const std::string t = r.string(v, path);
  if (t == "revolute") return JointType::Revolute;
  if (t == "prismatic") return JointType::Prismatic;
  if (t == "cylindrical") return JointType::Cylindrical;
  if (t == "fixed") return JointType::Fixed;
  if (t == "universal") return JointType::Universal;
  if (t == "spherical") return JointType::Spherical;
  r.fail(path, "unknown joint type '" + t +
                   "' (expected revolute, prismatic, cylindrical, universal, spherical or fixed)");
}

Inertia readInertia(const Reader& r, const json& link, const std::string& path)
{
  Inertia in;
  in.mass = r.number(link, "mass", path, 0.0);
  in.com = r.vector3(link, "com", path);
  if (const json* v = r.find(link, "inertia")) {
    const std::string p = child(path, "inertia");
    r.checkKeys(*v, p, {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"});
    const double ixx = r.number(*v, "ixx", p, 0.0), iyy = r.number(*v, "iyy", p, 0.0),
                 izz = r.number(*v, "izz", p, 0.0), ixy = r.number(*v, "ixy", p, 0.0),
                 ixz = r.number(*v, "ixz", p, 0.0), iyz = r.number(*v, "iyz", p, 0.0);
    // The entries of the tensor about the centre of mass (ixy is the (x, y) entry), as in URDF.
    in.inertia << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  }
  return in;
}

/// A motion value of a driven joint, one entry per variable (the rest zero): a number for a
/// joint of one variable, an array in variable order otherwise ([theta, s] cylindrical,
/// [theta1, theta2] universal, [rx, ry, rz] spherical). Angles are multiplied by `angle`.
Vector3 readMotionValue(const Reader& r, const json& v, const std::string& path, const Model& m,
                        const JointTpl<double>& jt, double angle)
{
  Vector3 x = Vector3::Zero();
  const int n = jt.nq();
  if (n > 1) {
    std::string names;
    for (int var = jt.var_first; var < jt.varEnd(); ++var)
      names += std::string(names.empty() ? "" : ", ") + variableName(jt.type, m.variables[static_cast<std::size_t>(var)]);
    const std::string what = " [" + names + "] for a " + toString(jt.type) + " joint, got ";
    if (!v.is_array()) r.fail(path, "expected a " + std::to_string(n) + "-element array" + what + typeName(v));
    if (v.size() != static_cast<std::size_t>(n))
      r.fail(path, "expected an array of " + std::to_string(n) + " numbers" + what + "an array of " + std::to_string(v.size()));
    for (int k = 0; k < n; ++k) x[k] = r.number(v[static_cast<std::size_t>(k)], child(path, static_cast<std::size_t>(k)));
  } else {
    x[0] = r.number(v, path);
  }
  for (int k = 0; k < n; ++k)
    if (isAngle(m.variables[static_cast<std::size_t>(jt.var_first + k)].kind)) x[k] *= angle;
  return x;
}

/// Turns a ModelError from the builder or the task into the key path of the element it names.
[[noreturn]] void rethrowModelError(const Reader& r, const ModelError& e, bool inline_robot)
{
  const int i = e.index();
  std::string path;
  if (i >= 0) {
    switch (e.entity()) {
      case Entity::Link:
        if (inline_robot) path = child("links", static_cast<std::size_t>(i));
        break;
      case Entity::Joint:
        if (inline_robot) path = child("joints", static_cast<std::size_t>(i));
        break;
      case Entity::Point: path = child("points", static_cast<std::size_t>(i)); break;
      case Entity::Load: path = child("loads", static_cast<std::size_t>(i)); break;
      case Entity::Driven: path = child("motion.driven", static_cast<std::size_t>(i)); break;
      case Entity::Model:
      case Entity::Loop: break;
    }
  }
  if (!inline_robot && path.empty()) path = "robot";
  r.fail(path, e.what());
}

/// Parses the text with the key-path tracker: malformed JSON, duplicate keys and numbers out of
/// the range of a double are errors naming where they are.
json parseDocument(const Reader& r, const std::string& json_text)
{
  json doc;
  PathTracker tracker;
  try {
    TrackingSax sax(doc, tracker);
    json::sax_parse(json_text, &sax);
  } catch (const TooDeep& e) {
    r.fail(e.path, "arrays and objects nested deeper than " + std::to_string(detail::kMaxNestingDepth) +
                       " levels (the nesting-depth limit)");
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    const std::string prefix = "parse error at ";
    const auto at = what.find(prefix);
    if (at != std::string::npos) what = what.substr(at + prefix.size());
    r.fail("", "malformed JSON: " + what);
  } catch (const json::out_of_range& e) {
    // nlohmann refuses numbers outside the range of a double (1e999) while lexing them.
    std::string what = e.what();
    const auto at = what.find("] ");
    if (at != std::string::npos) what = what.substr(at + 2);
    r.fail(tracker.currentPath(), "number is not finite: " + what);
  }
  if (!tracker.duplicate().empty()) r.fail(tracker.duplicate(), "duplicate key");
  return doc;
}

Units readUnits(const Reader& r, const json& doc, bool urdf_robot)
{
  Units units;
  const json* u = r.find(doc, "units");
  if (!u) return units;
  r.checkKeys(*u, "units", {"length", "angle"});
  units.length = r.string(*u, "length", "units", "m");
  if (units.length.empty()) r.fail("units.length", "length unit is empty");
  r.printable(units.length, "units.length", "unit");
  if (const json* a = r.find(*u, "angle")) {
    const std::string s = r.string(*a, "units.angle");
    if (s == "deg")
      units.angle = AngleUnit::Degree;
    else if (s == "rad")
      units.angle = AngleUnit::Radian;
    else
      r.fail("units.angle", "unknown angle unit '" + s + "' (expected \"deg\" or \"rad\")");
  }
  if (urdf_robot && units.length != "m")
    r.fail("units.length", "a URDF robot is in meters: units.length must be \"m\" or absent, got '" +
                               units.length + "'");
  return units;
}

/// The placement of an inline joint: "dh" or "origin" / "axis" / "child_origin" (and "axis2" of
/// a universal joint, returned in the frame of pre). Universal and spherical joints take the
/// origin / axis form only (DH is a one-axis convention); a spherical joint has no axis.
struct InlinePlacement {
  Transform pre, post;
  Vector3 axis2 = Vector3::UnitX();
};

InlinePlacement readPlacement(const Reader& r, const json& j, const std::string& p, JointType type,
                              double to_rad)
{
  const json* dh = r.find(j, "dh");
  const bool origin_axis = r.find(j, "origin") || r.find(j, "axis") || r.find(j, "child_origin");
  const bool multi_axis = type == JointType::Universal || type == JointType::Spherical;
  if (dh && multi_axis)
    r.fail(child(p, "dh"), std::string("a ") + toString(type) +
                               " joint is given by \"origin\" (and \"axis\"), not \"dh\": the Denavit-Hartenberg form places one axis");
  if (dh && origin_axis)
    r.fail(p, "give the placement either as \"dh\" or as \"origin\"/\"axis\", not both");
  if (!dh && !origin_axis && !multi_axis)
    r.fail(p, "missing placement: give \"dh\" {a, alpha, theta, s} or \"origin\" and \"axis\"");
  if (type == JointType::Spherical && r.find(j, "axis"))
    r.fail(child(p, "axis"), "a spherical joint has no axis (its rotation is about every axis through its origin)");
  if (r.find(j, "axis2") && type != JointType::Universal)
    r.fail(child(p, "axis2"), "only a universal joint has a second axis");
  if (type == JointType::Universal && !r.find(j, "axis2"))
    r.fail(p, "a universal joint needs \"axis2\", its second axis (in the frame after the first rotation)");
  InlinePlacement out;
  if (dh) {
    const std::string q = child(p, "dh");
    r.checkKeys(*dh, q, {"a", "alpha", "theta", "s"});
    std::tie(out.pre, out.post) =
        dhPlacement<double>(r.number(*dh, "a", q, 0.0), r.number(*dh, "alpha", q, 0.0) * to_rad,
                            r.number(*dh, "theta", q, 0.0) * to_rad, r.number(*dh, "s", q, 0.0));
    return out;
  }
  const Transform origin = readOrigin(r, j, "origin", p, to_rad);
  const Transform child_origin = readOrigin(r, j, "child_origin", p, to_rad);
  const Vector3 axis = type == JointType::Spherical ? Vector3(Vector3::UnitZ()) : r.vector3(j, "axis", p, Vector3::UnitX());
  if (!(axis.norm() > 0.0)) r.fail(child(p, "axis"), "axis is zero");
  try {
    std::tie(out.pre, out.post) = originAxisPlacement<double>(origin, axis, child_origin);
  } catch (const std::invalid_argument& e) {
    r.fail(child(p, "axis"), e.what());
  }
  if (type == JointType::Universal) {
    const Vector3 axis2 = r.vector3(j, "axis2", p);
    if (!(axis2.norm() > 0.0)) r.fail(child(p, "axis2"), "axis2 is zero");
    out.axis2 = secondAxisInJointFrame<double>(axis, axis2);
    if (!(Vector3::UnitZ().cross(out.axis2.normalized()).norm() >= 1e-6))
      r.fail(child(p, "axis2"), "axis2 is parallel to axis: the two axes of a universal joint must cross at an angle");
  }
  return out;
}

/// The inline robot: "links" and "joints".
void readInlineRobot(const Reader& r, const json& doc, double to_rad, ModelBuilder& builder)
{
  const json& links = r.require(doc, "links", "");
  const json& joints = r.require(doc, "joints", "");
  r.expectArray(links, "links");
  r.expectArray(joints, "joints");
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::string p = child("links", i);
    const json& l = links[i];
    r.checkKeys(l, p, {"name", "description", "mass", "com", "inertia"});
    r.description(l, p);
    const std::string name = r.name(l, "name", p);
    builder.addLink(name, readInertia(r, l, p));
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const std::string p = child("joints", i);
    const json& j = joints[i];
    r.checkKeys(j, p, {"name", "description", "type", "parent", "child", "dh", "origin", "axis",
                       "axis2", "child_origin"});
    r.description(j, p);
    const std::string name = r.name(j, "name", p);
    const JointType type = readJointType(r, r.require(j, "type", p), child(p, "type"));
    const std::string parent = r.name(j, "parent", p);
    const std::string child_link = r.name(j, "child", p);
    const InlinePlacement placement = readPlacement(r, j, p, type, to_rad);
    builder.addJoint(name, type, parent, child_link, placement.pre, placement.post, placement.axis2);
  }
}

/// The robot, inline or from the URDF that "robot" names (relative to `base_dir`), built.
Model readRobot(const Reader& r, const json& doc, const std::string& base_dir, double to_rad,
                const std::string& name)
{
  const json* robot = r.find(doc, "robot");
  const bool inline_robot = robot == nullptr;
  ModelBuilder builder;
  try {
    if (inline_robot) {
      readInlineRobot(r, doc, to_rad, builder);
    } else {
      if (r.find(doc, "links") || r.find(doc, "joints"))
        r.fail(r.find(doc, "links") ? "links" : "joints",
               "give the robot either as \"robot\" (a URDF) or as \"links\" and \"joints\", not both");
      const std::string urdf = r.string(*robot, "robot");
      if (urdf.empty()) r.fail("robot", "path is empty");
      r.printable(urdf, "robot", "path");
      std::filesystem::path p(urdf);
      if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
      builder = loadUrdfBuilder(p.string());
    }
    if (const json* g = r.find(doc, "gravity")) builder.setGravity(r.vector<3>(*g, "gravity"));
    if (!name.empty()) builder.setName(name);
    return builder.build();
  } catch (const ModelError& e) {
    rethrowModelError(r, e, inline_robot);
  }
}

/// Names to indices in a hash map, built once per section: Model::findLink and findJoint compare
/// with every name, which made a section of n entries on a model of m names take n m steps.
class NameIndex {
 public:
  template <typename V> explicit NameIndex(const V& entities)
  {
    index_.reserve(entities.size());
    for (std::size_t i = 0; i < entities.size(); ++i) index_.emplace(entities[i].name, static_cast<int>(i));
  }
  /// The first entity of that name (as findLink / findJoint), or -1.
  int find(const std::string& name) const
  {
    const auto it = index_.find(name);
    return it == index_.end() ? -1 : it->second;
  }

 private:
  std::unordered_map<std::string, int> index_;
};

/// A link named in "points" or "loads": in a URDF robot "ground" also names the root link.
int findLink(const NameIndex& links, const std::string& name, bool inline_robot)
{
  const int l = links.find(name);
  return (l < 0 && !inline_robot && name == "ground") ? 0 : l;
}

std::vector<Point> readPoints(const Reader& r, const json& doc, const Model& m, bool inline_robot)
{
  std::vector<Point> points;
  const json* pts = r.find(doc, "points");
  if (!pts) return points;
  r.expectArray(*pts, "points");
  const NameIndex links(m.links);
  for (std::size_t i = 0; i < pts->size(); ++i) {
    const std::string p = child("points", i);
    const json& pt = (*pts)[i];
    r.checkKeys(pt, p, {"name", "link", "position", "description"});
    r.description(pt, p);
    Point point;
    point.name = r.name(pt, "name", p);
    const std::string link = r.name(pt, "link", p);
    point.link = findLink(links, link, inline_robot);
    if (point.link < 0) r.fail(p, "point '" + point.name + "': unknown link '" + link + "'");
    point.position = r.vector3(pt, "position", p);
    points.push_back(point);
  }
  return points;
}

std::vector<Load> readLoads(const Reader& r, const json& doc, const Model& m, bool inline_robot)
{
  std::vector<Load> loads;
  const json* lds = r.find(doc, "loads");
  if (!lds) return loads;
  r.expectArray(*lds, "loads");
  const NameIndex links(m.links);
  for (std::size_t i = 0; i < lds->size(); ++i) {
    const std::string p = child("loads", i);
    const json& ld = (*lds)[i];
    r.checkKeys(ld, p, {"link", "point", "force", "moment", "frame", "description"});
    r.description(ld, p);
    const std::string link = r.name(ld, "link", p);
    const std::string frame = r.string(ld, "frame", p, "base");
    if (frame != "base" && frame != "link")
      r.fail(child(p, "frame"), "unknown frame '" + frame + "' (expected \"base\" or \"link\")");
    Load load;
    load.link = findLink(links, link, inline_robot);
    if (load.link < 0) r.fail(p, "unknown link '" + link + "'");
    load.point = r.vector3(ld, "point", p);
    load.force = r.vector3(ld, "force", p);
    load.moment = r.vector3(ld, "moment", p);
    load.in_link_frame = frame == "link";
    loads.push_back(load);
  }
  return loads;
}

int readSteps(const Reader& r, const json& motion)
{
  const long long steps = r.integer(r.require(motion, "steps", "motion"), "motion.steps");
  if (steps < 1) r.fail("motion.steps", "expected at least 1 step, got " + std::to_string(steps));
  if (steps > 100000000) r.fail("motion.steps", "too many steps: " + std::to_string(steps));
  return static_cast<int>(steps);
}

/// "motion.driven": the task (which joints are driven) and the motion of every driven variable.
void readDriven(const Reader& r, const json& motion, bool inline_robot, double to_rad, bool timed, RunConfig& cfg)
{
  const Model& m = cfg.model;
  const json& driven = r.require(motion, "driven", "motion");
  r.expectArray(driven, "motion.driven");
  std::vector<std::string> joints;
  for (std::size_t i = 0; i < driven.size(); ++i) {
    const std::string p = child("motion.driven", i);
    const json& d = driven[i];
    if (timed) {
      for (const char* k : {"position", "increment", "velocity", "acceleration"})
        if (r.find(d, k))
          r.fail(child(p, k), "motion.trajectory gives the driven motion: a driven entry names its joint only");
      r.checkKeys(d, p, {"joint", "description"});
    } else {
      r.checkKeys(d, p, {"joint", "position", "increment", "velocity", "acceleration", "description"});
    }
    r.description(d, p);
    joints.push_back(r.name(d, "joint", p));
  }
  try {
    cfg.actuation = makeActuation(m, joints);
  } catch (const ModelError& e) {
    rethrowModelError(r, e, inline_robot);
  }
  const NameIndex joint_index(m.joints);
  for (std::size_t i = 0; i < driven.size(); ++i) {
    const std::string p = child("motion.driven", i);
    const json& d = driven[i];
    const auto& jt = m.joints[static_cast<std::size_t>(joint_index.find(joints[i]))];
    if (timed) {
      if (jt.nq() != 1)
        r.fail(child(p, "joint"), "joint '" + jt.name + "' is " + toString(jt.type) +
                                      ": motion.trajectory drives joints of one variable");
      cfg.motion.push_back(DrivenMotion{jt.var_first, 0.0, 0.0, 0.0, 0.0});  // the trajectory gives the values
      continue;
    }
    const Vector3 zero = Vector3::Zero();
    auto value = [&](const char* key, double angle) {
      const json* v = r.find(d, key);
      return v ? readMotionValue(r, *v, child(p, key), m, jt, angle) : zero;
    };
    const Vector3 position = readMotionValue(r, r.require(d, "position", p), child(p, "position"), m, jt, to_rad);
    const Vector3 increment = value("increment", to_rad);
    // As given, for the joints table (a driven angle is written in units.angle as the file has it).
    const Vector3 position_given = readMotionValue(r, r.require(d, "position", p), child(p, "position"), m, jt, 1.0);
    const Vector3 increment_given = value("increment", 1.0);
    const Vector3 velocity = value("velocity", 1.0);  // rates are always rad/s or length/s
    const Vector3 acceleration = value("acceleration", 1.0);
    for (int k = 0; k < jt.nq(); ++k) {
      const int var = jt.var_first + k;
      cfg.motion.push_back(DrivenMotion{var, position[k], increment[k], velocity[k], acceleration[k]});
      cfg.motion_in_units.push_back(
          DrivenMotion{var, position_given[k], increment_given[k], velocity[k], acceleration[k]});
    }
  }
}

/// "motion.estimates": step-1 estimates of the unknowns, into cfg.q_start.
void readEstimates(const Reader& r, const json& motion, double to_rad, RunConfig& cfg)
{
  const Model& m = cfg.model;
  cfg.q_start = VectorX::Zero(m.nv());
  cfg.estimated.assign(static_cast<std::size_t>(m.nv()), 0);
  const json* est = r.find(motion, "estimates");
  if (!est) return;
  r.expectObject(*est, "motion.estimates");
  const NameIndex joint_index(m.joints);
  for (auto it = est->begin(); it != est->end(); ++it) {
    const std::string p = child("motion.estimates", it.key());
    const int j = joint_index.find(it.key());
    if (j < 0) r.fail(p, "unknown joint '" + it.key() + "'");
    const auto& jt = m.joints[static_cast<std::size_t>(j)];
    if (jt.type == JointType::Fixed)
      r.fail(p, "joint '" + jt.name + "' is fixed: estimates are for the unknown loop joints");
    if (jt.nq() > 0 && cfg.actuation.isDriven(jt.var_first))
      r.fail(p, "joint '" + jt.name + "' is driven: estimates are for the unknown loop joints");
    const Vector3 x = readMotionValue(r, it.value(), p, m, jt, to_rad);
    for (int k = 0; k < jt.nq(); ++k) {
      cfg.q_start[jt.var_first + k] = x[k];
      cfg.estimated[static_cast<std::size_t>(jt.var_first + k)] = 1;
    }
  }
}

/// "motion.assembly": a branch number (1-based, as `mlrobot check` lists them) or "nearest".
/// Whether that branch exists is known only after the search (checkStart, the run).
void readAssembly(const Reader& r, const json& motion, RunConfig& cfg)
{
  const json* a = r.find(motion, "assembly");
  if (!a) return;
  if (a->is_string()) {
    if (a->get<std::string>() != "nearest")
      r.fail("motion.assembly", "unknown value '" + a->get<std::string>() +
                                    "' (expected \"nearest\" or a branch number from 1, as mlrobot check lists them)");
    cfg.assembly.mode = RunConfig::Assembly::Mode::Nearest;
    return;
  }
  if (!a->is_number())
    r.fail("motion.assembly", std::string("expected a branch number from 1 or \"nearest\", got ") + typeName(*a));
  const long long b = r.integer(*a, "motion.assembly");
  if (b < 1 || b > 1000000)
    r.fail("motion.assembly", "branch " + std::to_string(b) + ": branches are numbered from 1 (as mlrobot check lists them)");
  cfg.assembly.mode = RunConfig::Assembly::Mode::Branch;
  cfg.assembly.branch = static_cast<int>(b);
}

void readOutput(const Reader& r, const json& doc, RunConfig& cfg)
{
  const json* o = r.find(doc, "output");
  if (!o) return;
  r.checkKeys(*o, "output", {"directory", "frame", "tables", "every", "format"});
  cfg.output_directory = r.string(*o, "directory", "output", "out");
  if (cfg.output_directory.empty()) r.fail("output.directory", "directory is empty");
  r.printable(cfg.output_directory, "output.directory", "path");
  const std::string frame = r.string(*o, "frame", "output", "base");
  if (frame == "base")
    cfg.output_frame = OutputFrame::Base;
  else if (frame == "link")
    cfg.output_frame = OutputFrame::Link;
  else
    r.fail("output.frame", "unknown frame '" + frame + "' (expected \"base\" or \"link\")");
  const std::string format = r.string(*o, "format", "output", "csv");
  if (format == "csv")
    cfg.output_format = OutputFormat::Csv;
  else if (format == "npy")
    cfg.output_format = OutputFormat::Npy;
  else
    r.fail("output.format", "unknown format '" + format + "' (expected \"csv\" or \"npy\")");
  if (const json* tables = r.find(*o, "tables")) {
    r.expectArray(*tables, "output.tables");
    if (tables->empty()) r.fail("output.tables", "no table named (leave the key out to write all)");
    for (std::size_t i = 0; i < tables->size(); ++i) {
      const std::string p = child("output.tables", i);
      const json& t = (*tables)[i];
      if (!t.is_string()) r.fail(p, std::string("expected a table name, got ") + typeName(t));
      Table table = Table::Count;
      try {
        table = tableFromName(t.get<std::string>());
      } catch (const InputError& e) {
        r.fail(p, e.what());
      }
      if (std::find(cfg.output_tables.begin(), cfg.output_tables.end(), table) != cfg.output_tables.end())
        r.fail(p, "table '" + t.get<std::string>() + "' is named twice");
      cfg.output_tables.push_back(table);
    }
  }
  if (const json* every = r.find(*o, "every")) {
    const long long n = r.integer(*every, "output.every");
    if (n < 1 || n > 100000000)
      r.fail("output.every", "expected an integer from 1 to 100000000, got " + std::to_string(n));
    cfg.output_every = static_cast<int>(n);
  }
}

/// A number as a message shows it ("0.001", "1e+300").
std::string shortNumber(double x)
{
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

/// The CSV form of motion.trajectory: a `time` column, then one column per driven joint (named by
/// the joint), one row per sample; every field a finite number, times strictly increasing.
std::vector<PiecewisePolynomial> readTrajectoryCsv(const Reader& r, const std::string& key, const std::string& file,
                                                   const std::vector<std::string>& joints)
{
  std::string text;
  try {
    text = detail::readInputFile(file, "the trajectory file");
  } catch (const InputError& e) {
    r.fail(key, e.what());
  }
  auto where = [&](std::size_t line) { return key + ": " + file + ": line " + std::to_string(line); };
  std::vector<std::vector<std::string>> rows;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    start = end + 1;
    if (line.empty()) continue;
    std::vector<std::string> fields;
    std::size_t f = 0;
    while (true) {
      const std::size_t comma = line.find(',', f);
      std::string field = line.substr(f, comma == std::string::npos ? std::string::npos : comma - f);
      const auto a = field.find_first_not_of(" \t"), b = field.find_last_not_of(" \t");
      fields.push_back(a == std::string::npos ? std::string() : field.substr(a, b - a + 1));
      if (comma == std::string::npos) break;
      f = comma + 1;
    }
    rows.push_back(std::move(fields));
  }
  if (rows.empty()) r.fail(key, file + ": the file is empty (expected a header `time,JOINT,...` and samples)");
  const std::vector<std::string>& header = rows[0];
  if (header[0] != "time") r.fail(key, where(1) + ": the first column must be `time`, got '" + header[0] + "'");
  std::vector<int> column_of(joints.size(), -1);
  for (std::size_t c = 1; c < header.size(); ++c) {
    const auto it = std::find(joints.begin(), joints.end(), header[c]);
    if (it == joints.end())
      r.fail(key, where(1) + ": column '" + header[c] + "' is not a driven joint (motion.driven)");
    auto& col = column_of[static_cast<std::size_t>(it - joints.begin())];
    if (col >= 0) r.fail(key, where(1) + ": column '" + header[c] + "' is given twice");
    col = static_cast<int>(c);
  }
  for (std::size_t j = 0; j < joints.size(); ++j)
    if (column_of[j] < 0) r.fail(key, where(1) + ": no column for the driven joint '" + joints[j] + "'");
  if (rows.size() < 3) r.fail(key, file + ": at least two samples are needed, got " + std::to_string(rows.size() - 1));
  std::vector<double> times;
  std::vector<std::vector<double>> values(joints.size());
  for (std::size_t i = 1; i < rows.size(); ++i) {
    if (rows[i].size() != header.size())
      r.fail(key, where(i + 1) + ": " + std::to_string(rows[i].size()) + " fields, the header has " +
                      std::to_string(header.size()));
    auto number = [&](std::size_t c) {
      const std::string& field = rows[i][c];
      char* end = nullptr;
      const double x = std::strtod(field.c_str(), &end);
      if (field.empty() || end != field.c_str() + field.size() || !std::isfinite(x))
        r.fail(key, where(i + 1) + ", column '" + header[c] + "': '" + field + "' is not a finite number");
      return x;
    };
    times.push_back(number(0));
    if (times.size() > 1 && !(times.back() > times[times.size() - 2]))
      r.fail(key, where(i + 1) + ": times must increase (" + rows[i][0] + " after " + rows[i - 1][0] + ")");
    for (std::size_t j = 0; j < joints.size(); ++j) values[j].push_back(number(static_cast<std::size_t>(column_of[j])));
  }
  std::vector<PiecewisePolynomial> out;
  for (std::size_t j = 0; j < joints.size(); ++j) out.push_back(naturalCubicSpline(times, values[j]));
  return out;
}

/// The segment form of motion.trajectory: {JOINT: [{"duration": T, "polynomial": [c0, c1, ...]}, ...]},
/// each segment's polynomial in the time since its start; consecutive segments must meet.
PiecewisePolynomial readTrajectorySegments(const Reader& r, const json& segments, const std::string& p)
{
  r.expectArray(segments, p);
  if (segments.empty()) r.fail(p, "no segment");
  PiecewisePolynomial poly;
  poly.breaks.push_back(0.0);
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::string sp = child(p, i);
    const json& seg = segments[i];
    r.expectObject(seg, sp);
    r.checkKeys(seg, sp, {"duration", "polynomial", "description"});
    r.description(seg, sp);
    const double duration = r.number(r.require(seg, "duration", sp), child(sp, "duration"));
    if (!(duration > 0)) r.fail(child(sp, "duration"), "expected a positive duration (seconds)");
    const json& c = r.require(seg, "polynomial", sp);
    r.expectArray(c, child(sp, "polynomial"));
    if (c.empty() || c.size() > 16)
      r.fail(child(sp, "polynomial"), "expected 1 to 16 coefficients (lowest degree first), got " + std::to_string(c.size()));
    std::vector<double> coefficients;
    for (std::size_t k = 0; k < c.size(); ++k) coefficients.push_back(r.number(c[k], child(child(sp, "polynomial"), k)));
    if (i > 0) {  // the previous segment's end value must be this one's start
      double x = 0, xd = 0, xdd = 0;
      PiecewisePolynomial last;
      last.breaks = {0.0, poly.breaks.back() - poly.breaks[poly.breaks.size() - 2]};
      last.coefficients = {poly.coefficients.back()};
      last.evaluate(last.breaks[1], x, xd, xdd);
      if (std::abs(x - coefficients[0]) > 1e-9 * std::max(1.0, std::abs(x)))
        r.fail(child(sp, "polynomial"), "starts at " + shortNumber(coefficients[0]) + " where the previous segment ends at " +
                                            shortNumber(x) + ": the position must be continuous");
    }
    poly.coefficients.push_back(std::move(coefficients));
    poly.breaks.push_back(poly.breaks.back() + duration);
  }
  return poly;
}

/// motion.time_step and motion.trajectory (segments per joint, or a CSV file relative to the
/// configuration), and the number of steps they give.
void readTrajectory(const Reader& r, const json& motion, const std::string& base_dir, double to_rad, RunConfig& cfg)
{
  const json* dt = r.find(motion, "time_step");
  const json* tr = r.find(motion, "trajectory");
  if (!dt) r.fail("motion", "motion.trajectory needs motion.time_step (seconds between steps)");
  if (!tr) r.fail("motion", "motion.time_step needs motion.trajectory (the driven joints' motion in time)");
  Trajectory& t = cfg.trajectory;
  t.time_step = r.number(*dt, "motion.time_step");
  if (!(t.time_step > 0)) r.fail("motion.time_step", "expected a positive number of seconds");
  const Model& m = cfg.model;
  std::vector<std::string> joints;
  for (const DrivenMotion& d : cfg.motion)
    joints.push_back(m.joints[static_cast<std::size_t>(m.variables[static_cast<std::size_t>(d.variable)].joint)].name);
  std::vector<PiecewisePolynomial> polys;
  if (tr->is_string()) {
    const std::string file = tr->get<std::string>();
    r.printable(file, "motion.trajectory", "path");
    const std::filesystem::path path = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file)
                                                                                 : std::filesystem::path(base_dir) / file;
    polys = readTrajectoryCsv(r, "motion.trajectory", path.lexically_normal().string(), joints);
  } else {
    r.expectObject(*tr, "motion.trajectory");
    for (auto it = tr->begin(); it != tr->end(); ++it)
      if (std::find(joints.begin(), joints.end(), it.key()) == joints.end())
        r.fail(child("motion.trajectory", it.key()), "'" + it.key() + "' is not a driven joint (motion.driven)");
    for (const std::string& j : joints) {
      const json* segments = r.find(*tr, j.c_str());
      if (!segments) r.fail("motion.trajectory", "no trajectory for the driven joint '" + j + "'");
      polys.push_back(readTrajectorySegments(r, *segments, child("motion.trajectory", j)));
    }
  }
  double end = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < polys.size(); ++i) {
    polys[i].variable = cfg.motion[i].variable;
    polys[i].scale = m.variables[static_cast<std::size_t>(polys[i].variable)].kind == VariableKind::Theta ? to_rad : 1.0;
    end = std::min(end, polys[i].end());
  }
  t.start_time = polys.empty() ? 0.0 : polys.front().start();
  const double span = (end - t.start_time) / t.time_step;
  if (!(span < 1e8)) r.fail("motion.time_step", "the trajectory spans more than 1e8 steps");
  const int available = static_cast<int>(std::floor(span + 1e-9)) + 1;
  if (r.find(motion, "steps")) {
    if (cfg.steps > available)
      r.fail("motion.steps", std::to_string(cfg.steps) + " steps of " + shortNumber(t.time_step) + " s go past the end of the trajectory at " +
                                 shortNumber(end) + " s (" + std::to_string(available) + " steps fit)");
  } else {
    cfg.steps = available;
  }
  t.driven = std::move(polys);
}

/// solver.checks: the dynamics self-checks on every n-th step (1 every step, 0 none).
int readChecks(const Reader& r, const json& doc)
{
  const json* s = r.find(doc, "solver");
  const json* c = s ? r.find(*s, "checks") : nullptr;
  if (!c) return 1;
  const long long n = r.integer(*c, "solver.checks");
  if (n < 0 || n > 100000000)
    r.fail("solver.checks", "expected an integer from 0 (no self-checks) to 100000000 (1: every step), got " +
                                std::to_string(n));
  return static_cast<int>(n);
}

SolverSettings readSolver(const Reader& r, const json& doc)
{
  SolverSettings solver;
  const json* s = r.find(doc, "solver");
  if (!s) return solver;
  r.checkKeys(*s, "solver", {"tolerance", "max_iterations", "dead_point_tolerance", "checks"});
  solver.tolerance = r.number(*s, "tolerance", "solver", solver.tolerance);
  // The tolerance is on the scaled residual (translation / L, L the loop's length scale, and
  // rotation in radians): 1e-3 is a thousandth of the loop's size and 0.06 degrees.
  if (!(solver.tolerance > 0.0 && solver.tolerance <= detail::kMaxSolverTolerance))
    r.fail("solver.tolerance", "expected a positive number at most " + shortNumber(detail::kMaxSolverTolerance) +
                                   " (relative to the loop size), got " + shortNumber(solver.tolerance));
  if (const json* m = r.find(*s, "max_iterations")) {
    const long long n = r.integer(*m, "solver.max_iterations");
    if (n < 1 || n > detail::kMaxSolverIterations)
      r.fail("solver.max_iterations", "expected an integer from 1 to " + std::to_string(detail::kMaxSolverIterations) +
                                          ", got " + std::to_string(n));
    solver.max_iterations = static_cast<int>(n);
  }
  solver.dead_point_tolerance =
      r.number(*s, "dead_point_tolerance", "solver", solver.dead_point_tolerance);
  if (!(solver.dead_point_tolerance > 0.0 && solver.dead_point_tolerance < 1.0))
    r.fail("solver.dead_point_tolerance",
           "expected a number in (0, 1), got " + shortNumber(solver.dead_point_tolerance));
  return solver;
}

}  // namespace

RunConfig parseRunConfig(const std::string& json_text, const std::string& path,
                         const std::string& base_dir)
{
  const Reader r(path);
  const json doc = parseDocument(r, json_text);
  r.checkKeys(doc, "", {"mlrobot", "name", "description", "units", "gravity", "robot", "links",
                        "joints", "points", "loads", "motion", "output", "solver"});
  {
    const long long version = r.integer(r.require(doc, "mlrobot", ""), "mlrobot");
    if (version != 1)
      r.fail("mlrobot", "unsupported schema version " + std::to_string(version) + " (expected 1)");
  }
  RunConfig cfg;
  cfg.path = path;
  cfg.name = r.string(doc, "name", "", "");
  r.printable(cfg.name, "name");
  r.description(doc, "");
  const bool inline_robot = r.find(doc, "robot") == nullptr;
  cfg.units = readUnits(r, doc, !inline_robot);  // first: every angle in the file depends on them
  const double to_rad = cfg.units.toRadians();
  cfg.model = readRobot(r, doc, base_dir, to_rad, cfg.name);

  const json& motion = r.require(doc, "motion", "");
  r.checkKeys(motion, "motion", {"steps", "driven", "estimates", "assembly", "description", "time_step", "trajectory"});
  r.description(motion, "motion");
  const bool timed = r.find(motion, "time_step") || r.find(motion, "trajectory");
  if (!timed || r.find(motion, "steps")) cfg.steps = readSteps(r, motion);
  readDriven(r, motion, inline_robot, to_rad, timed, cfg);
  if (timed) readTrajectory(r, motion, base_dir, to_rad, cfg);
  cfg.points = readPoints(r, doc, cfg.model, inline_robot);
  cfg.loads = readLoads(r, doc, cfg.model, inline_robot);
  try {
    checkPoints(cfg.model, cfg.points);
    checkLoads(cfg.model, cfg.loads);
  } catch (const ModelError& e) {
    rethrowModelError(r, e, inline_robot);
  }
  readOutput(r, doc, cfg);
  cfg.solver = readSolver(r, doc);
  cfg.checks = readChecks(r, doc);
  readEstimates(r, motion, to_rad, cfg);
  readAssembly(r, motion, cfg);
  return cfg;
}

RunConfig loadRunConfig(const std::string& path)
{
  const std::string text = detail::readInputFile(path, "the file");
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parseRunConfig(text, path, dir);
}

}  // namespace mixedloop
