#pragma once
// The step tables of DESIGN.md section 4 (CSV, one row per step and entity, numbers in shortest
// round-trip form; or, with output.format "npy", one NumPy .npy array per table with the names
// in run.json). The rows of a step are formatted into buffers sized up front (they grow only by
// doubling); the buffers hold whole steps and go to their files in blocks, all tables together, so
// that every file holds the same complete steps. The tables are written as a transaction: into
// temporaries, renamed over the final names at the end beside a manifest (run.json) that says
// whether the run is complete or stopped, so that a run that stops keeps the complete steps before
// it and nothing half, and a killed run leaves the previous results.

#include <mixedloop/io.hpp>
#include <mixedloop/table_values.hpp>

#include <cstdio>
#include <array>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace mixedloop {

namespace detail {
class OutputDirectory;
}

/// Writes the shortest decimal form of x that reads back to the same double (std::to_chars, no
/// locale) into [first, last); returns the end of what was written (`first` if it does not fit;
/// 32 characters always suffice).
char* formatNumber(char* first, char* last, double x);
/// The same as a string (allocates: for tests and messages, not for the step loop).
std::string formatNumber(double x);

/// Quotes a CSV field if it holds a comma, a quote or a line break (RFC 4180).
std::string csvField(const std::string& s);

/// The tables of one run. The constructor sizes everything; writeStep allocates nothing once the
/// buffers have reached the size of one step.
///
/// Columns (DESIGN.md section 4):
/// - joints.csv `step,joint,var,q,qd,qdd`: one row per joint variable; theta positions in
///   `units.angle`, s positions in lengths, rates always rad/s (length/s).
/// - points.csv `step,point,link,x,y,z,vx,vy,vz,ax,ay,az`: base frame; with OutputFrame::Link the
///   position is the point's coordinates in its link's frame and the velocity and acceleration
///   are resolved along the axes of that frame.
/// - links.csv `step,link,wx,wy,wz,alpha_x,alpha_y,alpha_z`: every link but ground; base frame, or
///   resolved along the link's own axes with OutputFrame::Link.
/// - reactions.csv `step,joint,fx,fy,fz,mx,my,mz,effort`: every joint; the wrench its parent link
///   exerts on its child link, moment about the joint origin, base frame (OutputFrame::Link: the
///   child link's frame); effort the component along the joint axis, empty for fixed joints; a
///   model with a cylindrical joint adds `effort_s` (its force; `effort` is its torque).
/// - solver.csv `step,loop,iterations,residual,sigma_min,wrench_imbalance,power_residual`: one row
///   per loop (named by its cut joint); sigma_min is sigma_min / sigma_max of the loop group's
///   scaled J_u; the last two are the step's dynamics self-checks (relative; empty on a step that
///   solver.checks skips). A model without loops gets one row per step with the loop, iterations,
///   residual and sigma_min fields empty.
///
/// With OutputFormat::Npy (setFormat) each table is NAME.npy instead: float64, little-endian, C
/// order, shape (steps x rows per step, columns), the columns `step` (`time`) and the number
/// columns, NaN where the CSV field is empty; the label columns (joint names, ...) of the rows of
/// a step and the columns' units are in run.json. Every CSV cell is recoverable from the two.
class StepTables {
 public:
  /// The tables there are (table_values.hpp).
  using Table = mixedloop::Table;

  /// Tables of `model` with the points of interest `points` (both must outlive the tables). The
  /// numbers are those of TableValues (table_values.hpp), formatted.
  StepTables(const Model& model, const std::vector<Point>& points, const Units& units, OutputFrame frame);
  ~StepTables();
  StepTables(const StepTables&) = delete;
  StepTables& operator=(const StepTables&) = delete;

  /// Begins the transaction in `directory`, created (with its parents) if missing (InputError if
  /// it cannot be): takes the lock `.mlrobot.lock` there (OutputError if another run holds it),
  /// removes the temporaries a killed run left, refuses a table or manifest name taken by anything
  /// but a regular file or a symlink, and creates each table's temporary `.NAME.tmp-PID`
  /// exclusively, never through a symlink, with its header row. The files of the final names are
  /// not touched until close() or stop(). Throws OutputError (naming the file, with the system's
  /// reason) if anything cannot be written; nothing is left but the lock file then.
  void open(const std::string& directory);

  /// Writes only these tables (output.tables; all by default): the others get no file, and at the
  /// end their files of an earlier run in the directory are removed, so the directory holds one
  /// run. `every` (output.every) is recorded in run.json: the caller writes every n-th step. Before
  /// open().
  void select(const std::vector<Table>& tables, int every = 1);

  /// A `time` column after `step` in every table: step k at start + (k - 1) * time_step seconds
  /// (a run on a trajectory). Before open().
  void setTime(double start, double time_step);

  /// CSV (the default) or .npy tables (output.format). Before open().
  void setFormat(OutputFormat format);

  /// Formats the rows of step `step` from the state after analyzeKinematics and computeDynamics
  /// (whose report is `dynamics`) and appends them to every table. If a file cannot be written,
  /// every table is cut back to the last step they all hold, put in place as "stopped" (the
  /// reason in run.json) and OutputError is thrown; the tables are then closed.
  void writeStep(int step, const Data& data, const VectorX& q, const VectorX& qd,
                 const VectorX& qdd, const DynamicsReport& dynamics = {});
  /// The same from the step's numbers, filled by values().fillStep (the run loop fills them once,
  /// checks them finite, and writes them here).
  void writeStep(int step, const StepValues& numbers);

  /// The numbers the tables format: their layouts and fill functions.
  const TableValues& values() const { return values_; }

