// Experiments: the table of built-ins, running one, and its folder (experiment.json, rows.csv,
// figures, report.html). See include/tendril/app/experiment.hpp and docs/experiments.md.

#include "tendril/app/experiment.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app_util.hpp"
#include "experiments/experiments.hpp"
#include "tendril/model/error.hpp"

namespace tendril::app {

namespace {

/// The built-in experiments, one line each: name, one-line description, default trials, entry.
std::vector<ExperimentInfo> make_table() {
  const ExperimentInfo table[] = {
      {"collision-stats", "SMD collision detection on the plant: false alarms in free motion, detection rate, latency and location per segment, dual-contact discrimination (Ch. IV)", 50, &experiments::run_collision_stats},
      {"contact-estimation", "Algorithm 5 on the plant per segment and contact disk: mean SMD per guessed disk, estimated disk and sigma (Tables IV.1-IV.3)", 5, &experiments::run_contact_estimation},
      {"csc-phase-lag", "configuration-space controller: phase lag and amplitude ratio of sinusoids 0.1-2 Hz on each theta and delta of bajo3seg, with and without the CSC (Figs. III.3-III.5)", 1, &experiments::run_csc_phase_lag},
      {"csc-quintic", "configuration-space controller: RMS errors of the Ch. III multi-DoF quintic under CSC, joint control and joint control with compensation (Figs. III.10-III.12)", 1, &experiments::run_csc_quintic},
      {"shape-estimation", "force-regulated scan of the diamond phantom under -0.1 N by hybrid control on probe1seg: shape RMS and max error, error map (Ch. V, Figs. V.15-V.17)", 1, &experiments::run_shape_estimation},
      {"stiffness-imaging", "five force-regulated scans at 5-25 g over a block with a stiff tube: stiffness map, ridge to tube axis, contrast (Ch. V, Fig. V.21)", 1, &experiments::run_stiffness_imaging},
      {"force-regulation", "hybrid force steps 5-15 g in x and 10 g in y at theta 80/60/40 deg (Tables V.2-V.3, Figs. V.9-V.12)", 1, &experiments::run_force_regulation},
  };
  std::map<std::string, ExperimentInfo> sorted;
  for (const ExperimentInfo& e : table) {
    sorted.emplace(e.name, e);
  }
  std::vector<ExperimentInfo> out;
  for (const auto& [name, e] : sorted) out.push_back(e);
  return out;
}

using Json = nlohmann::ordered_json;

Json number_or_null(double v) { return std::isfinite(v) ? Json(v) : Json(); }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

}  // namespace

bool ExperimentResult::all_checks_ok() const {
  return std::all_of(checks.begin(), checks.end(), [](const CheckResult& c) { return c.ok; });
}

const std::vector<ExperimentInfo>& builtin_experiments() {
  static const std::vector<ExperimentInfo> table = make_table();
  return table;
}

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t index) {
  // SplitMix64 (Steele, Lea, Flood 2014) of the seed, then of the mix with the index.
  auto mix = [](std::uint64_t z) {
    z += 0x9E3779B97F4A7C15ull;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  };
  return mix(mix(seed) ^ (index * 0xD1B54A32D192ED03ull + 1));
}

void add_check(ExperimentResult& r, const std::string& metric, const std::string& op, double limit) {
  CheckResult c;
  c.name = metric + " " + op + " " + detail::shortest(limit);
  c.limit = limit;
  const auto it = r.metrics.find(metric);
  c.value = it == r.metrics.end() ? std::nan("") : it->second;
  c.ok = detail::check_passes(op, c.value, limit);
  r.checks.push_back(std::move(c));
}

std::string experiment_json(const ExperimentResult& r) {
  Json j;
  j["experiment"] = r.experiment;
  j["seed"] = r.seed;
  j["trials"] = r.trials;
  Json metrics = Json::object();
  for (const auto& [k, v] : r.metrics) metrics[k] = number_or_null(v);
  j["metrics"] = metrics;
  Json rows = Json::array();
  for (const ExperimentRow& row : r.rows) {
    Json o = Json::object();
    for (const auto& [k, v] : row.cells) {
      if (const double* d = std::get_if<double>(&v)) {
        o[k] = number_or_null(*d);
      } else {
        o[k] = std::get<std::string>(v);
      }
    }
    rows.push_back(std::move(o));
  }
  j["rows"] = rows;
  Json checks = Json::array();
  for (const CheckResult& c : r.checks) {
    checks.push_back({{"name", c.name}, {"ok", c.ok}, {"value", number_or_null(c.value)}, {"limit", c.limit}});
  }
  j["checks"] = checks;
  j["notes"] = r.notes;
  return j.dump(2) + "\n";
}

std::vector<std::string> experiment_columns(const ExperimentResult& r) {
  std::vector<std::string> columns;
  for (const ExperimentRow& row : r.rows) {
    for (const auto& cell : row.cells) {
      if (std::find(columns.begin(), columns.end(), cell.first) == columns.end()) columns.push_back(cell.first);
    }
  }
  return columns;
}

