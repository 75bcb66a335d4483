#pragma once
// The bodies of the fuzz targets (fuzz/fuzz_*.cpp), apart from libFuzzer, so that the regression
// test (tests/fuzz/test_fuzz_regressions.cpp) runs the same checks on fuzz/regressions/ and the
// seed corpora in an ordinary build. Each check takes the fuzzer's bytes and returns an empty
// string for an expected outcome, or what went wrong (a finding); a crash is a finding too.
//
// Expected outcomes: InputError for bad input (the documented exit code 3), a parsed configuration
// or model otherwise; for a run, a complete run or a numerical failure reported in the outcome
// (exit code 4). Anything else (another exception, an outcome that contradicts its tables) is a
// bug in the project, or in urdfdom / nlohmann-json behind it.

#include <mixedloop/errors.hpp>
#include <mixedloop/io.hpp>
#include <mixedloop/run_arrays.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <typeinfo>
#include <vector>

namespace mixedloop {
namespace fuzz {

/// What an exception that is not InputError says, with its type.
inline std::string unexpected(const char* where, const std::exception& e)
{
  return std::string(where) + ": unexpected " + typeid(e).name() + ": " + e.what();
}

/// parseRunConfig on the bytes as JSON text; `robot` paths resolve against `base_dir`. A parsed
/// configuration is then described (`mlrobot check`: which also checks that its parts fit).
inline std::string checkConfigJson(const std::uint8_t* data, std::size_t size,
                                   const std::string& base_dir)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const RunConfig config = parseRunConfig(text, "fuzz.json", base_dir);
    (void)describeTopology(config);
  } catch (const InputError& e) {
    if (std::strlen(e.what()) == 0) return "InputError without a message";
  } catch (const std::exception& e) {
    return unexpected("parseRunConfig", e);
  } catch (...) {
    return "parseRunConfig: an exception that is not a std::exception";
  }
  return {};
}

/// parseUrdfModel on the bytes as URDF text; a model it gives must take a Data.
inline std::string checkUrdf(const std::uint8_t* data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const Model model = parseUrdfModel(text, "fuzz.urdf");
    const Data workspace(model);
    (void)workspace;
  } catch (const InputError& e) {
    if (std::strlen(e.what()) == 0) return "InputError without a message";
  } catch (const std::exception& e) {
    return unexpected("parseUrdfModel", e);
  } catch (...) {
    return "parseUrdfModel: an exception that is not a std::exception";
  }
  return {};
}

/// Takes the fuzzer's bytes in order; zeros once they run out.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t byte() { return at_ < size_ ? data_[at_++] : 0; }
  std::uint64_t u64()
  {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v = (v << 8) | byte();
    return v;
  }
  /// In [0, 1].
  double unit() { return static_cast<double>(u64() >> 11) * (1.0 / 9007199254740991.0); }
  /// Any finite double (the bit pattern; NaN and inf become the largest double of their sign).
  double anyFinite()
  {
    const std::uint64_t bits = u64();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v)) v = std::signbit(v) ? -std::numeric_limits<double>::max()
                                               : std::numeric_limits<double>::max();
    return v;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t at_ = 0;
};

/// A run of a fixed valid configuration (data/examples/four_bar.json, with masses, gravity and a
/// load added so that the dynamics has work to do) with fuzzed numbers set into it: the motion,
/// the DH lengths and twists, the estimates, the point, the masses, gravity, the load and the
/// solver settings. Each number is, by a selector byte, the original, the original perturbed
/// (relatively, up to a factor of 2), a value in [-1e3, 1e3], or any finite double; steps and
/// max_iterations stay small so that an execution is fast. The edited configuration goes through
/// parseRunConfig (InputError is expected: a value out of its bounds) and runInMemory (InputError
/// for a mobility failure; a numerical failure must be reported in the outcome).
class RunHarness {
 public:
  /// `four_bar_path`: data/examples/four_bar.json. Throws std::runtime_error if it cannot be read.
  explicit RunHarness(const std::string& four_bar_path) : base_(readBase(four_bar_path)) {}

  /// How an input ended, for statistics of a corpus.
  enum class Ending { Finding, RefusedByReader, RefusedByMobility, Complete, NumericalFailure };

