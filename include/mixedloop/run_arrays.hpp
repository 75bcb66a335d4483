#pragma once
// A run kept in memory: the same steps and numbers as `mlrobot run` writes (runAnalysis), held as
// arrays per table (for Python, sweeps, and programs that use the results directly).

#include <mixedloop/table_values.hpp>

#include <array>
#include <vector>

namespace mixedloop {

/// One table of a run: layout, and values[(step * rows + row) * columns + column] for the
/// steps_completed steps (NaN where the layout has no value).
struct TableArray {
  TableLayout layout;
  int steps = 0;  ///< steps held: step i (from 0) is run step 1 + i * every
  int every = 1;  ///< output.every
  std::vector<double> values;
  double at(int step, int row, int column) const
  {
    return values[(static_cast<std::size_t>(step) * static_cast<std::size_t>(layout.rows()) +
                   static_cast<std::size_t>(row)) * static_cast<std::size_t>(layout.columns()) +
                  static_cast<std::size_t>(column)];
  }
};

/// What a run in memory gives: its outcome (as runAnalysis) and the tables of its complete steps.
struct RunArrays {
  RunOutcome outcome;
  std::array<TableArray, kTableCount> tables;
  const TableArray& table(Table t) const { return tables[static_cast<std::size_t>(t)]; }
};

/// Runs every step of `config` as runAnalysis does and keeps the tables in memory (nothing is
/// written), the same steps as the files: every output.every-th. Only the tables in `keep` are
/// filled (by default those of output.tables, all when it is not given); the others keep their
/// layout with no steps. A mobility failure throws InputError; a numerical failure stops the run and is
/// reported in the outcome, with the complete steps before it in the tables.
RunArrays runInMemory(const RunConfig& config, const std::vector<Table>& keep = {});

}  // namespace mixedloop
