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
    : model_(model),
      points_(points),
      units_(units),
      frame_(frame),
      angle_factor_(1.0 / units.toRadians()),
      buffers_(static_cast<std::size_t>(Table::Count)),
      files_(static_cast<std::size_t>(Table::Count)),
      paths_(static_cast<std::size_t>(Table::Count))
{
  for (const auto& l : model.links) link_names_.push_back(csvField(l.name));
  for (const auto& j : model.joints) joint_names_.push_back(csvField(j.name));
  for (const auto& p : points) point_names_.push_back(csvField(p.name));
  for (const auto& l : model.loops) loop_names_.push_back(csvField(l.name));
  for (const auto& j : model.joints) cylindrical_ = cylindrical_ || j.type == JointType::Cylindrical;
  // Room for one step: a row is its names plus at most 32 characters per number.
  auto names = [](const std::vector<std::string>& v) {
    std::size_t n = 0;
    for (const auto& s : v) n += s.size();
    return n;
  };
  const std::size_t row = 16 + 32 * 9;
  buffer(Table::Joints).reserve(static_cast<std::size_t>(model.nv()) * (row + 8) + names(joint_names_) * 2);
  buffer(Table::Points).reserve(points.size() * (16 + 32 * 9) + names(point_names_) + names(link_names_) * points.size());
  buffer(Table::Links).reserve(model.links.size() * (16 + 32 * 6) + names(link_names_));
  buffer(Table::Reactions).reserve(model.joints.size() * (16 + 32 * 8) + names(joint_names_));
  buffer(Table::Solver).reserve((model.loops.size() + 1) * (16 + 32 * 5) + names(loop_names_));
  // A buffer holds up to a block plus one step before it is written.
  for (auto& b : buffers_) b.reserve(std::max<std::size_t>(b.capacity(), 256) + kBlockBytes);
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
    const char* h = header(static_cast<Table>(t), cylindrical_);
    if (std::fputs(h, files_[t].get()) < 0 || std::fflush(files_[t].get()) != 0)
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
  formatJoints(q, qd, qdd);
  formatPoints(data);
  formatLinks(data);
  formatReactions(data);
  formatSolver(data, dynamics);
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

void StepTables::formatJoints(const VectorX& q, const VectorX& qd, const VectorX& qdd)
{
  Buffer& b = buffer(Table::Joints);
  for (int v = 0; v < model_.nv(); ++v) {
    const Variable& var = model_.variables[static_cast<std::size_t>(v)];
    const bool angle = var.kind == VariableKind::Theta;
    b.put(step_prefix_, step_prefix_size_);
    b.put(joint_names_[static_cast<std::size_t>(var.joint)]);
    b.put(angle ? ",theta," : ",s,");
    b.putNumber(angle ? q[v] * angle_factor_ : q[v]);
    b.put(',');
    b.putNumber(qd[v]);
    b.put(',');
    b.putNumber(qdd[v]);
    b.put('\n');
  }
}

namespace {
template <typename B> void putVector(B& b, const Vector3& x)
{
  for (int i = 0; i < 3; ++i) {
    b.put(',');
    b.putNumber(x[i]);
  }
}
}  // namespace

void StepTables::formatPoints(const Data& data)
{
  Buffer& b = buffer(Table::Points);
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const int link = points_[p].link;
    const PointState ps = pointState(model_, data, points_[p]);
    b.put(step_prefix_, step_prefix_size_);
    b.put(point_names_[p]);
    b.put(',');
    b.put(link_names_[static_cast<std::size_t>(link)]);
    if (frame_ == OutputFrame::Link) {
      const Transform& oMl = data.oMi[static_cast<std::size_t>(link)];
      const Matrix3 lRo = oMl.linear().transpose();
      putVector(b, lRo * (ps.position - oMl.translation()));
      putVector(b, lRo * ps.velocity);
      putVector(b, lRo * ps.acceleration);
    } else {
      putVector(b, ps.position);
      putVector(b, ps.velocity);
      putVector(b, ps.acceleration);
    }
    b.put('\n');
  }
}

void StepTables::formatLinks(const Data& data)
{
  Buffer& b = buffer(Table::Links);
  for (int l = 1; l < model_.nlinks(); ++l) {
    const std::size_t li = static_cast<std::size_t>(l);
    b.put(step_prefix_, step_prefix_size_);
    b.put(link_names_[li]);
    const Vector3 w = data.v[li].tail<3>();
    const Vector3 alpha = data.a[li].tail<3>();
    if (frame_ == OutputFrame::Link) {
      const Matrix3 lRo = data.oMi[li].linear().transpose();
      putVector(b, lRo * w);
      putVector(b, lRo * alpha);
    } else {
      putVector(b, w);
      putVector(b, alpha);
    }
    b.put('\n');
  }
}

void StepTables::formatReactions(const Data& data)
{
  Buffer& b = buffer(Table::Reactions);
  for (int j = 0; j < model_.njoints(); ++j) {
    const auto ji = static_cast<std::size_t>(j);
    const auto& joint = model_.joints[ji];
    b.put(step_prefix_, step_prefix_size_);
    b.put(joint_names_[ji]);
    const Vector6& r = data.reaction[ji];
    if (frame_ == OutputFrame::Link) {
      const Matrix3 cRo = data.oMi[static_cast<std::size_t>(joint.child)].linear().transpose();
      putVector(b, cRo * r.head<3>());
      putVector(b, cRo * r.tail<3>());
    } else {
      putVector(b, r.head<3>());
      putVector(b, r.tail<3>());
    }
    // effort: the torque of a revolute or cylindrical joint, the force of a prismatic one.
    const int primary = joint.var_theta >= 0 ? joint.var_theta : joint.var_s;
    b.put(',');
    if (primary >= 0) b.putNumber(data.effort[primary]);
    if (cylindrical_) {
      b.put(',');
      if (joint.type == JointType::Cylindrical) b.putNumber(data.effort[joint.var_s]);
    }
    b.put('\n');
  }
}

void StepTables::formatSolver(const Data& data, const DynamicsReport& dynamics)
{
  Buffer& b = buffer(Table::Solver);
  auto checks = [&] {
    b.put(',');
    b.putNumber(dynamics.wrench_imbalance);
    b.put(',');
    b.putNumber(dynamics.power_residual);
    b.put('\n');
  };
  for (std::size_t l = 0; l < model_.loops.size(); ++l) {
    const auto& r = data.loops[l];
    b.put(step_prefix_, step_prefix_size_);
    b.put(loop_names_[l]);
    b.put(',');
    b.putInt(r.iterations);
    b.put(',');
    b.putNumber(r.residual);
    b.put(',');
    b.putNumber(r.sigma_min);
    checks();
  }
  if (model_.loops.empty()) {
    // No loop: the step's dynamics checks still get a row.
    b.put(step_prefix_, step_prefix_size_);
    b.put(",,,");
    checks();
  }
}

}  // namespace mixedloop
