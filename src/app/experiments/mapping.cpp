// `shape-estimation` and `stiffness-imaging` (Bajo 2013, Ch. V; docs/mapping.md): force-regulated
// scans of the diamond phantom and of the block with a stiff tube by hybrid motion/force control
// on probe1seg, the shape by thin-plate-spline interpolation, the stiffness image from five
// scans at 5-25 g with a linear spring model and its ridge.
//
// Parameters (`--set key=value`): source=estimator|sensor (force feedback), table=calibrated|none
// (the Ch. V look-up table for the estimator), lines=N (raster lines), speed=V [m/s].

#include <cmath>
#include <limits>
#include <memory>
#include <string>

#include "experiments/experiments.hpp"
#include "experiments/mapping_common.hpp"
#include "tendril/app/force_control.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app::experiments {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct MappingParams {
  control::WrenchSource source = control::WrenchSource::kEstimator;
  bool calibrated = true;
  int lines = 0;       // 0: the study's default
  double speed = 0.0;  // 0: the study's default
};

MappingParams parse_params(const std::string& experiment, const std::vector<std::string>& overrides) {
  MappingParams p;
  for (const std::string& o : overrides) {
    const size_t eq = o.find('=');
    const std::string key = o.substr(0, eq), value = eq == std::string::npos ? "" : o.substr(eq + 1);
    auto bad = [&](const std::string& rule) {
      return InputError(experiment + ": --set " + o + ": " + rule);
    };
    if (key == "source") {
      if (value == "estimator") p.source = control::WrenchSource::kEstimator;
      else if (value == "sensor") p.source = control::WrenchSource::kSensor;
      else throw bad("must be estimator or sensor");
    } else if (key == "table") {
      if (value == "calibrated") p.calibrated = true;
      else if (value == "none") p.calibrated = false;
      else throw bad("must be calibrated or none");
    } else if (key == "lines") {
      try {
        p.lines = std::stoi(value);
      } catch (...) {
        throw bad("must be an integer");
      }
      if (p.lines < 2 || p.lines > 60) throw bad("must be in [2, 60]");
    } else if (key == "speed") {
      try {
        p.speed = std::stod(value);
      } catch (...) {
        throw bad("must be a number");
      }
      if (!(p.speed >= 0.001 && p.speed <= 0.02)) throw bad("must be in [0.001, 0.02] m/s");
    } else {
      throw bad("unknown parameter (known: source, table, lines, speed)");
    }
  }
  return p;
}

// The Ch. V workspace scan over the band of delta the scans visit (the reference: the whole
// [-90, 90] deg), with the controllers' default plant.
std::unique_ptr<CalibrationScanResult> calibrate(const model::Robot& robot, const ExperimentOptions& options,
                                                 const char* name, ExperimentResult& res) {
  CalibrationScanOptions scan;
  scan.delta_min = -60.0 * kDeg;
  scan.delta_max = 60.0 * kDeg;
  scan.sweep_time = 4.0;
  scan.psi_base = robot.psi_home();
  scan.psi_base[robot.psi_index("insertion")] = 0.02;
  options.report_status(std::string(name) + ": calibrating the look-up table (workspace scan)");
  auto cal = std::make_unique<CalibrationScanResult>(
      calibrate_uncertainty_table(robot, sim::PlantOptions{}, scan, derive_seed(options.seed, 1000)));
  res.metrics["calibration.samples"] = cal->samples;
  res.notes.push_back("look-up table from the Ch. V workspace scan over delta in [-60, 60] deg");
  return cal;
}

