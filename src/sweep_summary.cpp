// The summary table of a sweep (sweep.hpp, writeSweepSummary).

#include <mixedloop/sweep.hpp>
#include <mixedloop/tables.hpp>

#include "output_files.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <unistd.h>

namespace mixedloop {
namespace {

const char* statusName(VariantOutcome::Kind k)
{
  switch (k) {
    case VariantOutcome::Kind::Ok: return "ok";
    case VariantOutcome::Kind::Numerical: return "numerical";
    case VariantOutcome::Kind::InvalidInput: return "invalid input";
    case VariantOutcome::Kind::Internal: return "internal";
  }
  return "?";
}

std::string number(double x) { return std::isnan(x) ? std::string() : formatNumber(x); }

}  // namespace

void writeSweepSummary(const SweepResult& result, const RunConfig& base, const std::string& path)
{
  const TableArray& reactions = result.table(Table::Reactions);
  const TableArray& solver = result.table(Table::Solver);
  if (reactions.values.empty() || solver.values.empty())
    throw std::invalid_argument("writeSweepSummary: the sweep did not keep the reactions and solver tables");
  const auto& driven = base.actuation.driven_variables;

  std::string text = "variant";
  for (const auto& p : result.parameter_paths) text += "," + csvField(p);
  text += ",status,steps,failed_step";
  for (int v : driven) {
    const Variable& var = base.model.variables[static_cast<std::size_t>(v)];
    const auto& joint = base.model.joints[static_cast<std::size_t>(var.joint)];
    std::string name = joint.name;
    if (joint.nq() > 1) name += std::string(".") + variableName(joint.type, var);
    text += "," + csvField("peak_effort:" + name);
  }
  text += ",sigma_min,residual_max,message\n";

  const std::size_t np = result.parameter_paths.size();
  const int rrows = reactions.layout.rows(), rcols = reactions.layout.columns();
  const int srows = solver.layout.rows(), scols = solver.layout.columns();
  for (int v = 0; v < result.variants(); ++v) {
    const VariantOutcome& o = result.outcomes[static_cast<std::size_t>(v)];
    text += std::to_string(v);
    for (std::size_t p = 0; p < np; ++p) text += "," + formatNumber(result.parameter_values[static_cast<std::size_t>(v) * np + p]);
    text += std::string(",") + statusName(o.kind) + "," + std::to_string(o.steps_completed) + "," +
            (o.failed_step > 0 ? std::to_string(o.failed_step) : std::string());
    const std::size_t first = static_cast<std::size_t>(v) * static_cast<std::size_t>(result.steps);
    const auto steps = static_cast<std::size_t>(o.steps_completed);
    for (int d : driven) {
      const auto cell = effortCell(base.model, d);
      double peak = std::nan("");
      for (std::size_t k = 0; k < steps; ++k) {
        const double e = std::abs(reactions.values[((first + k) * static_cast<std::size_t>(rrows) + static_cast<std::size_t>(cell.first)) * static_cast<std::size_t>(rcols) + static_cast<std::size_t>(cell.second)]);
        if (!(e <= peak)) peak = e;
      }
      text += "," + number(peak);
    }
    double sigma = std::nan(""), residual = std::nan("");
    for (std::size_t k = 0; k < steps; ++k)
      for (int r = 0; r < srows; ++r) {
        const double* row = &solver.values[((first + k) * static_cast<std::size_t>(srows) + static_cast<std::size_t>(r)) * static_cast<std::size_t>(scols)];
        if (std::isnan(row[2])) continue;  // a model without loops
        if (!(row[2] >= sigma)) sigma = row[2];
        if (!(row[1] <= residual)) residual = row[1];
      }
    text += "," + number(sigma) + "," + number(residual) + "," + csvField(o.message) + "\n";
  }

  // Through a temporary created exclusively beside it (never through a symlink) and renamed over
  // it: a sweep that is stopped or fails to write leaves the previous sweep.csv, never half of one.
  namespace fs = std::filesystem;
  const fs::path target(path);
  const std::string name = target.filename().string();
  detail::OutputDirectory dir(target.has_parent_path() ? target.parent_path().string() : std::string("."));
  dir.removeTemporaries({name}, false);  // those of sweeps that were killed
  dir.checkReplaceable(name);
  std::string temporary;
  const int fd = dir.createTemporary(name, temporary);
  int e = detail::writeAll(fd, text.data(), text.size());
  if (::close(fd) != 0 && e == 0) e = errno;
  if (e == 0) e = dir.renameInto(temporary, name);
  if (e != 0) {
    dir.remove(temporary);
    detail::throwOutputError(path, "cannot write", e);
  }
}

}  // namespace mixedloop
