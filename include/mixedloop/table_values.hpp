#pragma once
// The numbers of the step tables (DESIGN.md section 4) apart from how they are written: the rows a
// table has in each step, its label and number columns, and the numbers of one step. The CSV
// tables (tables.hpp), the in-memory runs (run_arrays.hpp) and the Python package print or keep
// these same values, so they agree to the bit.

#include <mixedloop/io.hpp>

#include <array>
#include <string>
#include <utility>
#include <vector>

namespace mixedloop {

// Table, kTableCount, tableName and tableFromName are in io.hpp (RunConfig names the tables).

/// The shape of one table in one step: `rows()` rows, each with label fields (names, as in the CSV
/// before the numbers) and numbers. Every step has the same rows.
struct TableLayout {
  Table table = Table::Joints;
  std::vector<std::string> label_columns;   ///< e.g. {"joint", "var"}
  std::vector<std::string> labels;          ///< rows() x label_columns, row-major, unquoted
  std::vector<std::string> number_columns;  ///< e.g. {"q", "qd", "qdd"}
  std::vector<bool> integer_columns;        ///< per number column: written as an integer
  /// Per number column: empty, or the texts its integer values stand for (value i is codes[i]),
  /// which the CSV writes instead of the number (solver.csv's `note`).
  std::vector<std::vector<std::string>> codes;
  /// rows() x columns(), row-major: false where the CSV field is empty (the value is then NaN:
  /// the effort of a fixed joint, the loop fields of a model without loops).
  std::vector<bool> present;
  int rows() const { return label_columns.empty() ? 0 : static_cast<int>(labels.size() / label_columns.size()); }
  int columns() const { return static_cast<int>(number_columns.size()); }
  int size() const { return rows() * columns(); }  ///< numbers per step
};

/// Where the effort of variable `variable` of `model` is in the reactions table: (row, column).
/// The row is its joint's; the column `effort`, or `effort_s` for the s of a cylindrical joint.
std::pair<int, int> effortCell(const Model& model, int variable);

/// The solver table's number columns, in order.
enum SolverColumn {
  kSolverIterations,
  kSolverResidual,
  kSolverSigmaMin,
  kSolverWrenchImbalance,
  kSolverPowerResidual,
  kSolverSubsteps,  ///< continuation substeps the step took (LoopReport::substeps)
  kSolverNote,      ///< a code of the layout's codes: kNoteNone, kNoteChangePoint
};
/// The codes of solver.csv's `note` column.
enum SolverNote { kNoteNone = 0, kNoteChangePoint = 1 };

/// The numbers of every table for one step, as TableValues::fillStep writes them: numbers[t] holds
/// layout(t).size() values, row-major.
struct StepValues {
  std::array<std::vector<double>, kTableCount> numbers;
  /// Whether the step's dynamics self-checks ran (solver.checks): when false, the solver table's
  /// wrench_imbalance and power_residual are NaN (empty in the CSV) and not a non-finite result.
  bool checked = true;
  const double* of(Table t) const { return numbers[static_cast<std::size_t>(t)].data(); }
};

/// The tables of one model, points, units and frame: their layouts, and the numbers of a step.
class TableValues {
 public:
  /// `model` and `points` must outlive this object.
  TableValues(const Model& model, const std::vector<Point>& points, const Units& units,
              OutputFrame frame);

  const TableLayout& layout(Table t) const { return layouts_[static_cast<std::size_t>(t)]; }

  /// Writes the numbers of table t for the state after analyzeKinematics and computeDynamics
  /// (`dynamics` the step's checkDynamics report) into out[0 .. layout(t).size()), row-major;
  /// NaN where the layout has no value. Joint positions are in `units.angle` (theta) and lengths,
  /// vectors in the base frame or the link's (`frame`). Allocates nothing.
  void fill(Table t, const Data& data, const VectorX& q, const VectorX& qd, const VectorX& qdd,
            const DynamicsReport& dynamics, double* out) const;

  /// A StepValues sized for these tables (the one allocation; fillStep allocates nothing).
  StepValues makeStepValues() const;
  /// fill() for every table. `out` comes from makeStepValues().
  void fillStep(const Data& data, const VectorX& q, const VectorX& qd, const VectorX& qdd,
                const DynamicsReport& dynamics, StepValues& out) const;
  /// The first value of `values` that is present in the layout and not finite, in the order of the
  /// tables (joints, points, links, reactions, solver) and of their rows and columns, named as a
  /// quantity: "velocity of joint 'j2'", "position of point 'P'", "angular velocity of link
  /// 'coupler'", "reactions of joint 'j1'", "effort of joint 'j1'", "residual of loop 'j4'",
  /// "wrench_imbalance (the dynamics self-check)"; "" when every one is finite. The self-check
  /// columns of a step that was not checked (`values.checked` false) may be NaN. Allocates nothing
  /// unless one is found.
  std::string firstNonFinite(const StepValues& values) const;

 private:
  void fillJoints(const VectorX& q, const VectorX& qd, const VectorX& qdd, double* out) const;
  void fillPoints(const Data& data, double* out) const;
  void fillLinks(const Data& data, double* out) const;
  void fillReactions(const Data& data, double* out) const;
  void fillSolver(const Data& data, const DynamicsReport& dynamics, double* out) const;
  /// "of joint 'j2'" (".theta", ".s", ".rx", ... after the name of a joint of several variables), "of point 'P'", "of loop
  /// 'j4'" ("" for the solver row of a model without loops).
  std::string rowName(Table t, int row, const std::string& column) const;

  const Model& model_;
  const std::vector<Point>& points_;
  OutputFrame frame_;
  double angle_factor_;  ///< from radians to units.angle
  bool cylindrical_ = false;  ///< the reactions table has effort_s
  int extra_efforts_ = 0;     ///< effort_2 (universal, spherical), effort_3 (spherical)
  std::array<TableLayout, kTableCount> layouts_;
};

}  // namespace mixedloop
