// The step tables (DESIGN.md section 4): CSV, or NumPy .npy arrays described in run.json.

#include <mixedloop/errors.hpp>
#include <mixedloop/tables.hpp>
#include <mixedloop/version.hpp>

#include "npy_format.hpp"
#include "output_files.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <stdexcept>

#include <unistd.h>

namespace mixedloop {

char* formatNumber(char* first, char* last, double x)
{
  const std::to_chars_result r = std::to_chars(first, last, x);
  return r.ec == std::errc() ? r.ptr : first;
}

std::string formatNumber(double x)
{
  char buf[32];
  return std::string(buf, formatNumber(buf, buf + sizeof buf, x));
}

std::string csvField(const std::string& s)
{
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

void StepTables::Buffer::reserve(std::size_t n)
{
  if (n > data_.size()) data_.resize(n);
}

void StepTables::Buffer::grow(std::size_t need)
{
  std::size_t n = std::max<std::size_t>(data_.size(), 256);
  while (n < need) n *= 2;
  data_.resize(n);
}

void StepTables::Buffer::put(const char* s, std::size_t n)
{
  if (size_ + n > data_.size()) grow(size_ + n);
  std::memcpy(data_.data() + size_, s, n);
  size_ += n;
}

void StepTables::Buffer::putNumber(double x)
{
  constexpr std::size_t max_chars = 32;
  if (size_ + max_chars > data_.size()) grow(size_ + max_chars);
  char* first = data_.data() + size_;
  size_ = static_cast<std::size_t>(formatNumber(first, first + max_chars, x) - data_.data());
}

void StepTables::Buffer::putInt(long long x)
{
  constexpr std::size_t max_chars = 24;
  if (size_ + max_chars > data_.size()) grow(size_ + max_chars);
  char* first = data_.data() + size_;
  size_ = static_cast<std::size_t>(std::to_chars(first, first + max_chars, x).ptr - data_.data());
}

const char* StepTables::fileName(Table t, OutputFormat format)
{
  const bool npy = format == OutputFormat::Npy;
  switch (t) {
    case Table::Joints: return npy ? "joints.npy" : "joints.csv";
    case Table::Points: return npy ? "points.npy" : "points.csv";
    case Table::Links: return npy ? "links.npy" : "links.csv";
    case Table::Reactions: return npy ? "reactions.npy" : "reactions.csv";
    case Table::Solver: return npy ? "solver.npy" : "solver.csv";
    case Table::Count: break;
  }
  return "?";
}

const char* StepTables::header(Table t, bool cylindrical)
{
  switch (t) {
    case Table::Joints: return "step,joint,var,q,qd,qdd\n";
    case Table::Points: return "step,point,link,x,y,z,vx,vy,vz,ax,ay,az\n";
    case Table::Links: return "step,link,wx,wy,wz,alpha_x,alpha_y,alpha_z\n";
    case Table::Reactions:
      return cylindrical ? "step,joint,fx,fy,fz,mx,my,mz,effort,effort_s,indeterminate\n"
                         : "step,joint,fx,fy,fz,mx,my,mz,effort,indeterminate\n";
    case Table::Solver:
      return "step,loop,iterations,residual,sigma_min,wrench_imbalance,power_residual,substeps,note\n";
    case Table::Count: break;
  }
  return "";
}

StepTables::StepTables(const Model& model, const std::vector<Point>& points, const Units& units,
                       OutputFrame frame)
    : values_(model, points, units, frame),
      row_labels_(kTableCount),
      buffers_(kTableCount),
      fds_(kTableCount, -1),
      temporaries_(kTableCount),
      committed_bytes_(kTableCount, 0)
{
  units_ = units;
  written_.fill(true);
  for (std::size_t t = 0; t < kTableCount; ++t) {
    const TableLayout& l = values_.layout(static_cast<Table>(t));
    // Room for one step: the step (and time), the labels, and at most 32 characters per number.
    std::size_t step_bytes = 0;
    for (int r = 0; r < l.rows(); ++r) {
      std::string labels;
      for (std::size_t c = 0; c < l.label_columns.size(); ++c)
        labels += csvField(l.labels[static_cast<std::size_t>(r) * l.label_columns.size() + c]) + ",";
      step_bytes += 56 + labels.size() + 33 * static_cast<std::size_t>(l.columns());
      row_labels_[t].push_back(std::move(labels));
    }
    // A buffer holds up to a block plus one step before it is written.
    buffers_[t].reserve(std::max<std::size_t>(step_bytes, 256) + kBlockBytes);
  }
  numbers_ = values_.makeStepValues();
}

StepTables::~StepTables()
{
  if (!open_) return;
  try {
    stop(last_step_ + 1, "the run ended without closing its tables (an exception or an early return)");
  } catch (const std::exception&) {
    // A destructor cannot report it; close() or stop() called by the owner does.
  }
}

void StepTables::select(const std::vector<Table>& tables, int every)
{
  if (open_) throw std::logic_error("StepTables::select: the tables are open");
  if (every < 1) throw std::invalid_argument("StepTables::select: every must be at least 1");
  for (std::size_t t = 0; t < kTableCount; ++t)
    written_[t] = tables.empty() || std::find(tables.begin(), tables.end(), static_cast<Table>(t)) != tables.end();
  every_ = every;
}

void StepTables::setTime(double start, double time_step)
{
  if (open_) throw std::logic_error("StepTables::setTime: the tables are open");
  if (!(time_step > 0) || !std::isfinite(start) || !std::isfinite(time_step))
    throw std::invalid_argument("StepTables::setTime: expected a finite start and a positive time step");
  time_start_ = start;
  time_step_ = time_step;
}

void StepTables::setFormat(OutputFormat format)
{
  if (open_) throw std::logic_error("StepTables::setFormat: the tables are open");
  if (format != OutputFormat::Csv && format != OutputFormat::Npy)
    throw std::invalid_argument("StepTables::setFormat: not a format");
  format_ = format;
}

void StepTables::findNpyAbsent()
{
  const std::size_t prefix = time_step_ > 0 ? 2 : 1;
  for (std::size_t t = 0; t < kTableCount; ++t) {
    const TableLayout& l = values_.layout(static_cast<Table>(t));
    const std::size_t columns = static_cast<std::size_t>(l.columns());
    npy_absent_[t].clear();
    for (std::size_t i = 0; i < l.present.size(); ++i)
      if (!l.present[i]) npy_absent_[t].push_back(((i / columns) * (prefix + columns) + prefix + i % columns) * sizeof(double));
  }
}

std::string StepTables::fileHeader(std::size_t t, long long rows) const
{
  const TableLayout& l = values_.layout(static_cast<Table>(t));
  if (format_ == OutputFormat::Npy)
    return detail::npyHeader(rows, (time_step_ > 0 ? 2 : 1) + static_cast<long long>(l.columns()));
  std::string h = time_step_ > 0 ? "step,time" : "step";
  for (const auto& c : l.label_columns) h += "," + c;
  for (const auto& c : l.number_columns) h += "," + c;
  return h + "\n";
}

void StepTables::open(const std::string& directory)
{
  if (open_) stop(last_step_ + 1, "the tables were opened again");
  // This run's names (the manifest last), then the other format's, whose temporaries go too.
  std::vector<std::string> names;
  for (std::size_t t = 0; t < kTableCount; ++t) names.push_back(fileName(static_cast<Table>(t), format_));
  names.push_back(manifestName());
  std::vector<std::string> every_name = names;
  for (std::size_t t = 0; t < kTableCount; ++t)
    every_name.push_back(fileName(static_cast<Table>(t), format_ == OutputFormat::Npy ? OutputFormat::Csv : OutputFormat::Npy));
  dir_ = std::make_unique<detail::OutputDirectory>(directory);  // InputError if it cannot be made
  try {
    dir_->lock();
    dir_->removeTemporaries(every_name, true);  // under the lock, any is a killed run's
    for (std::size_t t = 0; t < names.size(); ++t)
      if (t >= kTableCount || written_[t]) dir_->checkReplaceable(names[t]);
    for (std::size_t t = 0; t < kTableCount; ++t) {
      if (!written_[t]) continue;
      fds_[t] = dir_->createTemporary(names[t], temporaries_[t]);
      const std::string h = fileHeader(t, 0);
      if (const int e = detail::writeAll(fds_[t], h.data(), h.size()))
        detail::throwOutputError(dir_->pathOf(names[t]), "cannot write", e);
      committed_bytes_[t] = static_cast<long long>(h.size());
      buffers_[t].clear();
    }
  } catch (...) {
    discard();
    dir_.reset();  // releases the lock
    throw;
  }
  findNpyAbsent();  // after setTime, which moves the numbers in a row
  steps_committed_ = steps_buffered_ = 0;
  last_step_ = last_committed_step_ = 0;
  open_ = true;
}

void StepTables::writeStep(int step, const Data& data, const VectorX& q, const VectorX& qd,
                           const VectorX& qdd, const DynamicsReport& dynamics)
{
  values_.fillStep(data, q, qd, qdd, dynamics, numbers_);
  writeStep(step, numbers_);
}

void StepTables::writeStep(int step, const StepValues& numbers)
{
  for (std::size_t t = 0; t < kTableCount; ++t)
    if (numbers.numbers[t].size() != static_cast<std::size_t>(values_.layout(static_cast<Table>(t)).size()))
      throw std::invalid_argument(std::string("StepTables::writeStep: the ") + tableName(static_cast<Table>(t)) +
                                  " numbers do not have the table's size (use values().makeStepValues)");
  // "step," once for every row of the step.
  step_prefix_size_ = static_cast<std::size_t>(
      std::to_chars(step_prefix_, step_prefix_ + sizeof step_prefix_ - 1, step).ptr - step_prefix_);
  step_prefix_[step_prefix_size_++] = ',';
  if (time_step_ > 0) {
    char* end = formatNumber(step_prefix_ + step_prefix_size_, step_prefix_ + sizeof step_prefix_ - 1,
                             time_start_ + double(step - 1) * time_step_);
    step_prefix_size_ = static_cast<std::size_t>(end - step_prefix_);
    step_prefix_[step_prefix_size_++] = ',';
  }
  if (format_ == OutputFormat::Npy) {
    for (std::size_t t = 0; t < kTableCount; ++t)
      if (written_[t]) formatNpy(t, numbers.numbers[t].data(), step);
  } else {
    for (std::size_t t = 0; t < kTableCount; ++t)
      if (written_[t]) format(t, numbers.numbers[t].data());
  }
  // The step is complete: the buffers hold whole steps only. Once one of them holds a block, all
  // go to their files, so that every file ends on the same step; a failed step or an exception
  // leaves the steps before it and nothing half.
  ++steps_buffered_;
  last_step_ = step;
  for (std::size_t t = 0; t < kTableCount; ++t)
    if (buffers_[t].size() >= kBlockBytes) {
      flushAll(step);
      break;
    }
}

void StepTables::flushAll(int step)
{
  if (!open_) {  // tables never opened: nothing to write to
    for (auto& b : buffers_) b.clear();
    return;
  }
  for (std::size_t t = 0; t < kTableCount; ++t) {
    const Buffer& b = buffers_[t];
    if (b.size() == 0) continue;
    if (const int e = detail::writeAll(fds_[t], b.data(), b.size())) fail(t, e, step);
  }
  for (std::size_t t = 0; t < kTableCount; ++t) {
    committed_bytes_[t] += static_cast<long long>(buffers_[t].size());
    buffers_[t].clear();
  }
  steps_committed_ = steps_buffered_;
  last_committed_step_ = last_step_;
}

void StepTables::fail(std::size_t t, int error, int step)
{
  const std::string table = dir_->pathOf(fileName(static_cast<Table>(t), format_));
  const std::string manifest = dir_->pathOf(manifestName());
  const std::string what = table + ": cannot write: " + std::strerror(error);
  // Back to the last step every file holds: what a failed write left of a block goes, and so do
  // the steps that the other tables received in the same round.
  for (auto& b : buffers_) b.clear();
  steps_buffered_ = steps_committed_;
  for (std::size_t u = 0; u < kTableCount; ++u) {
    if (!written_[u] || ::ftruncate(fds_[u], static_cast<off_t>(committed_bytes_[u])) == 0) continue;
    const int e = errno;
    const std::string name = dir_->pathOf(fileName(static_cast<Table>(u), format_));
    discard();
    dir_.reset();
    open_ = false;
    throw OutputError(what + " (at step " + std::to_string(step) + "), and " + name +
                          " could not be cut back to its complete steps: " + std::strerror(e) +
                          "; nothing was put in place (the previous tables, if any, are unchanged)",
                      error);
  }
  const std::string kept = steps_committed_ == 0 ? std::string("no step is complete in the tables")
                           : every_ == 1 ? "steps 1-" + std::to_string(last_committed_step_) + " are complete in the tables"
                                         : "steps 1-" + std::to_string(last_committed_step_) + ", one in every " +
                                               std::to_string(every_) + ", are complete in the tables";
  const std::string why = what + " (at step " + std::to_string(step) + ")";
  const std::string problems = finish(false, step, why);
  throw OutputError(why + "; the tables were cut back to the last step they all hold: " + kept + " (" +
                        manifest + ": stopped)" + problems,
                    error);
}

namespace {

/// A JSON string literal of `s` (quotes, backslashes and control characters escaped).
std::string jsonString(const std::string& s)
{
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

}  // namespace

std::string StepTables::finish(bool complete, int stopped_step, const std::string& why)
{
  std::string problems;
  int first_error = 0;
  auto problem = [&](const std::string& text, int e) {
    problems += "; " + text + ": " + std::strerror(e);
    if (first_error == 0) first_error = e;
  };
  // The manifest, written before anything is renamed and renamed last.
  std::string m = "{\n  \"mlrobot_version\": " + jsonString(MIXEDLOOP_VERSION_STRING) + ",\n";
  m += "  \"status\": " + jsonString(complete ? "complete" : "stopped") + ",\n";
  m += "  \"steps_complete\": " + std::to_string(steps_committed_) + ",\n";
  m += "  \"every\": " + std::to_string(every_) + ",\n";
  m += "  \"last_step\": " + std::to_string(last_committed_step_) + ",\n";
  m += std::string("  \"format\": ") + (format_ == OutputFormat::Npy ? "\"npy\"" : "\"csv\"") + ",\n";
  m += "  \"stopped_at_step\": " + (complete ? std::string("null") : std::to_string(stopped_step)) + ",\n";
  m += "  \"why\": " + (complete ? std::string("null") : jsonString(why)) + ",\n";
  if (!source_.empty()) m += "  \"config\": " + jsonString(source_) + ",\n";
  m += "  \"tables\": [";
  bool first_table = true;
  for (std::size_t t = 0; t < kTableCount; ++t) {
    if (!written_[t]) continue;
    m += std::string(first_table ? "\n" : ",\n") + "    {\"file\": " + jsonString(fileName(static_cast<Table>(t), format_)) +
         ", \"bytes\": " + std::to_string(committed_bytes_[t]) +
         (format_ == OutputFormat::Npy ? npyDescription(t) : std::string()) + "}";
    first_table = false;
  }
  m += "\n  ]\n}\n";
  std::string manifest_temporary;
  bool manifest_ready = false;
  try {
    const int fd = dir_->createTemporary(manifestName(), manifest_temporary);
    const int e = detail::writeAll(fd, m.data(), m.size());
    if (::close(fd) == 0 && e == 0)
      manifest_ready = true;
    else
      problem(dir_->pathOf(manifestName()) + ": cannot write", e ? e : errno);
  } catch (const OutputError& e) {
    problems += std::string("; ") + e.what();
    if (first_error == 0) first_error = e.error();
  }
  if (!manifest_ready && !manifest_temporary.empty()) dir_->remove(manifest_temporary);
  bool all_tables = true;

  for (std::size_t t = 0; t < kTableCount; ++t) {
    if (fds_[t] < 0) continue;
    if (format_ == OutputFormat::Npy) {
      // The shape, now that the rows are known: the committed steps' (a stopped run's included).
      const std::string h = fileHeader(t, steps_committed_ * values_.layout(static_cast<Table>(t)).rows());
      if (::pwrite(fds_[t], h.data(), h.size(), 0) != static_cast<ssize_t>(h.size())) {
        problem(dir_->pathOf(fileName(static_cast<Table>(t), format_)) + ": cannot write its header", errno ? errno : EIO);
        all_tables = false;
      }
    }
    if (::close(fds_[t]) != 0) {
      problem(dir_->pathOf(fileName(static_cast<Table>(t), format_)) + ": cannot write", errno);
      all_tables = false;
    }
    fds_[t] = -1;
  }
  // A manifest must not describe tables of two runs: the old one goes before the first rename,
  // the new one comes after the last.
  const int removed = dir_->remove(manifestName());
  if (removed != 0 && removed != ENOENT) problem(dir_->pathOf(manifestName()) + ": cannot replace", removed);
  for (std::size_t t = 0; t < kTableCount; ++t) {
    const std::string name = fileName(static_cast<Table>(t), format_);
    // An earlier run's tables that this one does not write (in either format) go.
    const char* other = fileName(static_cast<Table>(t), format_ == OutputFormat::Npy ? OutputFormat::Csv : OutputFormat::Npy);
    for (const std::string& old : {written_[t] ? std::string() : name, std::string(other)}) {
      if (old.empty()) continue;
      const int e = dir_->remove(old);
      if (e != 0 && e != ENOENT) problem(dir_->pathOf(old) + ": cannot remove the earlier run's table", e);
    }
    if (!written_[t]) continue;
    if (const int e = dir_->renameInto(temporaries_[t], name)) {
      problem(dir_->pathOf(name) + ": cannot put " + temporaries_[t] + " in its place", e);
      dir_->remove(temporaries_[t]);
      all_tables = false;
    }
    temporaries_[t].clear();
  }
  if (manifest_ready) {
    if (!all_tables)
      dir_->remove(manifest_temporary);
    else if (const int e = dir_->renameInto(manifest_temporary, manifestName())) {
      problem(dir_->pathOf(manifestName()) + ": cannot put " + manifest_temporary + " in its place", e);
      dir_->remove(manifest_temporary);
    }
  }
  dir_.reset();  // releases the lock
  open_ = false;
  finish_error_ = first_error;
  return problems;
}

void StepTables::discard()
{
  for (std::size_t t = 0; t < kTableCount; ++t) {
    if (fds_[t] >= 0) ::close(fds_[t]);
    fds_[t] = -1;
    if (dir_ && !temporaries_[t].empty()) dir_->remove(temporaries_[t]);
    temporaries_[t].clear();
  }
}

void StepTables::close()
{
  if (!open_) return;
  flushAll(last_step_);  // a failure ends the run as stopped and throws
  const std::string where = dir_->path();
  const std::string problems = finish(true, 0, std::string());
  if (!problems.empty())
    throw OutputError(where + ": the tables could not all be put in place" + problems, finish_error_);
}

void StepTables::stop(int step, const std::string& why)
{
  if (!open_) return;
  flushAll(step);
  const std::string where = dir_->path();
  const std::string problems = finish(false, step, why);
  if (!problems.empty())
    throw OutputError(where + ": the tables could not all be put in place" + problems, finish_error_);
}

std::size_t StepTables::capacity() const
{
  std::size_t n = 0;
  for (const auto& b : buffers_) n += b.capacity();
  return n;
}

void StepTables::format(std::size_t t, const double* x)
{
  const TableLayout& l = values_.layout(static_cast<Table>(t));
  Buffer& b = buffers_[t];
  std::size_t i = 0;
  for (int r = 0; r < l.rows(); ++r) {
    b.put(step_prefix_, step_prefix_size_);
    b.put(row_labels_[t][static_cast<std::size_t>(r)]);
    for (int c = 0; c < l.columns(); ++c, ++i) {
      if (c > 0) b.put(',');
      if (!l.present[i] || std::isnan(x[i])) continue;  // NaN: a self-check solver.checks skipped
      const auto& codes = l.codes[static_cast<std::size_t>(c)];
      if (!codes.empty())
        b.put(codes[static_cast<std::size_t>(x[i])]);
      else if (l.integer_columns[static_cast<std::size_t>(c)])
        b.putInt(static_cast<long long>(x[i]));
      else
        b.putNumber(x[i]);
    }
    b.put('\n');
  }
}

}  // namespace mixedloop

namespace mixedloop {

void StepTables::formatNpy(std::size_t t, const double* x, double step)
{
  static_assert(std::numeric_limits<double>::is_iec559, "npy '<f8': IEEE 754 doubles");
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "npy '<f8': written as little-endian bytes");
#endif
  const TableLayout& l = values_.layout(static_cast<Table>(t));
  const double time = time_start_ + (step - 1) * time_step_;
  const std::size_t prefix = (time_step_ > 0 ? 2 : 1) * sizeof(double);
  const std::size_t numbers = static_cast<std::size_t>(l.columns()) * sizeof(double);
  const std::size_t rows = static_cast<std::size_t>(l.rows());
  char* const first = buffers_[t].extend(rows * (prefix + numbers));
  char* p = first;
  for (std::size_t r = 0; r < rows; ++r) {
    std::memcpy(p, &step, sizeof step);
    if (time_step_ > 0) std::memcpy(p + sizeof step, &time, sizeof time);
    std::memcpy(p + prefix, x + r * static_cast<std::size_t>(l.columns()), numbers);
    p += prefix + numbers;
  }
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  for (const std::size_t offset : npy_absent_[t]) std::memcpy(first + offset, &nan, sizeof nan);
}

namespace {

/// The unit of a number column of table t (README "Step tables"); "" for a pure number.
std::string columnUnit(Table t, const std::string& column, const Units& units)
{
  const std::string& len = units.length;
  const std::string angle = units.angle == AngleUnit::Degree ? "deg" : "rad";
  const std::string force = "mass*" + len + "/s^2", moment = "mass*" + len + "^2/s^2";
  switch (t) {
    case Table::Joints:
      if (column == "q") return angle + " (angles: theta, theta1, theta2, rx, ry, rz), " + len + " (var s)";
      if (column == "qd") return "rad/s (angles), " + len + "/s (var s)";
      return "rad/s^2 (angles), " + len + "/s^2 (var s)";
    case Table::Points: return column[0] == 'v' ? len + "/s" : column[0] == 'a' ? len + "/s^2" : len;
    case Table::Links: return column[0] == 'w' ? "rad/s" : "rad/s^2";
    case Table::Reactions:
      if (column == "effort") return moment + " (revolute, cylindrical, universal, spherical), " + force + " (prismatic)";
      if (column == "indeterminate") return "";  // text: the components that are a convention
      return column[0] == 'f' || column == "effort_s" ? force : moment;
    case Table::Solver: return column == "residual" ? len : "";
    case Table::Count: break;
  }
  return "";
}

/// A JSON array of strings.
std::string jsonStrings(const std::vector<std::string>& items)
{
  std::string s = "[";
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + jsonString(items[i]);
  return s + "]";
}

}  // namespace

std::string StepTables::npyDescription(std::size_t t) const
{
  const TableLayout& l = values_.layout(static_cast<Table>(t));
  std::vector<std::string> columns{"step"}, integers{"step"};
  if (time_step_ > 0) columns.push_back("time");
  for (int c = 0; c < l.columns(); ++c) {
    columns.push_back(l.number_columns[static_cast<std::size_t>(c)]);
    if (l.integer_columns[static_cast<std::size_t>(c)]) integers.push_back(columns.back());
  }
  std::string d = ",\n     \"shape\": [" + std::to_string(steps_committed_ * l.rows()) + ", " +
                  std::to_string(columns.size()) + "], \"rows_per_step\": " + std::to_string(l.rows()) +
                  ",\n     \"columns\": " + jsonStrings(columns) + ",\n     \"integer_columns\": " + jsonStrings(integers) +
                  ",\n     \"row_keys\": {";
  const std::size_t keys = l.label_columns.size();
  for (std::size_t k = 0; k < keys; ++k) {
    std::vector<std::string> values;
    for (int r = 0; r < l.rows(); ++r) values.push_back(l.labels[static_cast<std::size_t>(r) * keys + k]);
    d += (k ? ", " : "") + jsonString(l.label_columns[k]) + ": " + jsonStrings(values);
  }
  d += "},\n     \"codes\": {";
  bool first = true;
  for (int c = 0; c < l.columns(); ++c) {
    const auto& codes = l.codes[static_cast<std::size_t>(c)];
    if (codes.empty()) continue;
    d += (first ? "" : ", ") + jsonString(l.number_columns[static_cast<std::size_t>(c)]) + ": " + jsonStrings(codes);
    first = false;
  }
  d += "},\n     \"units\": {";
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const std::string unit = c == 0 ? "" : columns[c] == "time" ? "s" : columnUnit(static_cast<Table>(t), columns[c], units_);
    d += (c ? ", " : "") + jsonString(columns[c]) + ": " + jsonString(unit);
  }
  return d + "}";
}

}  // namespace mixedloop
