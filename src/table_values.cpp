// The numbers of the step tables (DESIGN.md section 4).

#include <mixedloop/table_values.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mixedloop {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TableLayout makeLayout(Table t, std::vector<std::string> labels, std::vector<std::string> numbers)
{
  TableLayout l;
  l.table = t;
  l.label_columns = std::move(labels);
  l.number_columns = std::move(numbers);
  l.integer_columns.assign(l.number_columns.size(), false);
  l.codes.assign(l.number_columns.size(), {});
  return l;
}

void addRow(TableLayout& l, std::initializer_list<std::string> labels)
{
  l.labels.insert(l.labels.end(), labels);
  l.present.insert(l.present.end(), l.number_columns.size(), true);
}

/// The texts of the reactions' `indeterminate` column: code c names the components whose bit is
/// set in c (bit k for fx, fy, fz, mx, my, mz), e.g. "fz mx my"; code 0 is "".
std::vector<std::string> conventionCodes()
{
  static const char* names[6] = {"fx", "fy", "fz", "mx", "my", "mz"};
  std::vector<std::string> codes(64);
  for (int c = 1; c < 64; ++c)
    for (int k = 0; k < 6; ++k)
      if (c & (1 << k)) codes[static_cast<std::size_t>(c)] += (codes[static_cast<std::size_t>(c)].empty() ? "" : " ") + std::string(names[k]);
  return codes;
}

/// The code of the reaction components that a self-stress changes (data.reaction_freedom of one
/// joint, rotated by `r` into the table's frame): those where some freedom's change is above 1e-9
/// of its size at the joint; rounding leaves about 1e-16 in the others.
int conventionCode(const MatrixXTpl<double>& freedom, const Matrix3& r)
{
  int code = 0;
  for (Eigen::Index k = 0; k < freedom.cols(); ++k) {
    Vector6 d;
    d.head<3>() = r * freedom.col(k).head<3>();
    d.tail<3>() = r * freedom.col(k).tail<3>();
    const double size = d.norm();
    if (!(size > 0)) continue;
    for (int c = 0; c < 6; ++c)
      if (std::abs(d[c]) > 1e-9 * size) code |= 1 << c;
  }
  return code;
}

/// Writes x (rotated by R when `rotate`) at out[0..3).
template <typename V> double* put3(double* out, const V& x)
{
  out[0] = x[0];
  out[1] = x[1];
  out[2] = x[2];
  return out + 3;
}

}  // namespace

const char* tableName(Table t)
{
  switch (t) {
    case Table::Joints: return "joints";
    case Table::Points: return "points";
    case Table::Links: return "links";
    case Table::Reactions: return "reactions";
    case Table::Solver: return "solver";
    case Table::Count: break;
  }
  return "?";
}

Table tableFromName(const std::string& name)
{
  for (std::size_t t = 0; t < kTableCount; ++t)
    if (name == tableName(static_cast<Table>(t))) return static_cast<Table>(t);
  throw InputError("unknown table '" + name +
                   "' (expected joints, points, links, reactions or solver)");
}

