#pragma once
// The HTML report of a run (`mlrobot report`, `mlrobot run --report`): one self-contained file
// with a 3D view of the mechanism animated over the steps (three.js), plots of every table
// (uPlot) and a summary. The page's scripts and the vendored libraries are compiled into the
// library (report/ in the source tree, embedded at build time), so nothing is read at run time.
//
// The page holds its data as JSON in <script type="application/json" id="mlrobot-data">: the
// model's topology, the kept steps (see ReportOptions::max_frames), per kept step the geometry
// (joint origins and axes, link frame origins, points, reaction forces; base frame) and the
// numbers of every table, written as the CSV writes them (shortest round trip), and the summary,
// which is taken over every step, kept or not.

#include <mixedloop/io.hpp>

#include <atomic>
#include <string>
#include <vector>

namespace mixedloop {

struct ReportOptions {
  /// Long runs are thinned to at most about this many frames: every k-th step with
  /// k = ceil(steps / max_frames) (rounded up to a multiple of output.every, so that the regular
  /// frames are steps the tables hold), always with the first and the last complete step and the
  /// steps of the summary's extrema (at most a few more). 0 keeps every step (every output.every-th
  /// with output.every).
  int max_frames = 1000;
  /// For a robot with loops, the thesis's comparison with its open-loop equivalent (compare.hpp,
  /// as `mlrobot compare` with no --keep): each actuator's effort in both robots over the frames,
  /// and their peak and RMS efforts over every complete step.
  bool compare = true;
};

/// One extremum of the summary: its value and the step where it was first reached.
struct ReportExtremum {
  std::string name;  ///< the joint, loop or check it is about ("" for a model-wide value)
  double value = 0;
  int step = 0;      ///< 0 if there was no complete step
};

/// The summary of a run, over every complete step. Its values and steps are those of
/// RunOutcome::summary (what `mlrobot run` prints), with the steps of the self-check maxima too.
struct ReportSummary {
  std::vector<ReportExtremum> peak_effort;  ///< per driven variable: max |effort| ("J" or "J.s" for effort_s)
  ReportExtremum min_sigma;                 ///< the smallest sigma_min over the loops (name: the loop)
  ReportExtremum max_residual;              ///< the largest closure residual (name: the loop)
  ReportExtremum max_wrench_imbalance;      ///< the dynamics self-checks, max |value|
  ReportExtremum max_power_residual;
};

/// What a report run gave: the run's outcome (the report covers its complete steps), the summary,
/// the steps kept as frames and the page.
struct Report {
  RunOutcome outcome;
  ReportSummary summary;
  std::vector<int> frames;  ///< the kept steps, increasing
  std::string html;
};

/// Runs every step of `config` in memory (as runAnalysis does, with the same numbers) and builds
/// the page. A numerical failure ends the run as in runAnalysis: the report holds the complete
/// steps and says where and why it stopped. A mobility failure throws InputError; `stop` as for
/// runAnalysis (the outcome then has stop_signal set and the page says so).
Report buildReport(const RunConfig& config, const ReportOptions& options = {},
                   const std::atomic<int>* stop = nullptr);

/// The name of the report's file in an output directory: "report.html".
inline const char* reportFileName() { return "report.html"; }

/// buildReport, then writes the page to `output_directory`/report.html (the directory created if
/// missing): through the temporary ".report.html.tmp-PID", created exclusively and never through
/// a symlink, renamed over the final name (a symlink there is replaced, its target untouched),
/// under the directory's lock (OutputDirectory, as the tables). A run stopped by `stop` writes
/// nothing. Throws OutputError naming the file with the system's reason (exit 5), InputError for
/// an output directory that cannot be created or a mobility failure (exit 3).
Report writeReport(const RunConfig& config, const std::string& output_directory,
                   const ReportOptions& options = {}, const std::atomic<int>* stop = nullptr);

}  // namespace mixedloop