  /// Every number of a complete step must be finite (a run stops at a step whose results are
  /// not). `ending`, if given, receives how the input ended.
  std::string check(const std::uint8_t* data, std::size_t size, Ending* ending = nullptr) const
  {
    Ending unused;
    Ending& end = ending ? *ending : unused;
    end = Ending::Finding;
    ByteReader in(data, size);
    nlohmann::json doc = base_;
    auto set = [&](nlohmann::json& slot) {
      const double original = slot.get<double>();
      switch (in.byte() % 4) {
        case 0: break;
        case 1: slot = original * (1.0 + (2.0 * in.unit() - 1.0)); break;
        case 2: slot = -1e3 + 2e3 * in.unit(); break;
        default: slot = in.anyFinite(); break;
      }
    };
    nlohmann::json& motion = doc["motion"];
    motion["steps"] = 1 + in.byte() % 20;
    nlohmann::json& driven = motion["driven"][0];
    for (const char* key : {"position", "increment", "velocity", "acceleration"}) set(driven[key]);
    for (auto& joint : doc["joints"])
      for (const char* key : {"a", "alpha"}) set(joint["dh"][key]);
    for (auto& estimate : motion["estimates"]) set(estimate);
    for (auto& x : doc["points"][0]["position"]) set(x);
    for (auto& link : doc["links"]) set(link["mass"]);
    for (auto& g : doc["gravity"]) set(g);
    for (auto& f : doc["loads"][0]["force"]) set(f);
    for (auto& m : doc["loads"][0]["moment"]) set(m);
    nlohmann::json& solver = doc["solver"];
    set(solver["tolerance"]);
    set(solver["dead_point_tolerance"]);
    solver["max_iterations"] = 1 + in.byte() % 100;

    RunConfig config;
    try {
      config = parseRunConfig(doc.dump(), "fuzz_run.json", "");
    } catch (const InputError&) {
      end = Ending::RefusedByReader;
      return {};  // a value out of its bounds (a negative mass, a zero tolerance)
    } catch (const std::exception& e) {
      return unexpected("parseRunConfig", e);
    }
    RunArrays run;
    try {
      run = runInMemory(config);
    } catch (const InputError&) {
      end = Ending::RefusedByMobility;
      return {};  // mobility at step 1: an under- or over-determined loop
    } catch (const std::exception& e) {
      return unexpected("runInMemory", e);
    } catch (...) {
      return "runInMemory: an exception that is not a std::exception";
    }
    std::string finding = checkOutcome(config, run);
    if (finding.empty()) end = run.outcome.ok() ? Ending::Complete : Ending::NumericalFailure;
    return finding;
  }

  const nlohmann::json& base() const { return base_; }

 private:
  static nlohmann::json readBase(const std::string& path)
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw std::runtime_error(path + ": cannot open the file");
    std::ostringstream text;
    text << f.rdbuf();
    nlohmann::json doc = nlohmann::json::parse(text.str());
    doc.erase("output");  // a run in memory writes nothing
    doc["gravity"] = {0.0, -9.81, 0.0};
    for (auto& link : doc["links"]) link["mass"] = 1.0;
    for (auto& joint : doc["joints"])
      if (!joint["dh"].contains("alpha")) joint["dh"]["alpha"] = 0.0;  // a slot to fuzz
    doc["loads"] = nlohmann::json::array(
        {{{"link", "coupler"}, {"point", {0.5, 0.0, 0.0}}, {"force", {1.0, 2.0, 0.0}},
          {"moment", {0.0, 0.0, 0.5}}}});
    doc["solver"] = {{"tolerance", 1e-12}, {"dead_point_tolerance", 1e-6}, {"max_iterations", 50}};
    return doc;
  }

  static std::string checkOutcome(const RunConfig& config, const RunArrays& run)
  {
    const RunOutcome& o = run.outcome;
    if (o.steps_completed < 0 || o.steps_completed > config.steps)
      return "steps_completed " + std::to_string(o.steps_completed) + " of " +
             std::to_string(config.steps);
    if (o.ok()) {
      if (o.steps_completed != config.steps || o.failed_step != 0)
        return "an ok outcome with " + std::to_string(o.steps_completed) + " of " +
               std::to_string(config.steps) + " steps, failed_step " + std::to_string(o.failed_step);
    } else {
      if (o.failed_step != o.steps_completed + 1)
        return "failed_step " + std::to_string(o.failed_step) + " after " +
               std::to_string(o.steps_completed) + " complete steps";
      if (o.message.empty()) return "a numerical failure without a message";
    }
    for (const TableArray& t : run.tables) {
      if (t.steps != o.steps_completed)
        return std::string(tableName(t.layout.table)) + ": " + std::to_string(t.steps) +
               " steps in the table, " + std::to_string(o.steps_completed) + " complete";
      const std::size_t per_step = static_cast<std::size_t>(t.layout.size());
      if (t.values.size() != per_step * static_cast<std::size_t>(t.steps))
        return std::string(tableName(t.layout.table)) + ": " + std::to_string(t.values.size()) +
               " values for " + std::to_string(t.steps) + " steps";
      for (std::size_t i = 0; i < t.values.size(); ++i)
        if (t.layout.present[i % per_step] && !std::isfinite(t.values[i]))
          return std::string(tableName(t.layout.table)) + ": step " +
                 std::to_string(i / per_step + 1) + ", column '" +
                 t.layout.number_columns[i % per_step % static_cast<std::size_t>(t.layout.columns())] +
                 "': " + std::to_string(t.values[i]) + " in a complete step";
    }
    return {};
  }

  nlohmann::json base_;
};

/// Prints a finding and aborts, so that libFuzzer records the input as a crash.
[[noreturn]] inline void report(const char* target, const std::string& finding)
{
  std::fprintf(stderr, "%s: finding: %s\n", target, finding.c_str());
  std::abort();
}

}  // namespace fuzz
}  // namespace mixedloop
