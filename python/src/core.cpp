// mixedloop._core: the nanobind bindings of the mixedloop C++ API (one translation unit).
//
// Conventions of the bindings:
// - q, qd, qdd are NumPy float64 arrays of size nv, contiguous and writable: they are passed as
//   Eigen::Ref<VectorXd> and updated in place (no copy; any other array is refused with a
//   TypeError rather than silently copied, which would lose the results).
// - Data's results (effort, reactions, placements, twists) are read-only NumPy views of the Data's
//   own memory (no copy), valid while the Data lives (the view keeps it alive).
// - The loads, points and driven motion of a run configuration are opaque lists (LoadList,
//   PointList, MotionList), so that the per-step calls take them without converting anything.
// - InputError -> mixedloop.InputError, ModelError -> mixedloop.ModelError (a ValueError),
//   std::invalid_argument (the argument checks) -> ValueError, with the C++ messages unchanged.

#include <mixedloop/io.hpp>
#include "input_file.hpp"  // src/: the bounded reader of the files a run reads
#include <mixedloop/run_arrays.hpp>
#include <mixedloop/sweep.hpp>
#include <mixedloop/table_values.hpp>
#include <mixedloop/tables.hpp>

#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/bind_vector.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <algorithm>
#include <cstring>
#include <string>
#include <vector>

namespace nb = nanobind;
using namespace nb::literals;

NB_MAKE_OPAQUE(std::vector<mixedloop::Load>)
NB_MAKE_OPAQUE(std::vector<mixedloop::Point>)
NB_MAKE_OPAQUE(std::vector<mixedloop::DrivenMotion>)

namespace {

using namespace mixedloop;

using RefVec = Eigen::Ref<Eigen::VectorXd>;
using CRefVec = Eigen::Ref<const Eigen::VectorXd>;
using ROArray = nb::ndarray<nb::numpy, const double>;
using ROBoolArray = nb::ndarray<nb::numpy, const bool>;

static_assert(sizeof(Vector6) == 6 * sizeof(double), "Vector6 is expected without padding");
static_assert(sizeof(Transform) == 16 * sizeof(double), "Transform is expected as a 4 x 4 matrix");

/// A read-only view of `n` consecutive Vector6 as an (n, 6) array.
ROArray view6(const std::vector<Vector6>& v, nb::handle owner)
{
  static const double dummy = 0.0;
  const double* p = v.empty() ? &dummy : v.data()->data();
  return ROArray(p, {v.size(), 6}, owner);
}

/// A read-only view of `n` consecutive transforms as (n, 4, 4) arrays (row index first).
ROArray view44(const std::vector<Transform>& v, nb::handle owner)
{
  static const double dummy = 0.0;
  const double* p = v.empty() ? &dummy : v.data()->data();
  // Eigen stores the 4 x 4 matrix column-major: element (r, c) at r + 4 c.
  return ROArray(p, {v.size(), 4, 4}, owner, {16, 1, 4});
}

const std::vector<Load>& noLoads()
{
  static const std::vector<Load> none;
  return none;
}

const SolverSettings& settingsOr(const SolverSettings* s)
{
  static const SolverSettings defaults;
  return s ? *s : defaults;
}

int linkIndex(const Model& model, const std::string& name)
{
  const int l = model.findLink(name);
  if (l < 0) throw nb::key_error(("no link '" + name + "'").c_str());
  return l;
}

int jointIndex(const Model& model, const std::string& name)
{
  const int j = model.findJoint(name);
  if (j < 0) throw nb::key_error(("no joint '" + name + "'").c_str());
  return j;
}

std::string variableName(const Model& model, int v)
{
  const Variable& var = model.variables[static_cast<std::size_t>(v)];
  const auto& j = model.joints[static_cast<std::size_t>(var.joint)];
  return j.name + "." + mixedloop::variableName(j.type, var);
}

int variableIndex(const Model& model, const std::string& joint, const std::string& kind)
{
  const int j = jointIndex(model, joint);
  const auto& jt = model.joints[static_cast<std::size_t>(j)];
  static const char* const names[] = {"theta", "s", "theta1", "theta2", "rx", "ry", "rz"};
  if (std::find(std::begin(names), std::end(names), kind) == std::end(names))
    throw nb::value_error(("variable '" + kind + "': expected theta, s, theta1, theta2, rx, ry or rz").c_str());
  for (int v = jt.var_first; v < jt.varEnd(); ++v)
    if (kind == mixedloop::variableName(jt.type, model.variables[static_cast<std::size_t>(v)])) return v;
  throw nb::key_error(("joint '" + joint + "' has no variable '" + kind + "'").c_str());
}

int variableIndexOf(const Model& model, const std::string& name)
{
  const auto dot = name.rfind('.');
  if (dot == std::string::npos) {
    // A joint name alone names its only variable.
    const int j = jointIndex(model, name);
    const auto& jt = model.joints[static_cast<std::size_t>(j)];
    if (jt.nq() != 1)
      throw nb::key_error(("joint '" + name + "' has " + std::to_string(jt.nq()) +
                           " variables: name one as 'joint.theta', 'joint.s', 'joint.theta1', 'joint.rx', ...").c_str());
    return jt.var_first;
  }
  return variableIndex(model, name.substr(0, dot), name.substr(dot + 1));
}

nb::dict jointInfo(const Model& model, int j)
{
  detail::checkIndex("Model.joint", "joint", j, model.njoints());
  const auto& jt = model.joints[static_cast<std::size_t>(j)];
  nb::dict d;
  d["name"] = jt.name;
  d["type"] = toString(jt.type);
  d["parent"] = model.links[static_cast<std::size_t>(jt.parent)].name;
  d["child"] = model.links[static_cast<std::size_t>(jt.child)].name;
  d["cut"] = jt.cut;
  d["loop"] = jt.loop;
  d["var_theta"] = jt.var_theta;
  d["var_s"] = jt.var_s;
  d["var_first"] = jt.var_first;
  d["var_count"] = jt.var_count;
  return d;
}

/// A writable 2-D float64 NumPy array as an Eigen map with its strides (any memory order).
using OutMap = Eigen::Map<Eigen::MatrixXd, 0, Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>>;
using OutArray = nb::ndarray<double, nb::ndim<2>, nb::device::cpu>;
/// `out` as a writable 2-D float64 array, without conversion (a converted copy would take the
/// result and leave `out` as it was).
OutArray outArray(nb::handle out)
{
  OutArray a;
  if (!nb::try_cast<OutArray>(out, a, /*convert=*/false))
    throw nb::type_error("out: expected a writable 2-D float64 NumPy array");
  return a;
}

OutMap outMap(OutArray& a)
{
  return OutMap(a.data(), static_cast<Eigen::Index>(a.shape(0)), static_cast<Eigen::Index>(a.shape(1)),
                Eigen::Stride<Eigen::Dynamic, Eigen::Dynamic>(a.stride(1), a.stride(0)));
}

/// The table id from its name, as the CLI's file name ("joints", ...).
std::vector<Table> tablesFromNames(const std::vector<std::string>& names)
{
  std::vector<Table> t;
  for (const auto& n : names) t.push_back(tableFromName(n));
  return t;
}

SweepSpec makeSpec(const std::vector<std::string>& paths, const std::vector<std::vector<double>>& values,
                   const std::string& combination, int threads, const std::vector<std::string>& keep,
                   long long first_variant = 0)
{
  if (paths.size() != values.size())
    throw nb::value_error("sweep: as many value lists as parameter paths are needed");
  SweepSpec spec;
  for (std::size_t i = 0; i < paths.size(); ++i) spec.parameters.push_back({paths[i], values[i]});
  if (combination == "grid")
    spec.combination = SweepCombination::Grid;
  else if (combination == "zip")
    spec.combination = SweepCombination::Zip;
  else
    throw nb::value_error(("sweep: combination '" + combination + "': expected 'grid' or 'zip'").c_str());
  if (threads < 0) throw nb::value_error("sweep: threads must be >= 0 (0: every core)");
  spec.threads = threads;
  spec.keep = tablesFromNames(keep);
  spec.first_variant = first_variant;
  return spec;
}

/// The C++ step loop of `mlrobot run` without the tables (for the Python benchmark): `steps`
/// steps of setDrivenState, analyzeKinematics, computeDynamics and checkDynamics on `data`,
/// starting from q as given (warm start as the Data has it). Returns the steps completed and the
/// sum of the efforts (so that nothing is optimized away).
std::pair<int, double> stepLoop(const RunConfig& c, Data& data, RefVec q, RefVec qd, RefVec qdd, int steps)
{
  double sum = 0.0;
  for (int step = 1; step <= steps; ++step) {
    setDrivenState(c.motion, step, q, qd, qdd);
    const LoopClosureResult res = analyzeKinematics(c.model, c.actuation, data, q, qd, qdd, c.solver);
    if (!res) return {step - 1, sum};
    computeDynamics(c.model, c.actuation, data, c.loads);
    const DynamicsReport r = checkDynamics(c.model, c.actuation, data, qd, c.loads);
    sum += data.effort.sum() + r.power_residual;
  }
  return {steps, sum};
}

}  // namespace

