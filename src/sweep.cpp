// Sweeps (sweep.hpp): variants of one run configuration on a pool of threads.

#include <mixedloop/sweep.hpp>

#include "input_file.hpp"
#include "run_loop.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

namespace mixedloop {
namespace {

using nlohmann::json;

/// The largest sweep result held in memory (numbers over every table, variant and step).
constexpr double kMaxNumbers = 1e9;

/// One step of a key path: an object key, or an array index.
struct PathStep {
  std::string key;
  long long index = -1;  ///< >= 0: an array index
};

std::vector<PathStep> splitPath(const std::string& path)
{
  std::vector<PathStep> steps;
  std::size_t i = 0;
  auto bad = [&] { return InputError("sweep parameter '" + path + "': not a key path (e.g. \"loads[0].force[1]\")"); };
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) throw bad();
      const std::string digits = path.substr(i + 1, close - i - 1);
      if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
        throw bad();
      steps.push_back({"", std::stoll(digits)});
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    const std::size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? std::string::npos : end - i);
    if (key.empty()) throw bad();
    steps.push_back({key, -1});
    if (end == std::string::npos) break;
    i = end + (path[end] == '.' ? 1 : 0);
    if (path[end] == '.' && i == path.size()) throw bad();
  }
  if (steps.empty()) throw bad();
  return steps;
}

/// The number at `steps` in `doc`, or nullptr.
json* findNumber(json& doc, const std::vector<PathStep>& steps)
{
  json* v = &doc;
  for (const auto& s : steps) {
    if (s.index >= 0) {
      if (!v->is_array() || static_cast<std::size_t>(s.index) >= v->size()) return nullptr;
      v = &(*v)[static_cast<std::size_t>(s.index)];
    } else {
      if (!v->is_object()) return nullptr;
      auto it = v->find(s.key);
      if (it == v->end()) return nullptr;
      v = &*it;
    }
  }
  return v->is_number() ? v : nullptr;
}

/// Where a parameter's value goes when it need not rebuild the mechanism.
struct FastTarget {
  enum class Kind { None, Motion, Load, Gravity, Mass } kind = Kind::None;
  std::size_t index = 0;  ///< motion entry, load, or model link
  int field = 0;          ///< motion: position, increment, velocity, acceleration; load: force, moment, point
  int component = 0;
  double scale = 1.0;     ///< from the file's units to the configuration's (angles to radians)
};

/// The motion entries of motion.driven[i] start at this index of RunConfig::motion (theta then s).
std::size_t motionEntry(const RunConfig& c, const json& driven, std::size_t i)
{
  std::size_t n = 0;
  for (std::size_t k = 0; k < i; ++k) {
    const int j = c.model.findJoint(driven[k].at("joint").get<std::string>());
    n += static_cast<std::size_t>(c.model.joints[static_cast<std::size_t>(j)].nq());
  }
  return n;
}

FastTarget fastTarget(const RunConfig& c, const json& doc, const std::vector<PathStep>& p)
{
  FastTarget t;
  const bool inline_robot = doc.find("robot") == doc.end();
  auto key = [&](std::size_t i, const char* k) { return i < p.size() && p[i].index < 0 && p[i].key == k; };
  auto index = [&](std::size_t i) { return i < p.size() && p[i].index >= 0; };
  if (key(0, "motion") && key(1, "driven") && index(2) && p.size() >= 4 && p.size() <= 5) {
    static const char* fields[] = {"position", "increment", "velocity", "acceleration"};
    const auto f = std::find_if(std::begin(fields), std::end(fields), [&](const char* s) { return key(3, s); });
    if (f == std::end(fields)) return t;
    const json& driven = doc.at("motion").at("driven");
    const auto i = static_cast<std::size_t>(p[2].index);
    const int j = c.model.findJoint(driven[i].at("joint").get<std::string>());
    const auto& joint = c.model.joints[static_cast<std::size_t>(j)];
    const int k = p.size() == 5 ? static_cast<int>(p[4].index) : 0;
    if (k < 0 || k >= joint.nq() || (p.size() == 5) != (joint.nq() > 1)) return t;
    t.kind = FastTarget::Kind::Motion;
    t.index = motionEntry(c, driven, i) + static_cast<std::size_t>(k);
    t.field = static_cast<int>(f - std::begin(fields));
    const bool angle = isAngle(c.model.variables[static_cast<std::size_t>(c.motion[t.index].variable)].kind);
    t.scale = angle && t.field <= 1 ? c.units.toRadians() : 1.0;  // rates are always rad/s
    return t;
  }
  if (key(0, "loads") && index(1) && p.size() == 4 && index(3) && p[3].index < 3) {
    static const char* fields[] = {"force", "moment", "point"};
    const auto f = std::find_if(std::begin(fields), std::end(fields), [&](const char* s) { return key(2, s); });
    if (f == std::end(fields)) return t;
    t.kind = FastTarget::Kind::Load;
    t.index = static_cast<std::size_t>(p[1].index);
    t.field = static_cast<int>(f - std::begin(fields));
    t.component = static_cast<int>(p[3].index);
    return t;
  }
  if (key(0, "gravity") && p.size() == 2 && index(1) && p[1].index < 3) {
    t.kind = FastTarget::Kind::Gravity;
    t.component = static_cast<int>(p[1].index);
    return t;
  }
  if (inline_robot && key(0, "links") && index(1) && key(2, "mass") && p.size() == 3) {
    t.kind = FastTarget::Kind::Mass;
    t.index = static_cast<std::size_t>(p[1].index) + 1;  // links[0] of the model is the ground
    return t;
  }
  return t;
}

