#pragma once
// Experiments: sweeps of many runs (Monte-Carlo trials, parameter grids) that reproduce a
// table or a figure of the reference, run by `tendril experiment NAME` (INTERFACES.md).
//
// An experiment is a function from options to a result: metrics (dotted names, SI unless the
// name says otherwise), table rows, plots and checks. run_experiment() times it and writes the
// folder: experiment.json (the same JSON `--json` prints), rows.csv, figures/*.svg and
// report.html. The folder is written as <dir>.partial and renamed when complete.
//
// Adding one: write `ExperimentResult run_my_sweep(const ExperimentOptions&)` in
// src/app/experiments/<name>.cpp and add a line to the table in src/app/experiment.cpp.
// Use options.seed for every random source (trial i of a sweep: derive_seed(seed, i)), and
// options.trials (already resolved to the experiment's default when the caller gave none).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "tendril/app/report.hpp"
#include "tendril/app/runner.hpp"

namespace tendril::app {

struct ExperimentOptions {
  int trials = 0;                 ///< 0: the experiment's default
  std::uint64_t seed = 1;
  std::filesystem::path out_dir;  ///< empty: runs/<experiment>-<time>
  /// Nothing on standard error. Experiments print nothing themselves: they report through
  /// `progress` and `status`, which the command leaves empty when quiet.
  bool quiet = false;
  bool write_files = true;        ///< false: result only (tests)
  /// `--set key=value` overrides passed to every scenario the experiment runs.
  std::vector<std::string> overrides;
  /// Called by the experiment after each trial or grid point (may be empty): done of total.
  std::function<void(int done, int total)> progress;
  /// Reports progress if a callback was given.
  void report_progress(int done, int total) const {
    if (progress) progress(done, total);
  }
  /// Called with a one-line status of a long stage ("calibrating ...") (may be empty).
  std::function<void(const std::string& line)> status;
  /// Reports a status line if a callback was given (experiments print nothing themselves).
  void report_status(const std::string& line) const {
    if (status) status(line);
  }
};

/// One cell of a table row: a number or a text.
using ExperimentValue = std::variant<double, std::string>;

/// One row of the experiment's table: columns in order.
struct ExperimentRow {
  std::vector<std::pair<std::string, ExperimentValue>> cells;
  ExperimentRow& add(std::string column, double value) {
    cells.emplace_back(std::move(column), value);
    return *this;
  }
  ExperimentRow& add(std::string column, std::string value) {
    cells.emplace_back(std::move(column), std::move(value));
    return *this;
  }
  ExperimentRow& add(std::string column, const char* value) { return add(std::move(column), std::string(value)); }
};

struct ExperimentResult {
  std::string experiment;
  std::string robot;                      ///< main robot, for the report title (may be empty)
  std::uint64_t seed = 0;
  int trials = 0;
  std::map<std::string, double> metrics;
  std::vector<ExperimentRow> rows;
  std::vector<CheckResult> checks;
  std::vector<ReportPlot> plots;          ///< shown in report.html and written as SVG figures
  std::vector<std::string> notes;         ///< shown under the title of the report
  std::filesystem::path dir;              ///< the folder written (empty without files)
  double wall_time_s = 0.0;
  bool all_checks_ok() const;
};

using ExperimentFn = ExperimentResult (*)(const ExperimentOptions&);

struct ExperimentInfo {
  const char* name;
  const char* description;
  int default_trials;  ///< trials when the caller gives none (1 for a fixed grid)
  ExperimentFn run;
};

/// The built-in experiments, sorted by name.
const std::vector<ExperimentInfo>& builtin_experiments();

/// Runs a built-in experiment and, with write_files, writes its folder. Throws InputError for an
/// unknown name ("experiment: unknown name 'x' (known: a, b)") or trials < 0.
ExperimentResult run_experiment(const std::string& name, const ExperimentOptions& options);

/// Writes the experiment's folder (out_dir empty: runs/<experiment>-<time>): experiment.json,
/// rows.csv, figures/*.svg, report.html; as <dir>.partial renamed when complete. Sets result.dir.
/// Throws InputError for plots the report rejects (nothing written), std::runtime_error when the
/// file system refuses (nothing left behind).
void write_experiment_files(ExperimentResult& result, const std::filesystem::path& out_dir);

/// The JSON of INTERFACES.md: {"experiment", "seed", "trials", "metrics", "rows", "checks"}.
std::string experiment_json(const ExperimentResult& result);

/// The columns of the rows' table: the union of their columns in order of first appearance.
std::vector<std::string> experiment_columns(const ExperimentResult& result);

/// The rows as CSV: the union of the columns in order of first appearance, empty cells where a
/// row lacks a column, numbers in shortest round-trip form, texts quoted when needed.
std::string experiment_csv(const ExperimentResult& result);

/// Seed of trial `index` of a sweep seeded with `seed` (SplitMix64 of both): trials are
/// independent and any one can be re-run alone.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t index);

/// Adds a check "<metric> <op> <limit>" to result (a missing metric fails).
void add_check(ExperimentResult& result, const std::string& metric, const std::string& op, double limit);

}  // namespace tendril::app