NB_MODULE(_core, m)
{
  m.doc() =
      "mixedloop._core: the C++ library's bindings (nanobind). Use the package `mixedloop`, which "
      "re-exports everything here and adds run(), sweep() and dask_sweep().";

  // ---- errors ----------------------------------------------------------------------------------
  nb::exception<InputError>(m, "InputError", PyExc_Exception)
      .doc() = "Invalid input read from a file (run configuration, URDF) or a run whose mobility "
               "check fails; the message is the CLI's, 'FILE: element: what'.";
  nb::exception<ModelError>(m, "ModelError", PyExc_ValueError)
      .doc() = "An invalid mechanism or task (ModelBuilder, make_actuation): duplicate or unknown "
               "names, a broken tree, a joint neither driven, fixed nor in a loop. A ValueError.";

  // ---- enums and small records -----------------------------------------------------------------
  nb::enum_<JointType>(m, "JointType", "The type of a joint.")
      .value("REVOLUTE", JointType::Revolute)
      .value("PRISMATIC", JointType::Prismatic)
      .value("CYLINDRICAL", JointType::Cylindrical)
      .value("FIXED", JointType::Fixed)
      .value("UNIVERSAL", JointType::Universal)
      .value("SPHERICAL", JointType::Spherical);
  nb::enum_<VariableKind>(m, "VariableKind",
                          "A joint variable: an angle about an axis of the joint, a distance along local z, or a "
                          "component of a spherical joint's rotation vector.")
      .value("THETA", VariableKind::Theta)
      .value("S", VariableKind::S)
      .value("ROTATION", VariableKind::Rotation);
  nb::enum_<SolveStatus>(m, "SolveStatus", "How a loop closure ended.")
      .value("OK", SolveStatus::Ok, "every loop closed")
      .value("NO_CONVERGENCE", SolveStatus::NoConvergence, "a loop did not close within the iteration limit")
      .value("DEAD_POINT", SolveStatus::DeadPoint, "the loop Jacobian lost rank (sigma_min / sigma_max below the tolerance)");
  nb::enum_<ReferenceFrame>(m, "ReferenceFrame", "The axes a frame Jacobian is resolved along.")
      .value("BASE", ReferenceFrame::Base)
      .value("LINK", ReferenceFrame::Link);
  nb::enum_<OutputFrame>(m, "OutputFrame", "The frame of the vectors in the step tables.")
      .value("BASE", OutputFrame::Base)
      .value("LINK", OutputFrame::Link);

  nb::class_<SolverSettings>(m, "SolverSettings", "Settings of the loop closure (the run configuration's `solver`).")
      .def(nb::init<>(), "Default settings: tolerance 1e-12, 50 iterations, dead-point tolerance 1e-6.")
      .def(
          "__init__",
          [](SolverSettings* s, double tolerance, int max_iterations, double dead_point_tolerance) {
            new (s) SolverSettings{tolerance, max_iterations, dead_point_tolerance};
          },
          "tolerance"_a, "max_iterations"_a = 50, "dead_point_tolerance"_a = 1e-6,
          "Settings with the given closure tolerance (length units), iteration limit and dead-point "
          "tolerance (on sigma_min / sigma_max).")
      .def_rw("tolerance", &SolverSettings::tolerance, "Closure tolerance on the loop residual (length units).")
      .def_rw("max_iterations", &SolverSettings::max_iterations, "Newton iteration limit per step.")
      .def_rw("dead_point_tolerance", &SolverSettings::dead_point_tolerance,
              "A step whose sigma_min / sigma_max falls below this is a dead point.")
      .def("__repr__", [](const SolverSettings& s) {
        return "SolverSettings(tolerance=" + std::to_string(s.tolerance) +
               ", max_iterations=" + std::to_string(s.max_iterations) +
               ", dead_point_tolerance=" + std::to_string(s.dead_point_tolerance) + ")";
      });

  nb::class_<LoopClosureResult>(m, "LoopClosureResult",
                                "What a loop closure did; true when every loop closed.")
      .def_ro("status", &LoopClosureResult::status, "SolveStatus.OK, NO_CONVERGENCE or DEAD_POINT.")
      .def_ro("group", &LoopClosureResult::group, "The loop group that failed (-1 when all closed).")
      .def_ro("loop", &LoopClosureResult::loop, "A loop of the failed group (-1 when all closed).")
      .def_ro("iterations", &LoopClosureResult::iterations, "Newton iterations (the largest over the groups, or the failed group's).")
      .def_ro("residual", &LoopClosureResult::residual,
              "The failed group's closure residual (length units); 0 when every loop closed "
              "(Data.loop_reports holds each loop's).")
      .def_ro("sigma_min", &LoopClosureResult::sigma_min,
              "The failed group's sigma_min / sigma_max of the scaled loop Jacobian J_u; 0 when every "
              "loop closed (Data.loop_reports holds each loop's).")
      .def_ro("substeps", &LoopClosureResult::substeps, "Continuation substeps over every group.")
      .def_ro("between_steps", &LoopClosureResult::between_steps,
              "A failure of a continued step, between the last solution and this step's driven values "
              "(a limit position when status is DEAD_POINT).")
      .def_ro("fraction", &LoopClosureResult::fraction,
              "How far from the last solution toward this step's driven values the failed step came.")
      .def_ro("sigma_before", &LoopClosureResult::sigma_before,
              "sigma_min / sigma_max at the last solution, where the failed step started.")
      .def("__bool__", [](const LoopClosureResult& r) { return static_cast<bool>(r); }, "True if every loop closed.")
      .def("__repr__", [](const LoopClosureResult& r) {
        return std::string("LoopClosureResult(status=") + toString(r.status) + ", iterations=" +
               std::to_string(r.iterations) + ", residual=" + formatNumber(r.residual) +
               ", sigma_min=" + formatNumber(r.sigma_min) + ")";
      });

  nb::class_<DynamicsReport>(m, "DynamicsReport", "The self-checks of one dynamics step (consistency checks, relative).")
      .def_ro("wrench_imbalance", &DynamicsReport::wrench_imbalance, "Largest wrench imbalance over the links, relative.")
      .def_ro("power_residual", &DynamicsReport::power_residual, "Power balance residual, relative.")
      .def("__repr__", [](const DynamicsReport& r) {
        return "DynamicsReport(wrench_imbalance=" + formatNumber(r.wrench_imbalance) +
               ", power_residual=" + formatNumber(r.power_residual) + ")";
      });

  nb::class_<MobilityReport> mobility(m, "MobilityReport", "Mobility of a task's loops at a configuration; true when Ok.");
  nb::enum_<MobilityReport::Kind>(mobility, "Kind", "Ok, or how a loop group is not determined.")
      .value("OK", MobilityReport::Kind::Ok)
      .value("UNDER_DETERMINED", MobilityReport::Kind::UnderDetermined)
      .value("OVER_DETERMINED", MobilityReport::Kind::OverDetermined);
  mobility.def_ro("kind", &MobilityReport::kind, "MobilityReport.Kind.")
      .def_ro("group", &MobilityReport::group, "The first group that is not Ok (-1 if none).")
      .def_ro("unknowns", &MobilityReport::unknowns, "Columns of that group's J_u.")
      .def_ro("rank_unknown", &MobilityReport::rank_unknown, "Rank of J_u.")
      .def_ro("rank_all", &MobilityReport::rank_all, "Rank of [J_u J_d].")
      .def("__bool__", [](const MobilityReport& r) { return static_cast<bool>(r); }, "True if Ok.");

  nb::class_<IndeterminateComponents>(m, "IndeterminateComponents",
                                      "Components of a cut-joint wrench that the statics leaves undetermined.")
      .def_ro("loop", &IndeterminateComponents::loop, "The loop index.")
      .def_ro("components", &IndeterminateComponents::components, "'fx', ..., 'mz' in the cut joint's frame.")
      .def_ro("dimension", &IndeterminateComponents::dimension, "Dimension of the undetermined subspace.");

  nb::class_<Load>(m, "Load", "A constant external load on a link (the run configuration's `loads`).")
      .def(
          "__init__",
          [](Load* l, int link, const Vector3& force, const Vector3& moment, const Vector3& point,
             bool in_link_frame) { new (l) Load{link, point, force, moment, in_link_frame}; },
          "link"_a, "force"_a = Vector3::Zero(), "moment"_a = Vector3::Zero(), "point"_a = Vector3::Zero(),
          "in_link_frame"_a = false,
          "A load on link index `link`: force and moment (about `point`, in the link's frame), in the "
          "base frame or, with in_link_frame, in the link's.")
      .def_rw("link", &Load::link, "Link index.")
      .def_rw("point", &Load::point, "Application point in the link's frame.")
      .def_rw("force", &Load::force, "Force (base frame, or the link's with in_link_frame).")
      .def_rw("moment", &Load::moment, "Moment about `point`.")
      .def_rw("in_link_frame", &Load::in_link_frame, "Force and moment are in the link's frame.");

  nb::class_<Point>(m, "Point", "A point of interest on a link (the run configuration's `points`).")
      .def(
          "__init__",
          [](Point* p, const std::string& name, int link, const Vector3& position) {
            new (p) Point{name, link, position};
          },
          "name"_a, "link"_a, "position"_a, "A point named `name` on link index `link` at `position` (link frame).")
      .def_rw("name", &Point::name, "The point's name.")
      .def_rw("link", &Point::link, "Link index.")
      .def_rw("position", &Point::position, "Position in the link's frame.");

  nb::class_<PointState>(m, "PointState", "Position, velocity and acceleration of a point, base frame.")
      .def_ro("position", &PointState::position, "Position (base frame).")
      .def_ro("velocity", &PointState::velocity, "Velocity (base frame).")
      .def_ro("acceleration", &PointState::acceleration, "Acceleration (base frame).");

  nb::class_<DrivenMotion>(m, "DrivenMotion",
                           "Prescribed motion of one driven variable: on step k at position + (k-1) increment, "
                           "constant velocity and acceleration (radians, lengths).")
      .def(
          "__init__",
          [](DrivenMotion* d, int variable, double position, double increment, double velocity,
             double acceleration) { new (d) DrivenMotion{variable, position, increment, velocity, acceleration}; },
          "variable"_a, "position"_a = 0.0, "increment"_a = 0.0, "velocity"_a = 0.0, "acceleration"_a = 0.0,
          "The motion of variable index `variable`.")
      .def_rw("variable", &DrivenMotion::variable, "Index into q.")
      .def_rw("position", &DrivenMotion::position, "Position on step 1 (radians or length).")
      .def_rw("increment", &DrivenMotion::increment, "Position increment per step.")
      .def_rw("velocity", &DrivenMotion::velocity, "Constant rate.")
      .def_rw("acceleration", &DrivenMotion::acceleration, "Constant acceleration.");

  nb::bind_vector<std::vector<Load>>(m, "LoadList", "A list of Load (passed to the dynamics without conversion).");
  nb::bind_vector<std::vector<Point>>(m, "PointList", "A list of Point.");
  nb::bind_vector<std::vector<DrivenMotion>>(m, "MotionList", "A list of DrivenMotion (passed to set_driven_state without conversion).");

  // ---- Model, Actuation, Data ------------------------------------------------------------------
  nb::class_<Model>(m, "Model",
                    "The mechanism: links, inertias, joints, the spanning tree, cut joints and loops. "
                    "Immutable; one Model serves any number of tasks (Actuation) and Data.")
      .def_prop_ro("name", [](const Model& x) { return x.name; }, "The robot's name.")
      .def_prop_ro("nv", &Model::nv, "Number of joint variables (the size of q).")
      .def_prop_ro("nlinks", &Model::nlinks, "Number of links, the ground (index 0) included.")
      .def_prop_ro("njoints", &Model::njoints, "Number of joints, tree and cut.")
      .def_prop_ro("nloops", &Model::nloops, "Number of closed loops (one per cut joint).")
      .def_prop_ro("gravity", [](const Model& x) { return Vector3(x.gravity); }, "Gravity in the base frame (a copy).")
      .def_prop_ro(
          "link_names",
          [](const Model& x) {
            std::vector<std::string> n;
            for (const auto& l : x.links) n.push_back(l.name);
            return n;
          },
          "Link names by index (index 0 is the ground).")
      .def_prop_ro(
          "joint_names",
          [](const Model& x) {
            std::vector<std::string> n;
            for (const auto& j : x.joints) n.push_back(j.name);
            return n;
          },
          "Joint names by index (file order).")
      .def_prop_ro(
          "joint_types",
          [](const Model& x) {
            std::vector<std::string> n;
            for (const auto& j : x.joints) n.push_back(toString(j.type));
            return n;
          },
          "Joint types by index: 'revolute', 'prismatic', 'cylindrical', 'fixed'.")
      .def_prop_ro(
          "loop_names",
          [](const Model& x) {
            std::vector<std::string> n;
            for (const auto& l : x.loops) n.push_back(l.name);
            return n;
          },
          "Loop names by index (each loop is named by its cut joint).")
      .def_prop_ro(
          "variable_names",
          [](const Model& x) {
            std::vector<std::string> n;
            for (int v = 0; v < x.nv(); ++v) n.push_back(variableName(x, v));
            return n;
          },
          "Names of the entries of q: 'joint.theta', 'joint.s', 'joint.theta1', 'joint.theta2', 'joint.rx', "
          "'joint.ry', 'joint.rz'.")
      .def_prop_ro(
          "variables",
          [](const Model& x) {
            std::vector<std::pair<std::string, std::string>> n;
            for (const auto& v : x.variables) {
              const auto& j = x.joints[static_cast<std::size_t>(v.joint)];
              n.emplace_back(j.name, mixedloop::variableName(j.type, v));
            }
            return n;
          },
          "The entries of q as (joint name, 'theta' | 's').")
      .def_prop_ro(
          "link_masses",
          [](const Model& x) {
            Eigen::VectorXd v(x.nlinks());
            for (int l = 0; l < x.nlinks(); ++l) v[l] = x.links[static_cast<std::size_t>(l)].inertia.mass;
            return v;
          },
          "Link masses by index (a copy).")
      .def("link_index", &linkIndex, "name"_a, "Index of the named link (KeyError if none).")
      .def("joint_index", &jointIndex, "name"_a, "Index of the named joint (KeyError if none).")
      .def("variable_index", &variableIndexOf, "name"_a,
           "Index in q of 'joint.theta', 'joint.s', 'joint.theta1', 'joint.rx', ..., or a joint name alone for a "
           "one-variable joint.")
      .def("variable_index", &variableIndex, "joint"_a, "kind"_a,
           "Index in q of the variable `kind` (theta, s, theta1, theta2, rx, ry, rz) of `joint`.")
      .def("joint", &jointInfo, "index"_a,
           "A joint's description: name, type, parent and child link names, cut, loop, var_theta, var_s, "
           "var_first, var_count.")
      .def("joint", [](const Model& x, const std::string& n) { return jointInfo(x, jointIndex(x, n)); }, "name"_a,
           "A joint's description by name.")
      .def("__repr__", [](const Model& x) {
        return "Model('" + x.name + "', nv=" + std::to_string(x.nv()) + ", nlinks=" + std::to_string(x.nlinks()) +
               ", njoints=" + std::to_string(x.njoints()) + ", nloops=" + std::to_string(x.nloops()) + ")";
      });

  nb::class_<Actuation>(m, "Actuation",
                        "An analysis task over a Model: the driven variables, and the unknowns (the "
                        "loops' passive joints) and loop groups that follow. Made by make_actuation.")
      .def_prop_ro("driven_variables", [](const Actuation& a) { return a.driven_variables; },
                   "Indices in q of the driven variables (Model.variable_names gives their names).")
      .def_prop_ro("unknown_variables", [](const Actuation& a) { return a.unknown_variables; },
                   "Indices in q of the unknown variables.")
      .def_prop_ro("nd", &Actuation::nd, "Number of driven variables.")
      .def_prop_ro("nu", &Actuation::nu, "Number of unknown variables.")
      .def_prop_ro("ngroups", [](const Actuation& a) { return static_cast<int>(a.groups.size()); },
                   "Number of groups of loops solved together.")
      .def_prop_ro(
          "group_loops",
          [](const Actuation& a) {
            std::vector<std::vector<int>> g;
            for (const auto& x : a.groups) g.push_back(x.loops);
            return g;
          },
          "The loops of each group, by loop index.")
      .def_prop_ro(
          "idle_spins",
          [](const Actuation& a) {
            std::vector<nb::dict> out;
            for (const auto& g : a.groups)
              for (const auto& spin : g.idle_spins) {
                nb::dict d;
                d["joint"] = spin.joint;
                d["other_joint"] = spin.other_joint;
                d["links"] = spin.links;
                out.push_back(d);
              }
            return out;
          },
          "The idle spins (a part between two passive spherical joints turning about their line, "
          "held by the solver; README \"Idle freedoms\"): per spin, the joint index it is held "
          "across, the other ball's, and the indices of the links that spin.")
      .def("is_driven", [](const Actuation& a, int v) {
        detail::checkIndex("Actuation.is_driven", "variable", v, static_cast<long long>(a.driven_index.size()));
        return a.isDriven(v);
      }, "variable"_a, "Whether variable index `variable` is driven.");

  m.def("make_actuation", &makeActuation<double>, "model"_a, "driven_joints"_a,
        "The task that drives the named joints of `model` (all variables of each). Raises ModelError "
        "naming what is wrong (an unknown or fixed joint, a joint that nothing determines).");

  nb::class_<Data>(m, "Data",
                   "The workspace of one (Model, task) pair: placements, twists, loop reports, the "
                   "dynamics' efforts and reactions. Sized once; the per-step calls allocate nothing. "
                   "Its arrays are read-only NumPy views of its own memory (no copy).")
      .def(nb::init<const Model&, const Actuation&>(), "model"_a, "task"_a,
           "A Data for the loops of `task` on `model` (ValueError if the task is of another Model).")
      .def(nb::init<const Model&>(), "model"_a,
           "A Data of the tree only (placements, velocities, tree Jacobians; no loop solves).")
      .def_prop_ro("closed", [](const Data& d) { return d.closed; },
                   "Whether the loops are closed at the current placements (the last closure succeeded).")
      .def_prop_ro("effort", [](nb::handle self) {
            const Data& d = nb::cast<const Data&>(self);
            static const double dummy = 0.0;
            return ROArray(d.effort.size() ? d.effort.data() : &dummy, {static_cast<std::size_t>(d.effort.size())}, self);
          },
          "Per variable (nv): the effort of each joint variable from compute_dynamics (torque or force "
          "along the joint's axis; zero for the unknowns). A read-only view.")
      .def_prop_ro("reactions", [](nb::handle self) { return view6(nb::cast<const Data&>(self).reaction, self); },
                   "(njoints, 6): the wrench (fx, fy, fz, mx, my, mz) the parent link exerts on the child, "
                   "moment about the joint origin, base frame. A read-only view.")
      .def_prop_ro("reaction_freedoms", [](const Data& d) { return d.reaction_freedom; },
                   "Per joint, a (6, k) array (a copy): how the self-stresses of its loop group (what the "
                   "statics cannot determine) change the joint's reaction (force, moment about the joint "
                   "origin / loop size; base frame); k = 0 off indeterminate loops. From "
                   "compute_reaction_freedoms; the components they change are a convention.")
      .def_prop_ro("link_placements", [](nb::handle self) { return view44(nb::cast<const Data&>(self).oMi, self); },
                   "(nlinks, 4, 4): 0_T_i, each link frame in the base frame. A read-only view.")
      .def_prop_ro("joint_frames", [](nb::handle self) { return view44(nb::cast<const Data&>(self).oMj, self); },
                   "(njoints, 4, 4): the moving frame of each joint in the base frame. A read-only view.")
      .def_prop_ro("link_velocities", [](nb::handle self) { return view6(nb::cast<const Data&>(self).v, self); },
                   "(nlinks, 6): spatial velocity of each link (linear velocity of the point at the base "
                   "origin, angular velocity), base frame. A read-only view.")
      .def_prop_ro("link_accelerations", [](nb::handle self) { return view6(nb::cast<const Data&>(self).a, self); },
                   "(nlinks, 6): spatial acceleration of each link, base frame. A read-only view.")
      .def_prop_ro("joint_axes", [](nb::handle self) { return view6(nb::cast<const Data&>(self).axis, self); },
                   "(nv, 6): the unit twist of each variable's joint axis, base frame. A read-only view.")
      .def_prop_ro("joint_wrenches", [](nb::handle self) { return view6(nb::cast<const Data&>(self).joint0, self); },
                   "(njoints, 6): the wrench of the parent on the child, moment about the base origin. A read-only view.")
      .def_prop_ro(
          "loop_reports",
          [](const Data& d) {
            std::vector<std::tuple<int, double, double>> r;
            for (const auto& l : d.loops) r.emplace_back(l.iterations, l.residual, l.sigma_min);
            return r;
          },
          "Per loop: (iterations, residual, sigma_min / sigma_max) of the last closure.")
      .def_prop_ro("energy_rate", [](const Data& d) { return d.energy_rate; },
                   "d/dt of kinetic plus potential energy at the last compute_dynamics.");

  // ---- per-step calls --------------------------------------------------------------------------
  m.def("update_placements", [](const Model& model, Data& data, CRefVec q) { updatePlacements(model, data, q); },
        "model"_a, "data"_a, "q"_a,
        "Places every link and joint at q (data.link_placements, joint_frames, joint_axes); the loops "
        "are closed only if q closes them.");
  m.def("update_velocities", [](const Model& model, Data& data, CRefVec qd) { updateVelocities(model, data, qd); },
        "model"_a, "data"_a, "qd"_a, "Link twists (data.link_velocities) from the joint rates qd.");
  m.def("update_accelerations",
        [](const Model& model, Data& data, CRefVec qd, CRefVec qdd) { updateAccelerations(model, data, qd, qdd); },
        "model"_a, "data"_a, "qd"_a, "qdd"_a, "Link accelerations (data.link_accelerations) from qd and qdd.");
  m.def(
      "solve_loop_closure",
      [](const Model& model, const Actuation& task, Data& data, RefVec q, const SolverSettings* s) {
        return solveLoopClosure(model, task, data, q, settingsOr(s));
      },
      "model"_a, "task"_a, "data"_a, "q"_a, "settings"_a.none() = nb::none(),
      "Closes every loop by Newton iteration: reads the driven entries of q (and, on a cold Data, "
      "the unknown ones as the start), writes the unknown entries of q in place. q must be a "
      "contiguous float64 array of size nv. Returns a LoopClosureResult (false at a dead point or "
      "without convergence: a status, not an exception).");
  m.def("reset_warm_start", &resetWarmStart<double>, "data"_a,
        "Makes the next closure start from the unknown entries of q instead of continuing from the last solution.");
  m.def(
      "solve_loop_velocity",
      [](const Model& model, const Actuation& task, Data& data, RefVec qd) { solveLoopVelocity(model, task, data, qd); },
      "model"_a, "task"_a, "data"_a, "qd"_a,
      "Writes the unknown entries of qd from the driven ones (after a successful closure at the same q).");
  m.def(
      "solve_loop_acceleration",
      [](const Model& model, const Actuation& task, Data& data, CRefVec qd, RefVec qdd) {
        solveLoopAcceleration(model, task, data, qd, qdd);
      },
      "model"_a, "task"_a, "data"_a, "qd"_a, "qdd"_a,
      "Writes the unknown entries of qdd (after the closure and update_velocities with the complete qd).");
  m.def(
      "analyze_kinematics",
      [](const Model& model, const Actuation& task, Data& data, RefVec q, RefVec qd, RefVec qdd,
         const SolverSettings* s) { return analyzeKinematics(model, task, data, q, qd, qdd, settingsOr(s)); },
      "model"_a, "task"_a, "data"_a, "q"_a, "qd"_a, "qdd"_a, "settings"_a.none() = nb::none(),
      "One kinematic step: loop closure, loop velocities and accelerations, link twists and "
      "accelerations. Reads the driven entries of q, qd, qdd and writes the unknown ones in place "
      "(contiguous float64 arrays of size nv). Returns the LoopClosureResult; on a failed closure "
      "qd and qdd are left as they were.");
  m.def(
      "compute_dynamics",
      [](const Model& model, const Actuation& task, Data& data, const std::vector<Load>* loads) {
        computeDynamics(model, task, data, loads ? *loads : noLoads());
      },
      "model"_a, "task"_a, "data"_a, "loads"_a.none() = nb::none(),
      "Inverse dynamics of a closed Data with its rates and the loads (a LoadList, e.g. "
      "RunConfig.loads): fills data.effort, data.reactions, data.joint_wrenches.");
  m.def(
      "compute_reaction_freedoms",
      [](const Model& model, const Actuation& task, Data& data) { computeReactionFreedoms(model, task, data); },
      "model"_a, "task"_a, "data"_a,
      "After compute_dynamics: fills data.reaction_freedoms, the changes of the reactions that the "
      "statics cannot determine (the null space of a planar loop's statics); the tables' "
      "`indeterminate` column names the components they change.");
  m.def(
      "check_dynamics",
      [](const Model& model, const Actuation& task, const Data& data, CRefVec qd, const std::vector<Load>* loads) {
        return checkDynamics(model, task, data, qd, loads ? *loads : noLoads());
      },
      "model"_a, "task"_a, "data"_a, "qd"_a, "loads"_a.none() = nb::none(),
      "The self-checks of the last compute_dynamics (wrench and power balance): a DynamicsReport.");
  m.def(
      "set_driven_state",
      [](const std::vector<DrivenMotion>& motion, int step, RefVec q, RefVec qd, RefVec qdd) {
        setDrivenState(motion, step, q, qd, qdd);
      },
      "motion"_a, "step"_a, "q"_a, "qd"_a, "qdd"_a,
      "Writes the driven entries of q, qd, qdd for step `step` (from 1) of `motion` (a MotionList, "
      "e.g. RunConfig.motion), in place.");
  m.def("point_state", [](const Model& model, const Data& data, int link, const Vector3& p) {
          return pointState(model, data, link, p);
        },
        "model"_a, "data"_a, "link"_a, "position"_a,
        "Position, velocity and acceleration (base frame) of the material point of link index `link` "
        "at `position` (link frame).");
  m.def("point_state", [](const Model& model, const Data& data, const std::string& link, const Vector3& p) {
          return pointState(model, data, linkIndex(model, link), p);
        },
        "model"_a, "data"_a, "link"_a, "position"_a, "The same with the link named.");
  m.def("point_state", [](const Model& model, const Data& data, const Point& p) { return pointState(model, data, p); },
        "model"_a, "data"_a, "point"_a, "The state of a point of interest (RunConfig.points[i]).");
  m.def("angular_velocity", [](const Data& d, int link) { return Vector3(angularVelocity(d, link)); },
        "data"_a, "link"_a, "Angular velocity of a link, base frame.");
  m.def("angular_acceleration", [](const Data& d, int link) { return Vector3(angularAcceleration(d, link)); },
        "data"_a, "link"_a, "Angular acceleration of a link, base frame.");
  m.def("static_indeterminacy",
        [](const Model& model, const Actuation& task, const Data& data) { return staticIndeterminacy(model, task, data); },
        "model"_a, "task"_a, "data"_a,
        "The statically undetermined components of every loop's cut-joint wrench at the current placements.");
  m.def("check_mobility",
        [](const Model& model, const Actuation& task, CRefVec q) { return checkMobility(model, task, q); },
        "model"_a, "task"_a, "q"_a, "Mobility of every loop group of `task` at q: a MobilityReport.");

  // ---- Jacobians: a new array, or written into out= --------------------------------------------
  m.def("compute_loop_jacobian", [](const Model& model, const Data& data) {
          Eigen::MatrixXd J(6 * model.nloops(), model.nv());
          computeLoopJacobian(model, data, J);
          return J;
        }, "model"_a, "data"_a,
        "The loop equations' derivative J (6 nloops x nv), unscaled: J qd = 0 for every admissible qd. "
        "Needs the placements.");
  m.def("compute_loop_jacobian", [](const Model& model, const Data& data, nb::object out) {
          OutArray a = outArray(out);
          OutMap J = outMap(a);
          computeLoopJacobian(model, data, J);
          return out;
        }, "model"_a, "data"_a, "out"_a, "The same written into `out` (a float64 array of that shape), which is returned.");
  m.def("compute_driven_jacobian", [](const Model& model, const Actuation& task, Data& data) {
          Eigen::MatrixXd J(model.nv(), task.nd());
          computeDrivenJacobian(model, task, data, J);
          return J;
        }, "model"_a, "task"_a, "data"_a,
        "S (nv x nd): qd = S qd_d, every variable's rate from the driven ones (column i belongs to "
        "task.driven_variables[i]). Needs a successful closure at the current q.");
  m.def("compute_driven_jacobian", [](const Model& model, const Actuation& task, Data& data, nb::object out) {
          OutArray a = outArray(out);
          OutMap J = outMap(a);
          computeDrivenJacobian(model, task, data, J);
          return out;
        }, "model"_a, "task"_a, "data"_a, "out"_a, "The same written into `out`, which is returned.");
  m.def("compute_tree_point_jacobian", [](const Model& model, const Data& data, int link, const Vector3& p) {
          Eigen::MatrixXd J(3, model.nv());
          computeTreePointJacobian(model, data, link, p, J);
          return J;
        }, "model"_a, "data"_a, "link"_a, "position"_a,
        "(3 x nv): the base-frame velocity of the point of link `link` at `position` (link frame) from "
        "the rates of every variable of the tree. Needs the placements.");
  m.def("compute_tree_frame_jacobian", [](const Model& model, const Data& data, int link, ReferenceFrame f) {
          Eigen::MatrixXd J(6, model.nv());
          computeTreeFrameJacobian(model, data, link, J, f);
          return J;
        }, "model"_a, "data"_a, "link"_a, "frame"_a = ReferenceFrame::Base,
        "(6 x nv): the link frame's (linear, angular) velocity, along the base or the link's axes, "
        "from the rates of every variable of the tree. Needs the placements.");
  m.def("compute_point_jacobian", [](const Model& model, const Actuation& task, Data& data, int link, const Vector3& p) {
          Eigen::MatrixXd J(3, task.nd());
          computePointJacobian(model, task, data, link, p, J);
          return J;
        }, "model"_a, "task"_a, "data"_a, "link"_a, "position"_a,
        "(3 x nd): the base-frame velocity of the point from the driven rates, the loops following. "
        "Needs a successful closure at the current q.");
  m.def("compute_point_jacobian", [](const Model& model, const Actuation& task, Data& data, int link,
                                     const Vector3& p, nb::object out) {
          OutArray a = outArray(out);
          OutMap J = outMap(a);
          computePointJacobian(model, task, data, link, p, J);
          return out;
        }, "model"_a, "task"_a, "data"_a, "link"_a, "position"_a, "out"_a,
        "The same written into `out`, which is returned.");
  m.def("compute_frame_jacobian", [](const Model& model, const Actuation& task, Data& data, int link, ReferenceFrame f) {
          Eigen::MatrixXd J(6, task.nd());
          computeFrameJacobian(model, task, data, link, J, f);
          return J;
        }, "model"_a, "task"_a, "data"_a, "link"_a, "frame"_a = ReferenceFrame::Base,
        "(6 x nd): the link frame's (linear, angular) velocity from the driven rates. Needs a "
        "successful closure at the current q.");
  m.def("compute_frame_jacobian", [](const Model& model, const Actuation& task, Data& data, int link,
                                     ReferenceFrame f, nb::object out) {
          OutArray a = outArray(out);
          OutMap J = outMap(a);
          computeFrameJacobian(model, task, data, link, J, f);
          return out;
        }, "model"_a, "task"_a, "data"_a, "link"_a, "frame"_a, "out"_a,
        "The same written into `out`, which is returned.");

  // ---- run configurations ----------------------------------------------------------------------
  nb::class_<RunConfig>(m, "RunConfig",
                        "A validated run configuration: the Model, its task, points, loads, motion, "
                        "estimates and solver settings (load_config).")
      .def_ro("path", &RunConfig::path, "The configuration file, as given.")
      .def_rw("name", &RunConfig::name, "The run's name.")
      .def_prop_ro("model", [](const RunConfig& c) -> const Model& { return c.model; }, nb::rv_policy::reference_internal,
                   "The mechanism.")
      .def_prop_ro("actuation", [](const RunConfig& c) -> const Actuation& { return c.actuation; },
                   nb::rv_policy::reference_internal, "The task: the joints of motion.driven driven.")
      .def_prop_ro("task", [](const RunConfig& c) -> const Actuation& { return c.actuation; },
                   nb::rv_policy::reference_internal, "The same as `actuation`.")
      .def_rw("points", &RunConfig::points, "Points of interest (a PointList, editable).")
      .def_rw("loads", &RunConfig::loads, "Constant loads (a LoadList, editable).")
      .def_rw("motion", &RunConfig::motion, "The driven motion, one DrivenMotion per driven variable (radians, lengths).")
      .def_rw("steps", &RunConfig::steps, "Number of steps.")
      .def_rw("q_start", &RunConfig::q_start, "Step-1 estimates of the unknowns (size nv; radians, lengths).")
      .def_rw("solver", &RunConfig::solver, "Loop closure settings.")
      .def_rw("output_directory", &RunConfig::output_directory, "output.directory, as given.")
      .def_rw("output_frame", &RunConfig::output_frame, "The frame of the tables' vectors.")
      .def_prop_ro(
          "output_tables",
          [](const RunConfig& c) {
            std::vector<std::string> n;
            for (Table t : c.output_tables) n.push_back(tableName(t));
            return n;
          },
          "output.tables: the tables written (names; empty: all).")
      .def_prop_ro("output_every", [](const RunConfig& c) { return c.output_every; },
                   "output.every: steps 1, 1 + n, ... are written and kept by run().")
      .def_prop_ro("output_format", [](const RunConfig& c) { return c.output_format == OutputFormat::Npy ? "npy" : "csv"; },
                   "output.format: 'csv' or 'npy' (how `mlrobot run` writes the tables; run() keeps arrays either way).")
      .def_prop_ro("checks", [](const RunConfig& c) { return c.checks; },
                   "solver.checks: the dynamics self-checks run on steps 1, 1 + n, ... (1: every step, 0: none); "
                   "the solver table's wrench_imbalance and power_residual are NaN on the others.")
      .def_prop_ro("length_unit", [](const RunConfig& c) { return c.units.length; }, "units.length (a label).")
      .def_prop_ro("angle_unit", [](const RunConfig& c) { return c.units.angle == AngleUnit::Degree ? "deg" : "rad"; },
                   "units.angle: 'deg' or 'rad' (the tables' joint positions).")
      .def_prop_ro(
          "point_names",
          [](const RunConfig& c) {
            std::vector<std::string> n;
            for (const auto& p : c.points) n.push_back(p.name);
            return n;
          },
          "Names of the points of interest.")
      .def("__repr__", [](const RunConfig& c) {
        return "RunConfig('" + c.path + "', steps=" + std::to_string(c.steps) + ")";
      });

  m.def("load_config", &loadRunConfig, "path"_a,
        "Reads and validates a run configuration (JSON, 'mlrobot': 1). Raises InputError "
        "('FILE: element: what', the CLI's message).");
  m.def(
      "read_config_text",
      [](const std::string& path) { return detail::readInputFile(path, "the file"); }, "path"_a,
      "The text of a run configuration, read as load_config reads it: a regular file of at most "
      "$MIXEDLOOP_MAX_INPUT_SIZE bytes (64 MiB by default); InputError otherwise.");
  m.def("parse_config", &parseRunConfig, "json_text"_a, "path"_a, "base_dir"_a,
        "The same from JSON text; `path` names it in messages, `base_dir` resolves `robot`.");
  m.def("load_urdf", &loadUrdfModel, "path"_a,
        "Reads a URDF robot (URDF+ <loop> elements close the loops) into a Model. Raises InputError.");
  m.def("describe_topology", &describeTopology, "config"_a,
        "The topology report of `mlrobot check`: tree, loops, driven and unknown variables, mobility.");
  m.def(
      "check_start_mobility",
      [](const RunConfig& c) {
        std::string msg;
        MobilityReport r = checkStartMobility(c, &msg);
        return std::make_pair(r, msg);
      },
      "config"_a, "The mobility check of the run's start: (MobilityReport, 'ok' or what is wrong).");
  m.def("format_number", nb::overload_cast<double>(&formatNumber), "x"_a,
        "The shortest text that reads back to the same float (the tables' number format).");

  // ---- whole runs ------------------------------------------------------------------------------
  nb::class_<TableLayout>(m, "TableLayout", "The shape of one step table in one step.")
      .def_prop_ro("name", [](const TableLayout& l) { return std::string(tableName(l.table)); },
                   "'joints', 'points', 'links', 'reactions' or 'solver'.")
      .def_ro("label_columns", &TableLayout::label_columns, "Label columns, e.g. ['joint', 'var'].")
      .def_ro("labels", &TableLayout::labels, "rows x label_columns labels, row-major (flat).")
      .def_ro("number_columns", &TableLayout::number_columns, "Number columns, e.g. ['q', 'qd', 'qdd'].")
      .def_ro("integer_columns", &TableLayout::integer_columns, "Per number column: written as an integer.")
      .def_ro("codes", &TableLayout::codes,
              "Per number column: [] or the texts its integer values stand for (value i is codes[i]; the "
              "solver table's 'note').")
      .def_prop_ro(
          "present",
          [](const TableLayout& l) {
            Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> p(l.rows(), l.columns());
            for (int r = 0; r < l.rows(); ++r)
              for (int c = 0; c < l.columns(); ++c)
                p(r, c) = l.present[static_cast<std::size_t>(r * l.columns() + c)];
            return p;
          },
          "(rows, columns) bools: false where the CSV field is empty (the value is NaN).")
      .def_prop_ro("rows", &TableLayout::rows, "Rows per step.")
      .def_prop_ro("columns", &TableLayout::columns, "Number columns.");

  nb::class_<TableArray>(m, "TableArray", "One table of a run in memory.")
      .def_ro("layout", &TableArray::layout, "The table's layout.")
      .def_ro("steps", &TableArray::steps, "Steps held.")
      .def_ro("every", &TableArray::every,
              "output.every: held step i (from 0) is run step 1 + i * every (1 for sweeps).")
      .def_ro("start_time", &TableArray::start_time, "A run on a trajectory: the time of step 1 (seconds).")
      .def_ro("time_step", &TableArray::time_step, "A run on a trajectory: seconds between steps (0: no time).")
      .def_prop_ro(
          "values",
          [](nb::handle self) {
            const TableArray& t = nb::cast<const TableArray&>(self);
            static const double dummy = 0.0;
            return ROArray(t.values.empty() ? &dummy : t.values.data(),
                           {static_cast<std::size_t>(t.steps), static_cast<std::size_t>(t.layout.rows()),
                            static_cast<std::size_t>(t.layout.columns())},
                           self);
          },
          "(steps, rows, columns): the numbers, NaN where the layout has none. A read-only view.");

  nb::class_<RunOutcome>(m, "RunOutcome", "What a run did.")
      .def_ro("steps_completed", &RunOutcome::steps_completed, "Complete steps.")
      .def_ro("failure", &RunOutcome::failure, "The failed closure (status OK when every step completed).")
      .def_ro("failed_step", &RunOutcome::failed_step, "The step that failed (0 if none).")
      .def_ro("mobility", &RunOutcome::mobility, "The mobility check on step 1.")
      .def_ro("message", &RunOutcome::message, "What went wrong, as the CLI prints it (empty if ok).")
      .def_ro("non_finite", &RunOutcome::non_finite,
              "The first result of the failed step that is not finite (the inputs overflow double precision), "
              "e.g. \"reactions of joint 'j2'\"; empty otherwise (failure.status is then OK).")
      .def_prop_ro("ok", &RunOutcome::ok, "Every step completed.");

  nb::class_<RunArrays>(m, "RunArrays", "A run kept in memory: its outcome and its tables.")
      .def_ro("outcome", &RunArrays::outcome, "The run's outcome.")
      .def(
          "table", [](const RunArrays& r, const std::string& name) -> const TableArray& { return r.table(tableFromName(name)); },
          nb::rv_policy::reference_internal, "name"_a, "The table of that name ('joints', ...).");
  m.def(
      "run_in_memory",
      [](const RunConfig& config, const std::vector<std::string>& keep) {
        const std::vector<Table> tables = tablesFromNames(keep);
        nb::gil_scoped_release release;
        return runInMemory(config, tables);
      },
      "config"_a, "keep"_a = std::vector<std::string>{},
      "Runs every step of `config` as `mlrobot run` does and keeps the tables in `keep` (all when "
      "empty) in memory. The GIL is released while it runs. Raises InputError for a mobility "
      "failure; a numerical failure is in the outcome.");

  // ---- sweeps ----------------------------------------------------------------------------------
  nb::class_<VariantOutcome> vo(m, "VariantOutcome", "How one variant of a sweep ended.");
  nb::enum_<VariantOutcome::Kind>(vo, "Kind", "OK, NUMERICAL (a dead point, no convergence), INVALID_INPUT or INTERNAL.")
      .value("OK", VariantOutcome::Kind::Ok)
      .value("NUMERICAL", VariantOutcome::Kind::Numerical)
      .value("INVALID_INPUT", VariantOutcome::Kind::InvalidInput)
      .value("INTERNAL", VariantOutcome::Kind::Internal, "a bug (please report it)");
  vo.def_ro("kind", &VariantOutcome::kind, "VariantOutcome.Kind.")
      .def_ro("steps_completed", &VariantOutcome::steps_completed, "Complete steps.")
      .def_ro("failed_step", &VariantOutcome::failed_step, "The step of a numerical failure (0 if none).")
      .def_ro("message", &VariantOutcome::message, "What went wrong, as the CLI prints it (empty if ok).")
      .def_prop_ro("ok", &VariantOutcome::ok, "The variant completed every step.")
      .def("__repr__", [](const VariantOutcome& o) {
        static const char* kinds[] = {"OK", "NUMERICAL", "INVALID_INPUT", "INTERNAL"};
        return std::string("VariantOutcome(") + kinds[static_cast<int>(o.kind)] +
               ", steps_completed=" + std::to_string(o.steps_completed) + ")";
      });

  nb::class_<SweepResult>(m, "SweepResult", "Every variant's tables, stacked.")
      .def_ro("parameter_paths", &SweepResult::parameter_paths, "The swept key paths.")
      .def_prop_ro(
          "parameter_values",
          [](nb::handle self) {
            const SweepResult& s = nb::cast<const SweepResult&>(self);
            static const double dummy = 0.0;
            return ROArray(s.parameter_values.empty() ? &dummy : s.parameter_values.data(),
                           {static_cast<std::size_t>(s.variants()), s.parameter_paths.size()}, self);
          },
          "(variants, parameters): each variant's values. A read-only view.")
      .def_ro("outcomes", &SweepResult::outcomes, "Per variant: its VariantOutcome.")
      .def_ro("steps", &SweepResult::steps, "Steps per variant (motion.steps).")
      .def_prop_ro("variants", &SweepResult::variants, "Number of variants.")
      .def(
          "table", [](const SweepResult& r, const std::string& name) -> const TableArray& { return r.table(tableFromName(name)); },
          nb::rv_policy::reference_internal, "name"_a,
          "The stacked table of that name: TableArray.steps is variants x steps.");

  m.def(
      "sweep_variant_count",
      [](const std::vector<std::string>& paths, const std::vector<std::vector<double>>& values,
         const std::string& combination) { return sweepVariantCount(makeSpec(paths, values, combination, 0, {})); },
      "paths"_a, "values"_a, "combination"_a = "grid", "The number of variants the parameters make.");
  m.def(
      "run_sweep",
      [](const std::string& config_path, const std::vector<std::string>& paths,
         const std::vector<std::vector<double>>& values, const std::string& combination, int threads,
         const std::vector<std::string>& keep, long long first_variant) {
        const SweepSpec spec = makeSpec(paths, values, combination, threads, keep, first_variant);
        nb::gil_scoped_release release;
        return runSweep(config_path, spec);
      },
      "config_path"_a, "paths"_a, "values"_a, "combination"_a = "grid", "threads"_a = 0,
      "keep"_a = std::vector<std::string>{}, "first_variant"_a = 0,
      "Runs every variant of the configuration at `config_path` on `threads` threads (0: every "
      "core), the GIL released. A failing variant is reported in its outcome. `first_variant` numbers "
      "the variants in messages (a part of a larger sweep).");
  m.def(
      "run_sweep_text",
      [](const std::string& json_text, const std::string& path, const std::string& base_dir,
         const std::vector<std::string>& paths, const std::vector<std::vector<double>>& values,
         const std::string& combination, int threads, const std::vector<std::string>& keep,
         long long first_variant) {
        const SweepSpec spec = makeSpec(paths, values, combination, threads, keep, first_variant);
        nb::gil_scoped_release release;
        return runSweep(json_text, path, base_dir, spec);
      },
      "json_text"_a, "path"_a, "base_dir"_a, "paths"_a, "values"_a, "combination"_a = "grid",
      "threads"_a = 0, "keep"_a = std::vector<std::string>{}, "first_variant"_a = 0,
      "The same from the configuration's text (`path` names it in messages, `base_dir` resolves `robot`).");

  // ---- benchmark helper ------------------------------------------------------------------------
  m.def("_step_loop", &stepLoop, "config"_a, "data"_a, "q"_a, "qd"_a, "qdd"_a, "steps"_a,
        "The C++ step loop without tables (set_driven_state, analyze_kinematics, compute_dynamics, "
        "check_dynamics), for bench/python/step_loop.py: (steps completed, sum of efforts).");
}