void scan_metrics(ExperimentResult& res, const std::vector<const PalpationScanResult*>& scans) {
  int lost = 0, failures = 0, samples = 0, untouched = 0;
  double min_force = std::numeric_limits<double>::infinity(), time = 0.0;
  for (const PalpationScanResult* s : scans) {
    lost += s->lost_contact_samples;
    failures += s->plant_failures;
    samples += static_cast<int>(s->samples.size());
    untouched += s->touched ? 0 : 1;
    min_force = std::min(min_force, s->min_true_force);
    time += s->simulated_time;
  }
  res.metrics["scan.lost_contact_samples"] = lost + 1000 * untouched;
  res.metrics["scan.untouched_scans"] = untouched;
  res.metrics["scan.min_true_force_n"] = std::isfinite(min_force) ? min_force : 0.0;
  res.metrics["scan.samples"] = samples;
  res.metrics["scan.plant_failures"] = failures;
  res.metrics["scan.simulated_time_s"] = time;
}

const char* source_name(const MappingParams& p) {
  if (p.source == control::WrenchSource::kSensor) return "tip force sensor";
  return p.calibrated ? "intrinsic estimator, calibrated look-up table" : "intrinsic estimator, no look-up table";
}
}  // namespace

ExperimentResult run_shape_estimation(const ExperimentOptions& options) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  const MappingParams p = parse_params("shape-estimation", options.overrides);
  ExperimentResult res;
  res.robot = robot.name();
  std::unique_ptr<CalibrationScanResult> cal;
  if (p.source == control::WrenchSource::kEstimator && p.calibrated) cal = calibrate(robot, options, "shape-estimation", res);

  double rms = 0.0, mx = 0.0, rms_g = 0.0, mx_g = 0.0, mean_true = 0.0, mean_sensed = 0.0;
  std::vector<ShapeStudy> studies;
  std::vector<const PalpationScanResult*> scans;
  const int trials = std::max(1, options.trials);
  for (int trial = 0; trial < trials; ++trial) {
    ShapeStudyOptions so;
    so.setup.source = p.source;
    so.setup.table = cal ? &cal->table : nullptr;
    if (p.lines > 0) so.lines = p.lines;
    if (p.speed > 0.0) so.speed = p.speed;
    so.seed = derive_seed(options.seed, static_cast<std::uint64_t>(trial));
    options.report_status("shape-estimation: scan " + std::to_string(trial + 1) + " of " + std::to_string(trials));
    studies.push_back(run_shape_study(robot, so));
    const ShapeStudy& st = studies.back();
    rms = std::max(rms, st.rms_error);
    mx = std::max(mx, st.max_error);
    rms_g = std::max(rms_g, st.rms_error_geometric);
    mx_g = std::max(mx_g, st.max_error_geometric);
    mean_true += st.scan.mean_true_force / trials;
    mean_sensed += st.scan.mean_sensed_force / trials;
    options.report_progress(trial + 1, trials);
  }
  for (const ShapeStudy& st : studies) scans.push_back(&st.scan);
  scan_metrics(res, scans);
  res.metrics["shape.rms_error_mm"] = rms * 1e3;
  res.metrics["shape.max_error_mm"] = mx * 1e3;
  res.metrics["shape.rms_error_geometric_mm"] = rms_g * 1e3;
  res.metrics["shape.max_error_geometric_mm"] = mx_g * 1e3;
  res.metrics["shape.points"] = static_cast<double>(studies.front().points.size());
  res.metrics["shape.scored_nodes"] = studies.front().covered_nodes;
  res.metrics["scan.mean_true_force_n"] = mean_true;
  res.metrics["scan.mean_sensed_force_n"] = mean_sensed;

  // Rows and plots from the first trial: the error along grid lines of constant v (world y).
  const ShapeStudy& st = studies.front();
  const sensing::MapGrid& g = st.grid;
  ReportPlot err;
  err.id = "shape-error";
  err.title = "Shape error (estimate - ground truth) along lines of constant y (Fig. V.17)";
  err.y_label = "error";
  err.x_label = "u = z - z_c [mm]";
  ReportPlot prof;
  prof.id = "shape-profiles";
  prof.title = "Probe-centre surface height along lines of constant y: estimate and ground truth (Figs. V.15-V.16)";
  prof.y_label = "height";
  prof.x_label = err.x_label;
  for (int i = 0; i < g.nu; ++i) {
    err.time.push_back(g.u(i) * 1e3);
    prof.time.push_back(g.u(i) * 1e3);
  }
  const int stride = std::max(1, (g.nv - 1) / 6);
  for (int j = 0; j < g.nv; j += stride) {
    ReportSeries e{"y = " + std::to_string(static_cast<int>(std::lround(g.v(j) * 1e3))) + " mm", "m", {}};
    double s2 = 0.0, emax = 0.0;
    int n = 0;
    for (int i = 0; i < g.nu; ++i) {
      const int idx = i + g.nu * j;
      const double d = st.estimate[idx] - st.truth_tracked[idx];
      e.values.push_back(d);
      if (std::isfinite(d)) {
        s2 += d * d;
        emax = std::max(emax, std::abs(d));
        ++n;
      }
    }
    err.series.push_back(e);
    ExperimentRow row;
    row.add("y_mm", g.v(j) * 1e3)
        .add("scored_nodes", static_cast<double>(n))
        .add("rms_error_mm", n > 0 ? std::sqrt(s2 / n) * 1e3 : kNaN)
        .add("max_error_mm", n > 0 ? emax * 1e3 : kNaN);
    res.rows.push_back(std::move(row));
    if (std::abs(g.v(j)) < 1e-9 || j + stride >= g.nv || j == 0) {
      ReportSeries a{"estimate, " + e.name, "m", {}}, b{"ground truth, " + e.name, "m", {}};
      for (int i = 0; i < g.nu; ++i) {
        a.values.push_back(st.estimate[i + g.nu * j]);
        b.values.push_back(st.truth_tracked[i + g.nu * j]);
      }
      prof.series.push_back(std::move(a));
      prof.series.push_back(std::move(b));
    }
  }
  res.plots.push_back(std::move(prof));
  res.plots.push_back(std::move(err));
  res.notes.push_back(std::string("force feedback: ") + source_name(p) +
                      "; hybrid motion/force control, -0.1 N along x, points kept at >= 0.05 N");
  res.notes.push_back("ground truth as in the reference: the same tracker reading a probe that touches the phantom without force; "
                      "shape.*_geometric_mm compare with the phantom's geometry instead");
  add_check(res, "scan.lost_contact_samples", "==", 0.0);
  add_check(res, "shape.rms_error_mm", "<=", 1.0);
  return res;
}