/// A parameter, resolved against the base configuration.
struct Resolved {
  std::vector<PathStep> steps;
  FastTarget fast;
};

/// Sets the value of a fast target; false if the value is one the file checks would refuse (the
/// variant then goes through them).
bool setFast(const FastTarget& t, double x, std::vector<DrivenMotion>& motion,
             std::vector<DrivenMotion>& motion_in_units, std::vector<Load>& loads, Model* model)
{
  if (!std::isfinite(x)) return false;
  switch (t.kind) {
    case FastTarget::Kind::Motion: {
      DrivenMotion& m = motion[t.index];
      double* fields[] = {&m.position, &m.increment, &m.velocity, &m.acceleration};
      *fields[t.field] = x * t.scale;
      if (!motion_in_units.empty()) {  // as the file would give it
        DrivenMotion& g = motion_in_units[t.index];
        double* given[] = {&g.position, &g.increment, &g.velocity, &g.acceleration};
        *given[t.field] = x;
      }
      return true;
    }
    case FastTarget::Kind::Load: {
      Load& l = loads[t.index];
      Vector3* fields[] = {&l.force, &l.moment, &l.point};
      (*fields[t.field])[t.component] = x;
      return true;
    }
    case FastTarget::Kind::Gravity: model->gravity[t.component] = x; return true;
    case FastTarget::Kind::Mass:
      if (x < 0.0) return false;
      model->links[t.index].inertia.mass = x;
      return true;
    case FastTarget::Kind::None: break;
  }
  return false;
}

/// Writes the complete steps of one variant into its place in the stacked tables.
class StackSink : public detail::StepSink {
 public:
  StackSink(const TableValues& values, SweepResult& out, const std::array<bool, kTableCount>& kept)
      : values_(values), out_(out), kept_(kept) {}
  void setVariant(std::size_t v) { variant_ = v; }
  const TableValues& values() const override { return values_; }
  void write(int step, const Data&, const StepValues& numbers) override
  {
    for (std::size_t t = 0; t < kTableCount; ++t) {
      if (!kept_[t]) continue;
      TableArray& a = out_.tables[t];
      const std::vector<double>& x = numbers.numbers[t];
      const std::size_t row = variant_ * static_cast<std::size_t>(out_.steps) + static_cast<std::size_t>(step - 1);
      std::copy(x.begin(), x.end(), a.values.begin() + static_cast<std::ptrdiff_t>(row * x.size()));
    }
  }

 private:
  const TableValues& values_;
  SweepResult& out_;
  const std::array<bool, kTableCount>& kept_;
  std::size_t variant_ = 0;
};

bool sameLayout(const TableLayout& a, const TableLayout& b)
{
  return a.labels == b.labels && a.number_columns == b.number_columns && a.present == b.present;
}

/// Everything the workers share, read-only but for the result (each variant writes its own part).
struct Sweep {
  const RunConfig& base;
  const json& doc;
  std::string path, base_dir;
  std::vector<Resolved> params;
  std::array<bool, kTableCount> kept{};
  TableValues values;
  SweepResult& out;
  bool model_params = false;  ///< some fast parameter changes the Model (gravity, mass)
  long long first_variant = 0;
  std::atomic<std::size_t> next{0};