TableValues::TableValues(const Model& model, const std::vector<Point>& points, const Units& units,
                         OutputFrame frame)
    : model_(model), points_(points), frame_(frame), angle_factor_(1.0 / units.toRadians())
{
  for (const auto& j : model.joints) {
    cylindrical_ = cylindrical_ || j.type == JointType::Cylindrical;
    extra_efforts_ = std::max(extra_efforts_, j.type == JointType::Cylindrical ? 0 : j.nq() - 1);
  }

  TableLayout& joints = layouts_[static_cast<std::size_t>(Table::Joints)];
  joints = makeLayout(Table::Joints, {"joint", "var"}, {"q", "qd", "qdd"});
  for (const Variable& v : model.variables) {
    const auto& j = model.joints[static_cast<std::size_t>(v.joint)];
    addRow(joints, {j.name, variableName(j.type, v)});
  }

  TableLayout& pts = layouts_[static_cast<std::size_t>(Table::Points)];
  pts = makeLayout(Table::Points, {"point", "link"},
                   {"x", "y", "z", "vx", "vy", "vz", "ax", "ay", "az"});
  for (const auto& p : points) addRow(pts, {p.name, model.links[static_cast<std::size_t>(p.link)].name});

  TableLayout& links = layouts_[static_cast<std::size_t>(Table::Links)];
  links = makeLayout(Table::Links, {"link"}, {"wx", "wy", "wz", "alpha_x", "alpha_y", "alpha_z"});
  for (int l = 1; l < model.nlinks(); ++l) addRow(links, {model.links[static_cast<std::size_t>(l)].name});

  TableLayout& reactions = layouts_[static_cast<std::size_t>(Table::Reactions)];
  std::vector<std::string> rcols{"fx", "fy", "fz", "mx", "my", "mz", "effort"};
  if (cylindrical_) rcols.push_back("effort_s");
  for (int k = 0; k < extra_efforts_; ++k) rcols.push_back("effort_" + std::to_string(k + 2));
  rcols.push_back("indeterminate");
  reactions = makeLayout(Table::Reactions, {"joint"}, rcols);
  const std::size_t indeterminate = rcols.size() - 1;
  reactions.integer_columns[indeterminate] = true;
  reactions.codes[indeterminate] = conventionCodes();
  for (const auto& j : model.joints) {
    addRow(reactions, {j.name});
    const std::size_t row = reactions.present.size() - rcols.size();
    reactions.present[row + 6] = j.nq() > 0;
    if (cylindrical_) reactions.present[row + 7] = j.type == JointType::Cylindrical;
    const std::size_t extra = row + (cylindrical_ ? 8 : 7);
    for (int k = 0; k < extra_efforts_; ++k)
      reactions.present[extra + static_cast<std::size_t>(k)] = j.type != JointType::Cylindrical && k + 1 < j.nq();
  }

  TableLayout& solver = layouts_[static_cast<std::size_t>(Table::Solver)];
  solver = makeLayout(Table::Solver, {"loop"},
                      {"iterations", "residual", "sigma_min", "wrench_imbalance", "power_residual",
                       "substeps", "note"});
  solver.integer_columns[kSolverIterations] = true;
  solver.integer_columns[kSolverSubsteps] = true;
  solver.integer_columns[kSolverNote] = true;
  solver.codes[kSolverNote] = {"", "change point"};
  for (const auto& l : model.loops) addRow(solver, {l.name});
  if (model.loops.empty()) {
    // No loop: the step's dynamics checks still get a row, with the loop fields empty.
    addRow(solver, {""});
    for (int c : {kSolverIterations, kSolverResidual, kSolverSigmaMin, kSolverSubsteps, kSolverNote})
      solver.present[static_cast<std::size_t>(c)] = false;
  }
}

void TableValues::fill(Table t, const Data& data, const VectorX& q, const VectorX& qd,
                       const VectorX& qdd, const DynamicsReport& dynamics, double* out) const
{
  switch (t) {
    case Table::Joints: return fillJoints(q, qd, qdd, out);
    case Table::Points: return fillPoints(data, out);
    case Table::Links: return fillLinks(data, out);
    case Table::Reactions: return fillReactions(data, out);
    case Table::Solver: return fillSolver(data, dynamics, out);
    case Table::Count: break;
  }
}

std::pair<int, int> effortCell(const Model& model, int variable)
{
  const Variable& var = model.variables[static_cast<std::size_t>(variable)];
  const auto& joint = model.joints[static_cast<std::size_t>(var.joint)];
  // fx fy fz mx my mz effort [effort_s] [effort_2 [effort_3]]
  if (var.index == 0) return {var.joint, 6};
  if (joint.type == JointType::Cylindrical) return {var.joint, 7};
  bool cylindrical = false;
  for (const auto& j : model.joints) cylindrical = cylindrical || j.type == JointType::Cylindrical;
  return {var.joint, (cylindrical ? 7 : 6) + var.index};
}