  /// Commits: writes what the buffers hold, writes run.json with status "complete", renames every
  /// table and run.json over its final name (a symlink there is replaced, not followed) and
  /// releases the lock. Throws OutputError as writeStep does (the run is then "stopped").
  void close();

  /// Ends the run as "stopped" at `step` (the step that failed or was not run) because of `why`:
  /// the steps written so far are committed as close() does, with run.json saying so. Throws
  /// OutputError as close() does. The destructor of open tables that were neither closed nor
  /// stopped does this (without throwing), `why` saying so.
  void stop(int step, const std::string& why);

  /// The configuration the tables come from, for run.json (optional).
  void setSource(const std::string& config_path) { source_ = config_path; }

  /// Whether the tables are open (between open() and the end of the transaction).
  bool isOpen() const { return open_; }

  /// The complete steps written (in the files, or in the buffers to be written).
  long long stepsWritten() const { return steps_buffered_; }

  /// The number of bytes the buffers can hold without growing (for the no-allocation test).
  std::size_t capacity() const;

  /// "joints.csv" (or "joints.npy" for OutputFormat::Npy), ...
  static const char* fileName(Table t, OutputFormat format = OutputFormat::Csv);
  /// The manifest beside the tables: "run.json".
  static const char* manifestName() { return "run.json"; }
  /// The header row of a table as DESIGN.md section 4 gives it (reactions.csv has `effort_s` when
  /// `cylindrical`). The files get the header of their TableLayout, which the tests check against
  /// this one.
  static const char* header(Table t, bool cylindrical = false);

 private:
  /// A growable character buffer that doubles when full.
  class Buffer {
   public:
    void reserve(std::size_t n);
    void clear() { size_ = 0; }
    void put(char c)
    {
      if (size_ + 1 > data_.size()) grow(size_ + 1);
      data_[size_++] = c;
    }
    void put(const std::string& s) { put(s.data(), s.size()); }
    void put(const char* s) { put(s, std::strlen(s)); }
    void put(const char* s, std::size_t n);
    void putNumber(double x);
    void putInt(long long x);
    /// Appends n bytes to be written by the caller; returns where they start.
    char* extend(std::size_t n)
    {
      if (size_ + n > data_.size()) grow(size_ + n);
      char* p = data_.data() + size_;
      size_ += n;
      return p;
    }
    const char* data() const { return data_.data(); }
    std::size_t size() const { return size_; }
    std::size_t capacity() const { return data_.size(); }

   private:
    void grow(std::size_t need);
    std::vector<char> data_;
    std::size_t size_ = 0;
  };
  /// Once a table's buffer holds this many bytes, every table's buffer goes to its file (so the
  /// tables are written in blocks of up to 128 KiB, and every file ends on the same step).
  static constexpr std::size_t kBlockBytes = std::size_t(1) << 17;
  /// Writes every buffer to its file and empties them; a failure ends the run (fail()).
  void flushAll(int step);
  /// A write to table t failed with errno `error` at step `step`: cuts every table back to the
  /// last step they all hold, ends the run as stopped and throws OutputError.
  [[noreturn]] void fail(std::size_t t, int error, int step);
  /// Ends the transaction: run.json with `status`, the renames, the lock released. Returns what
  /// could not be done (empty if all was).
  std::string finish(bool complete, int stopped_step, const std::string& why);
  /// Closes the temporaries and removes them (an open() that failed).
  void discard();
  /// Appends the rows of table t (one step of its numbers, `x`) to its buffer.
  void format(std::size_t t, const double* x);
  /// The same as .npy rows: the step (and time) and the numbers, as float64.
  void formatNpy(std::size_t t, const double* x, double step);
  /// Fills npy_absent_ from the layouts (open()).
  void findNpyAbsent();
  /// The header of table t's file: the CSV header row, or the .npy header of `rows` rows.
  std::string fileHeader(std::size_t t, long long rows) const;
  /// run.json's description of table t for .npy: shape, columns, row keys, units.
  std::string npyDescription(std::size_t t) const;

  TableValues values_;
  StepValues numbers_;  ///< one step, for the writeStep that fills it
  char step_prefix_[64] = {};    ///< "step," (or "step,time,") of the step being written
  std::size_t step_prefix_size_ = 0;
  /// Per table and row: the CSV-quoted labels, each followed by a comma ("j1,theta,").
  std::vector<std::vector<std::string>> row_labels_;
  std::vector<Buffer> buffers_;
  std::unique_ptr<detail::OutputDirectory> dir_;
  std::vector<int> fds_;                    ///< the temporaries' descriptors (-1: closed)
  std::vector<std::string> temporaries_;    ///< their names in the directory
  std::vector<long long> committed_bytes_;  ///< bytes in each file: whole steps, steps_committed_ of them
  long long steps_committed_ = 0;           ///< steps every file holds
  int last_committed_step_ = 0;             ///< the number of the last of them
  std::array<bool, kTableCount> written_;   ///< the tables select() keeps (all by default)
  int every_ = 1;
  OutputFormat format_ = OutputFormat::Csv;
  Units units_;
  /// Per table: the byte offsets, in one step of its .npy rows, of the fields that are empty in
  /// the CSV (NaN in the array whatever the numbers hold).
  std::array<std::vector<std::size_t>, kTableCount> npy_absent_;
  double time_start_ = 0.0, time_step_ = 0.0;  ///< setTime (time_step_ 0: no time column)
  long long steps_buffered_ = 0;            ///< steps in the files and the buffers
  int last_step_ = 0;                       ///< the number of the last step written
  int finish_error_ = 0;                    ///< the first errno of the last finish()
  std::string source_;
  bool open_ = false;
};

}  // namespace mixedloop