ExperimentResult run_stiffness_imaging(const ExperimentOptions& options) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  const MappingParams p = parse_params("stiffness-imaging", options.overrides);
  ExperimentResult res;
  res.robot = robot.name();
  std::unique_ptr<CalibrationScanResult> cal;
  if (p.source == control::WrenchSource::kEstimator && p.calibrated) cal = calibrate(robot, options, "stiffness-imaging", res);

  StiffnessStudyOptions so;
  so.setup.source = p.source;
  so.setup.table = cal ? &cal->table : nullptr;
  if (p.lines > 0) so.lines = p.lines;
  if (p.speed > 0.0) so.speed = p.speed;
  so.seed = options.seed;
  options.report_status("stiffness-imaging: five scans at 5, 10, 15, 20, 25 g");
  const StiffnessStudy st = run_stiffness_study(robot, so);
  options.report_progress(1, 1);

  std::vector<const PalpationScanResult*> scans;
  for (const PalpationScanResult& s : st.scans) scans.push_back(&s);
  scan_metrics(res, scans);
  res.metrics["stiffness.inclusion_error_mm"] = st.inclusion_error * 1e3;
  res.metrics["stiffness.inclusion_error_geometric_mm"] = st.inclusion_error_geometric * 1e3;
  res.metrics["stiffness.contrast"] = st.ridge.contrast;
  res.metrics["stiffness.peak_n_per_mm"] = st.ridge.peak * 1e-3;
  res.metrics["stiffness.background_n_per_mm"] = st.ridge.background * 1e-3;
  res.metrics["stiffness.true_contrast"] = st.true_peak / st.true_background;
  res.metrics["stiffness.ridge_angle_deg"] =
      std::acos(std::min(1.0, std::abs(st.ridge.direction.dot(st.tracked_axis_direction)))) / kDeg;

  for (size_t s = 0; s < st.scans.size(); ++s) {
    const PalpationScanResult& r = st.scans[s];
    ExperimentRow row;
    row.add("scan", static_cast<double>(s + 1))
        .add("force_g", so.forces_g[s])
        .add("mean_true_force_g", r.mean_true_force / 9.80665e-3)
        .add("mean_sensed_force_g", r.mean_sensed_force / 9.80665e-3)
        .add("min_true_force_g", r.min_true_force / 9.80665e-3)
        .add("lost_contact_samples", static_cast<double>(r.lost_contact_samples))
        .add("samples", static_cast<double>(r.samples.size()));
    res.rows.push_back(std::move(row));
  }

  // Stiffness profiles across the tube (Fig. V.21) at several positions along it.
  const sensing::MapGrid& g = st.map.grid;
  ReportPlot prof;
  prof.id = "stiffness-profiles";
  prof.title = "Stiffness across the tube at several y (Fig. V.21); tube axis at u = " +
               std::to_string(st.tube_u * 1e3).substr(0, 4) + " mm";
  prof.y_label = "stiffness";
  prof.x_label = "u = z - z_c [mm]";
  for (int i = 0; i < g.nu; ++i) prof.time.push_back(g.u(i) * 1e3);
  const int stride = std::max(1, (g.nv - 1) / 4);
  for (int j = 0; j < g.nv; j += stride) {
    ReportSeries s{"y = " + std::to_string(static_cast<int>(std::lround(g.v(j) * 1e3))) + " mm", "N/m", {}};
    for (int i = 0; i < g.nu; ++i) s.values.push_back(st.map.at(i, j));
    prof.series.push_back(std::move(s));
  }
  ReportSeries truth{"phantom (true)", "N/m", {}};
  const sim::Obstacle ph = tube_phantom(0.0, st.tube_u);
  for (int i = 0; i < g.nu; ++i) {
    truth.values.push_back(sim::obstacle_stiffness(ph, ph.X_WT.transform(Vec3(g.u(i), 0.0, 0.0))));
  }
  prof.series.push_back(std::move(truth));
  res.plots.push_back(std::move(prof));
  // The ridge against the tube axis along y.
  ReportPlot ridge;
  ridge.id = "stiffness-ridge";
  ridge.title = "Ridge of the stiffness map and the tube axis (as tracked) along the tube";
  ridge.y_label = "u";
  ridge.x_label = "y [mm]";
  ReportSeries rs{"ridge", "m", {}}, ax{"tube axis", "m", {}};
  for (int j = 0; j < g.nv; ++j) {
    const double v = g.v(j);
    ridge.time.push_back(v * 1e3);
    const Vec2& d = st.ridge.direction;
    rs.values.push_back(std::abs(d.y()) > 1e-9 ? st.ridge.point.x() + d.x() * (v - st.ridge.point.y()) / d.y() : kNaN);
    const Vec2& a = st.tracked_axis_direction;
    ax.values.push_back(st.tracked_axis_point.x() + a.x() * (v - st.tracked_axis_point.y()) / a.y());
  }
  ridge.series.push_back(std::move(rs));
  ridge.series.push_back(std::move(ax));
  res.plots.push_back(std::move(ridge));
  res.notes.push_back(std::string("force feedback: ") + source_name(p) +
                      "; five scans at 5, 10, 15, 20, 25 g; linear spring model per map node");
  res.notes.push_back("phantom: 0.15 N/mm silicone, 0.30 N/mm over a tube along y (V.21); the error is measured to the tube axis as "
                      "the tracker sees it (stiffness.inclusion_error_geometric_mm: to the true axis)");
  add_check(res, "scan.lost_contact_samples", "==", 0.0);
  add_check(res, "stiffness.inclusion_error_mm", "<=", 2.0);
  return res;
}

}  // namespace tendril::app::experiments