StepValues TableValues::makeStepValues() const
{
  StepValues v;
  for (std::size_t t = 0; t < kTableCount; ++t) v.numbers[t].assign(static_cast<std::size_t>(layouts_[t].size()), kNaN);
  return v;
}

void TableValues::fillStep(const Data& data, const VectorX& q, const VectorX& qd, const VectorX& qdd,
                           const DynamicsReport& dynamics, StepValues& out) const
{
  for (std::size_t t = 0; t < kTableCount; ++t) {
    if (out.numbers[t].size() != static_cast<std::size_t>(layouts_[t].size()))
      throw std::invalid_argument(std::string("TableValues::fillStep: the ") + tableName(static_cast<Table>(t)) +
                                  " numbers do not have the table's size (use makeStepValues)");
    fill(static_cast<Table>(t), data, q, qd, qdd, dynamics, out.numbers[t].data());
  }
}

namespace {

/// The quantity a number column of a table is part of, for messages ("velocity", "reactions").
std::string quantityOf(Table t, const std::string& column)
{
  switch (t) {
    case Table::Joints: return column == "q" ? "position" : column == "qd" ? "velocity" : "acceleration";
    case Table::Points:
      return column[0] == 'v' ? "velocity" : column[0] == 'a' ? "acceleration" : "position";
    case Table::Links: return column[0] == 'w' ? "angular velocity" : "angular acceleration";
    case Table::Reactions: return column.rfind("effort", 0) == 0 ? "effort" : "reactions";
    case Table::Solver: return column;
    case Table::Count: break;
  }
  return column;
}

}  // namespace

std::string TableValues::rowName(Table t, int row, const std::string& column) const
{
  const TableLayout& l = layout(t);
  const std::string name = "'" + l.labels[static_cast<std::size_t>(row) * l.label_columns.size()] + "'";
  switch (t) {
    case Table::Joints: {
      const Variable& v = model_.variables[static_cast<std::size_t>(row)];
      const auto& j = model_.joints[static_cast<std::size_t>(v.joint)];
      return "of joint " + name + (j.nq() > 1 ? std::string(".") + variableName(j.type, v) : "");
    }
    case Table::Points: return "of point " + name;
    case Table::Links: return "of link " + name;
    case Table::Reactions: {
      if (column == "effort_s") return "of joint " + name + ".s";
      if (column.rfind("effort_", 0) != 0) return "of joint " + name;
      const auto& j = model_.joints[static_cast<std::size_t>(row)];
      const int k = std::stoi(column.substr(7)) - 1;
      return "of joint " + name + "." + variableName(j.type, model_.variables[static_cast<std::size_t>(j.var_first + k)]);
    }
    case Table::Solver: return model_.loops.empty() ? "" : "of loop " + name;
    case Table::Count: break;
  }
  return name;
}

std::string TableValues::firstNonFinite(const StepValues& values) const
{
  for (std::size_t t = 0; t < kTableCount; ++t) {
    const TableLayout& l = layouts_[t];
    const std::vector<double>& v = values.numbers[t];
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (std::isfinite(v[i]) || !l.present[i]) continue;
      const int row = static_cast<int>(i / static_cast<std::size_t>(l.columns()));
      const std::string& column = l.number_columns[i % static_cast<std::size_t>(l.columns())];
      if (l.table == Table::Solver && (column == "wrench_imbalance" || column == "power_residual")) {
        if (!values.checked && std::isnan(v[i])) continue;  // solver.checks: not checked on this step
        return column + " (the dynamics self-check)";
      }
      if (l.table == Table::Reactions && column == "indeterminate" && std::isnan(v[i]))
        continue;  // computeReactionFreedoms did not run after this step's dynamics
      const std::string of = rowName(l.table, row, column);
      return quantityOf(l.table, column) + (of.empty() ? "" : " " + of);
    }
  }
  return {};
}

void TableValues::fillJoints(const VectorX& q, const VectorX& qd, const VectorX& qdd, double* out) const
{
  for (int v = 0; v < model_.nv(); ++v) {
    const bool angle = isAngle(model_.variables[static_cast<std::size_t>(v)].kind);
    *out++ = angle ? q[v] * angle_factor_ : q[v];
    *out++ = qd[v];
    *out++ = qdd[v];
  }
}

