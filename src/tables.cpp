// The CSV step tables (DESIGN.md section 4).

#include <mixedloop/errors.hpp>
#include <mixedloop/tables.hpp>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <system_error>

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

const char* StepTables::fileName(Table t)
{
  switch (t) {
    case Table::Joints: return "joints.csv";
    case Table::Points: return "points.csv";
    case Table::Links: return "links.csv";
    case Table::Reactions: return "reactions.csv";
    case Table::Solver: return "solver.csv";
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
      return cylindrical ? "step,joint,fx,fy,fz,mx,my,mz,effort,effort_s\n"
                         : "step,joint,fx,fy,fz,mx,my,mz,effort\n";
    case Table::Solver:
      return "step,loop,iterations,residual,sigma_min,wrench_imbalance,power_residual\n";
    case Table::Count: break;
  }
  return "";
}

StepTables::StepTables(const Model& model, const std::vector<Point>& points, const Units& units,
                       OutputFrame frame)
    : values_(model, points, units, frame),
      row_labels_(kTableCount),
      buffers_(kTableCount),
      files_(kTableCount),
      paths_(kTableCount)
{
  std::size_t numbers = 0;
  for (std::size_t t = 0; t < kTableCount; ++t) {
    const TableLayout& l = values_.layout(static_cast<Table>(t));
    numbers = std::max<std::size_t>(numbers, static_cast<std::size_t>(l.size()));
    // Room for one step: the step, the labels, and at most 32 characters per number.
    std::size_t step_bytes = 0;
    for (int r = 0; r < l.rows(); ++r) {
      std::string labels;
      for (std::size_t c = 0; c < l.label_columns.size(); ++c)
        labels += csvField(l.labels[static_cast<std::size_t>(r) * l.label_columns.size() + c]) + ",";
      step_bytes += 24 + labels.size() + 33 * static_cast<std::size_t>(l.columns());
      row_labels_[t].push_back(std::move(labels));
    }
    // A buffer holds up to a block plus one step before it is written.
    buffers_[t].reserve(std::max<std::size_t>(step_bytes, 256) + kBlockBytes);
  }
  numbers_.resize(numbers);
}

StepTables::~StepTables()
{
  try {
    close();
  } catch (const InputError&) {
    // A destructor cannot report it; close() called by the owner does.
  }
}

void StepTables::open(const std::string& directory)
{
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec || !fs::is_directory(directory))
    throw InputError(directory + ": cannot create the output directory" +
                     (ec ? ": " + ec.message() : std::string()));
  for (std::size_t t = 0; t < files_.size(); ++t) {
    paths_[t] = (fs::path(directory) / fileName(static_cast<Table>(t))).string();
    files_[t].reset(std::fopen(paths_[t].c_str(), "wb"));
    if (!files_[t]) throw InputError(paths_[t] + ": cannot write: " + std::strerror(errno));
    std::setvbuf(files_[t].get(), nullptr, _IONBF, 0);  // the blocks are buffered here
    const TableLayout& l = values_.layout(static_cast<Table>(t));
    std::string h = "step";
    for (const auto& c : l.label_columns) h += "," + c;
    for (const auto& c : l.number_columns) h += "," + c;
    h += "\n";
    if (std::fputs(h.c_str(), files_[t].get()) < 0 || std::fflush(files_[t].get()) != 0)
      throw InputError(paths_[t] + ": cannot write");
  }
}

void StepTables::writeStep(int step, const Data& data, const VectorX& q, const VectorX& qd,
                           const VectorX& qdd, const DynamicsReport& dynamics)
{
  // "step," once for every row of the step.
  step_prefix_size_ = static_cast<std::size_t>(
      std::to_chars(step_prefix_, step_prefix_ + sizeof step_prefix_ - 1, step).ptr - step_prefix_);
  step_prefix_[step_prefix_size_++] = ',';
  for (std::size_t t = 0; t < kTableCount; ++t) {
    values_.fill(static_cast<Table>(t), data, q, qd, qdd, dynamics, numbers_.data());
    format(t);
  }
  // The step is complete: the buffers hold whole steps only. A table's buffer goes to its file
  // once it holds a block, so a failed step or an exception leaves the steps before it and nothing
  // half (close() writes the rest).
  for (std::size_t t = 0; t < files_.size(); ++t)
    if (buffers_[t].size() >= kBlockBytes) flush(t);
}

void StepTables::flush(std::size_t t)
{
  std::FILE* f = files_[t].get();
  Buffer& b = buffers_[t];
  if (f && b.size() > 0 && std::fwrite(b.data(), 1, b.size(), f) != b.size()) {
    b.clear();
    throw InputError(paths_[t] + ": cannot write");
  }
  b.clear();
}

void StepTables::close()
{
  std::string failed;
  for (std::size_t t = 0; t < files_.size(); ++t) {
    if (!files_[t]) continue;
    try {
      flush(t);
    } catch (const InputError&) {
      failed = paths_[t];
    }
    if (std::fclose(files_[t].release()) != 0 && failed.empty()) failed = paths_[t];
  }
  if (!failed.empty()) throw InputError(failed + ": cannot write");
}

std::size_t StepTables::capacity() const
{
  std::size_t n = 0;
  for (const auto& b : buffers_) n += b.capacity();
  return n;
}

void StepTables::format(std::size_t t)
{
  const TableLayout& l = values_.layout(static_cast<Table>(t));
  Buffer& b = buffers_[t];
  const double* x = numbers_.data();
  std::size_t i = 0;
  for (int r = 0; r < l.rows(); ++r) {
    b.put(step_prefix_, step_prefix_size_);
    b.put(row_labels_[t][static_cast<std::size_t>(r)]);
    for (int c = 0; c < l.columns(); ++c, ++i) {
      if (c > 0) b.put(',');
      if (!l.present[i]) continue;
      if (l.integer_columns[static_cast<std::size_t>(c)])
        b.putInt(static_cast<long long>(x[i]));
      else
        b.putNumber(x[i]);
    }
    b.put('\n');
  }
}

}  // namespace mixedloop