  Sweep(const RunConfig& b, const json& d, SweepResult& o)
      : base(b), doc(d), values(b.model, b.points, b.units, b.output_frame), out(o) {}

  double value(std::size_t v, std::size_t p) const { return out.parameter_values[v * params.size() + p]; }

  /// The variant's number in messages (SweepSpec::first_variant onwards).
  std::string variantNumber(std::size_t v) const { return std::to_string(first_variant + static_cast<long long>(v)); }

  /// The variant read again from the edited configuration (a parameter changes the mechanism, or
  /// a value the fast path would not check).
  VariantOutcome runFromFile(std::size_t v)
  {
    json edited = doc;
    for (std::size_t p = 0; p < params.size(); ++p) {
      const double x = value(v, p);
      json& number = *findNumber(edited, params[p].steps);
      if (std::isfinite(x)) number = x; else number = nullptr;  // JSON has no NaN: the reader refuses null
    }
    const RunConfig c = parseRunConfig(edited.dump(), path, base_dir);
    const TableValues own(c.model, c.points, c.units, c.output_frame);
    for (std::size_t t = 0; t < kTableCount; ++t)
      if (!sameLayout(own.layout(static_cast<Table>(t)), values.layout(static_cast<Table>(t))))
        throw InputError(path + ": the values change the rows of the " + tableName(static_cast<Table>(t)) + " table");
    Data data(c.model, c.actuation);
    VectorX q(c.model.nv()), qd(c.model.nv()), qdd(c.model.nv());
    StackSink sink(own, out, kept);
    sink.setVariant(v);
    return toOutcome(detail::runSteps(detail::RunParts(c), data, q, qd, qdd, sink));
  }

  static VariantOutcome toOutcome(const RunOutcome& r)
  {
    VariantOutcome o;
    o.steps_completed = r.steps_completed;
    if (!r.ok()) {
      o.kind = VariantOutcome::Kind::Numerical;
      o.failed_step = r.failed_step;
      o.message = r.message;
    }
    return o;
  }

  void worker()
  {
    // Per thread: one Data for the shared Model and task, the run-level parts, and a copy of the
    // Model only when gravity or masses are swept.
    Data data(base.model, base.actuation);
    const int nv = base.model.nv();
    VectorX q(nv), qd(nv), qdd(nv);
    std::vector<DrivenMotion> motion = base.motion, motion_in_units = base.motion_in_units;
    std::vector<Load> loads = base.loads;
    std::unique_ptr<Model> own_model = model_params ? std::make_unique<Model>(base.model) : nullptr;
    const Model& model = own_model ? *own_model : base.model;
    StackSink sink(values, out, kept);
    for (std::size_t v = next++; v < out.outcomes.size(); v = next++) {
      VariantOutcome& o = out.outcomes[v];
      try {
        bool fast = true;
        for (std::size_t p = 0; p < params.size() && fast; ++p)
          fast = setFast(params[p].fast, value(v, p), motion, motion_in_units, loads, own_model.get());
        if (fast) {
          sink.setVariant(v);
          o = toOutcome(detail::runSteps(detail::RunParts(base, model, motion, motion_in_units, loads), data, q, qd, qdd, sink));
        } else {
          o = runFromFile(v);
        }
        if (!o.ok()) o.message = path + ": variant " + variantNumber(v) + ": " + o.message;
      } catch (const InputError& e) {
        o = VariantOutcome{VariantOutcome::Kind::InvalidInput, 0, 0, "variant " + variantNumber(v) + ": " + e.what()};
      } catch (const std::exception& e) {
        o = VariantOutcome{VariantOutcome::Kind::Internal, 0, 0,
                           path + ": variant " + variantNumber(v) + ": internal error: " + e.what()};
      }
    }
  }
};

/// The parameter values of every variant, variants x parameters.
std::vector<double> variantValues(const SweepSpec& spec, std::size_t variants)
{
  const std::size_t np = spec.parameters.size();
  std::vector<double> values(variants * np);
  for (std::size_t v = 0; v < variants; ++v) {
    std::size_t rest = v;
    for (std::size_t p = np; p-- > 0;) {
      const auto& vals = spec.parameters[p].values;
      std::size_t k = v;
      if (spec.combination == SweepCombination::Grid) {
        k = rest % vals.size();
        rest /= vals.size();
      }
      values[v * np + p] = vals[k];
    }
  }
  return values;
}

}  // namespace