void TableValues::fillPoints(const Data& data, double* out) const
{
  for (const Point& p : points_) {
    const PointState ps = pointState(model_, data, p);
    if (frame_ == OutputFrame::Link) {
      const Transform& oMl = data.oMi[static_cast<std::size_t>(p.link)];
      const Matrix3 lRo = oMl.linear().transpose();
      out = put3(out, Vector3(lRo * (ps.position - oMl.translation())));
      out = put3(out, Vector3(lRo * ps.velocity));
      out = put3(out, Vector3(lRo * ps.acceleration));
    } else {
      out = put3(out, ps.position);
      out = put3(out, ps.velocity);
      out = put3(out, ps.acceleration);
    }
  }
}

void TableValues::fillLinks(const Data& data, double* out) const
{
  for (int l = 1; l < model_.nlinks(); ++l) {
    const std::size_t li = static_cast<std::size_t>(l);
    const Vector3 w = data.v[li].tail<3>();
    const Vector3 alpha = data.a[li].tail<3>();
    if (frame_ == OutputFrame::Link) {
      const Matrix3 lRo = data.oMi[li].linear().transpose();
      out = put3(out, Vector3(lRo * w));
      out = put3(out, Vector3(lRo * alpha));
    } else {
      out = put3(out, w);
      out = put3(out, alpha);
    }
  }
}

void TableValues::fillReactions(const Data& data, double* out) const
{
  for (int j = 0; j < model_.njoints(); ++j) {
    const auto ji = static_cast<std::size_t>(j);
    const auto& joint = model_.joints[ji];
    const Vector6& r = data.reaction[ji];
    const bool link_frame = frame_ == OutputFrame::Link;
    const Matrix3 cRo = link_frame ? Matrix3(data.oMi[static_cast<std::size_t>(joint.child)].linear().transpose())
                                   : Matrix3::Identity();
    if (link_frame) {
      out = put3(out, Vector3(cRo * r.head<3>()));
      out = put3(out, Vector3(cRo * r.tail<3>()));
    } else {
      out = put3(out, r.head<3>());
      out = put3(out, r.tail<3>());
    }
    // effort: the torque of a revolute or cylindrical joint, the force of a prismatic one, the
    // first variable's of a universal or spherical joint (effort_2, effort_3: the others').
    *out++ = joint.nq() > 0 ? data.effort[joint.var_first] : kNaN;
    if (cylindrical_) *out++ = joint.type == JointType::Cylindrical ? data.effort[joint.var_s] : kNaN;
    for (int k = 1; k <= extra_efforts_; ++k)
      *out++ = joint.type != JointType::Cylindrical && k < joint.nq() ? data.effort[joint.var_first + k] : kNaN;
    // indeterminate: empty unless computeReactionFreedoms ran after the step's computeDynamics.
    *out++ = data.reaction_freedom_current && ji < data.reaction_freedom.size()
                 ? conventionCode(data.reaction_freedom[ji], cRo)
                 : kNaN;
  }
}

void TableValues::fillSolver(const Data& data, const DynamicsReport& dynamics, double* out) const
{
  for (std::size_t l = 0; l < model_.loops.size(); ++l) {
    const auto& r = data.loops[l];
    *out++ = r.iterations;
    *out++ = r.residual;
    *out++ = r.sigma_min;
    *out++ = dynamics.wrench_imbalance;
    *out++ = dynamics.power_residual;
    *out++ = r.substeps;
    *out++ = r.change_point ? kNoteChangePoint : kNoteNone;
  }
  if (model_.loops.empty()) {
    *out++ = kNaN;
    *out++ = kNaN;
    *out++ = kNaN;
    *out++ = dynamics.wrench_imbalance;
    *out++ = dynamics.power_residual;
    *out++ = kNaN;
    *out++ = kNaN;
  }
}

}  // namespace mixedloop