namespace {

/// The row's value in `column`; null when the row has none.
const ExperimentValue* cell_of(const ExperimentRow& row, const std::string& column) {
  const auto it = std::find_if(row.cells.begin(), row.cells.end(), [&](const auto& cell) { return cell.first == column; });
  return it == row.cells.end() ? nullptr : &it->second;
}

}  // namespace

std::string experiment_csv(const ExperimentResult& r) {
  const std::vector<std::string> columns = experiment_columns(r);
  std::string out;
  for (size_t c = 0; c < columns.size(); ++c) out += (c ? "," : "") + csv_field(columns[c]);
  out += "\n";
  for (const ExperimentRow& row : r.rows) {
    for (size_t c = 0; c < columns.size(); ++c) {
      if (c) out += ",";
      const ExperimentValue* v = cell_of(row, columns[c]);
      if (v == nullptr) continue;
      if (const double* d = std::get_if<double>(v)) {
        if (std::isfinite(*d)) out += detail::shortest(*d);
      } else {
        out += csv_field(std::get<std::string>(*v));
      }
    }
    out += "\n";
  }
  return out;
}

namespace {

ReportData experiment_report_data(const ExperimentResult& r) {
  ReportData d;
  d.title = "Experiment " + r.experiment + (r.robot.empty() ? "" : " on " + r.robot);
  d.scenario = r.experiment;
  d.robot = r.robot;
  d.seed = r.seed;
  d.facts.push_back({"trials", std::to_string(r.trials)});
  d.facts.push_back({"rows", std::to_string(r.rows.size())});
  d.facts.push_back({"wall time", detail::shortest(std::round(r.wall_time_s * 100.0) / 100.0) + " s"});
  for (size_t i = 0; i < r.notes.size(); ++i) d.facts.push_back({"note " + std::to_string(i + 1), r.notes[i]});
  d.plots = r.plots;
  d.metrics = r.metrics;
  for (const CheckResult& c : r.checks) d.checks.push_back({c.name, c.ok, c.value, c.limit});
  // A summary page: the plots first, the rows as a table (4 significant digits; rows.csv and
  // experiment.json keep every digit).
  d.replay = false;
  ReportTable table;
  table.title = "Rows (rows.csv)";
  table.columns = experiment_columns(r);
  for (const ExperimentRow& row : r.rows) {
    std::vector<std::string> cells;
    for (const std::string& c : table.columns) {
      const ExperimentValue* v = cell_of(row, c);
      char buf[32] = "";
      if (v == nullptr) {
        cells.emplace_back();
      } else if (const double* x = std::get_if<double>(v)) {
        if (std::isfinite(*x)) std::snprintf(buf, sizeof buf, "%.4g", *x);  // as rows.csv: none when not finite
        cells.emplace_back(buf);
      } else {
        cells.push_back(std::get<std::string>(*v));
      }
    }
    table.rows.push_back(std::move(cells));
  }
  d.table = std::move(table);
  return d;
}

}  // namespace

void write_experiment_files(ExperimentResult& r, const std::filesystem::path& out_dir) {
  namespace fs = std::filesystem;
  const fs::path dir = out_dir.empty() ? fs::path("runs") / (r.experiment + "-" + detail::timestamp()) : out_dir;
  // Validate the report before anything is written.
  const ReportData data = experiment_report_data(r);
  validate_report(data);
  const fs::path partial = dir.string() + ".partial";
  try {
    fs::remove_all(partial);
    fs::create_directories(partial);
    r.dir = dir;
    detail::write_text(partial / "experiment.json", experiment_json(r));
    detail::write_text(partial / "rows.csv", experiment_csv(r));
    write_report(data, partial);
    if (fs::exists(dir)) fs::remove_all(dir);
    fs::rename(partial, dir);
  } catch (...) {
    r.dir.clear();
    std::error_code ec;
    fs::remove_all(partial, ec);
    throw;
  }
}

ExperimentResult run_experiment(const std::string& name, const ExperimentOptions& options) {
  const auto& table = builtin_experiments();
  const auto it = std::find_if(table.begin(), table.end(), [&](const ExperimentInfo& e) { return name == e.name; });
  if (it == table.end()) {
    std::string known;
    for (const ExperimentInfo& e : table) known += (known.empty() ? "" : ", ") + std::string(e.name);
    throw InputError("experiment: unknown name '" + name + "' (known: " + (known.empty() ? "none" : known) + ")");
  }
  if (options.trials < 0) throw InputError("experiment: --trials: must be >= 1, got " + std::to_string(options.trials));
  ExperimentOptions o = options;
  if (o.trials == 0) o.trials = it->default_trials;
  const auto start = std::chrono::steady_clock::now();
  ExperimentResult r = it->run(o);
  r.experiment = it->name;
  r.seed = o.seed;
  if (r.trials == 0) r.trials = o.trials;
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (o.write_files) write_experiment_files(r, o.out_dir);
  return r;
}

}  // namespace tendril::app