std::size_t sweepVariantCount(const SweepSpec& spec)
{
  if (spec.parameters.empty()) throw InputError("sweep: no parameter");
  std::size_t n = spec.combination == SweepCombination::Grid ? 1 : spec.parameters[0].values.size();
  for (const auto& p : spec.parameters) {
    if (p.values.empty()) throw InputError("sweep parameter '" + p.path + "': no value");
    if (spec.combination == SweepCombination::Zip && p.values.size() != n)
      throw InputError("sweep parameter '" + p.path + "': " + std::to_string(p.values.size()) +
                       " values, but '" + spec.parameters[0].path + "' has " + std::to_string(n) +
                       " (zip takes the same number of each)");
    if (spec.combination == SweepCombination::Grid) {
      if (static_cast<double>(n) * static_cast<double>(p.values.size()) > kMaxNumbers)
        throw InputError("sweep: more than 1e9 variants");
      n *= p.values.size();
    }
  }
  return n;
}

SweepResult runSweep(const std::string& json_text, const std::string& path,
                     const std::string& base_dir, const SweepSpec& spec)
{
  const RunConfig base = parseRunConfig(json_text, path, base_dir);
  const json doc = json::parse(json_text);
  const std::size_t variants = sweepVariantCount(spec);

  SweepResult out;
  Sweep sweep(base, doc, out);
  sweep.path = path;
  sweep.base_dir = base_dir;
  if (spec.first_variant < 0) throw InputError(path + ": sweep: first_variant must be >= 0");
  sweep.first_variant = spec.first_variant;
  for (const auto& p : spec.parameters) {
    Resolved r;
    r.steps = splitPath(p.path);
    json copy = doc;
    if (!findNumber(copy, r.steps))
      throw InputError(path + ": sweep parameter '" + p.path + "': the configuration has no number there");
    if (p.path == "mlrobot" || p.path == "motion.steps")
      throw InputError(path + ": sweep parameter '" + p.path + "': cannot be swept (it changes the schema or the number of steps)");
    r.fast = fastTarget(base, doc, r.steps);
    sweep.model_params = sweep.model_params || r.fast.kind == FastTarget::Kind::Gravity ||
                         r.fast.kind == FastTarget::Kind::Mass;
    sweep.params.push_back(std::move(r));
    out.parameter_paths.push_back(p.path);
  }
  for (std::size_t t = 0; t < kTableCount; ++t)
    sweep.kept[t] = spec.keep.empty() || std::find(spec.keep.begin(), spec.keep.end(), static_cast<Table>(t)) != spec.keep.end();

  // Sizes first, then every number NaN: the steps a variant does not complete stay NaN. A sweep
  // keeps every step of the tables it keeps (SweepSpec::keep), whatever output.every and
  // output.tables say: its summary is over all complete steps (README "Sweeps").
  out.steps = base.steps;
  double numbers = 0;
  for (std::size_t t = 0; t < kTableCount; ++t)
    if (sweep.kept[t]) numbers += double(sweep.values.layout(static_cast<Table>(t)).size()) * double(out.steps) * double(variants);
  if (numbers > kMaxNumbers)
    throw InputError(path + ": sweep: " + std::to_string(variants) + " variants of " +
                     std::to_string(base.steps) + " steps hold more than 1e9 numbers; keep fewer tables (SweepSpec::keep) or split the sweep");
  for (std::size_t t = 0; t < kTableCount; ++t) {
    TableArray& a = out.tables[t];
    a.layout = sweep.values.layout(static_cast<Table>(t));
    if (!sweep.kept[t]) continue;
    a.steps = static_cast<int>(variants) * out.steps;
    a.values.assign(static_cast<std::size_t>(a.layout.size()) * static_cast<std::size_t>(a.steps),
                    std::numeric_limits<double>::quiet_NaN());
  }
  out.parameter_values = variantValues(spec, variants);
  out.outcomes.resize(variants);

  std::size_t threads = spec.threads > 0 ? static_cast<std::size_t>(spec.threads)
                                         : std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, variants);
  std::vector<std::thread> pool;
  for (std::size_t i = 1; i < threads; ++i) pool.emplace_back([&] { sweep.worker(); });
  sweep.worker();
  for (auto& t : pool) t.join();
  return out;
}

SweepResult runSweep(const std::string& config_path, const SweepSpec& spec)
{
  const std::string text = detail::readInputFile(config_path, "the file");  // bounded, as loadRunConfig
  return runSweep(text, config_path, std::filesystem::path(config_path).parent_path().string(), spec);
}

}  // namespace mixedloop
