// `tendril experiment force-regulation`: Tables V.2-V.3 and Figures V.9-V.12 of Bajo (2013) on
// the simulated probe1seg: force steps of 5, 10, 15 g along x and 10 g along y at theta = 80,
// 60, 40 deg (delta = 0) against a soft silicone block, hybrid motion/force control with the
// intrinsic wrench estimator and a look-up table calibrated by the Ch. V workspace scan.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "experiments.hpp"
#include "tendril/app/force_control.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app::experiments {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kGram = 9.80665e-3;  // [N] per gram-force

std::string label(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

}  // namespace

ExperimentResult run_force_regulation(const ExperimentOptions& options) {
  // --set shape_iterations=N: the estimator's lever of the tip force on the segment's loaded
  // shape (statics::WrenchEstimateOptions::shape_iterations; 0, the default: the arc of V.30).
  int shape_iterations = 0;
  for (const std::string& o : options.overrides) {
    const size_t eq = o.find('=');
    const std::string key = o.substr(0, eq), value = eq == std::string::npos ? "" : o.substr(eq + 1);
    if (key != "shape_iterations") {
      throw InputError("force-regulation: --set " + o + ": unknown key (known: shape_iterations)");
    }
    size_t used = 0;
    try {
      shape_iterations = std::stoi(value, &used);
    } catch (...) {
      used = 0;
    }
    if (used == 0 || used != value.size() || shape_iterations < 0 || shape_iterations > 20) {
      throw InputError("force-regulation: --set " + o + ": shape_iterations must be an integer in [0, 20]");
    }
  }
  const model::Robot robot = model::builtin_robot("probe1seg");
  ExperimentResult res;
  res.robot = robot.name();

  sim::PlantOptions plant;  // the plant's default friction, line compliance and load cells

  // The Ch. V workspace scan, over the delta band these trials visit (the reference scans
  // delta in [-90, 90] deg; the table is the same 5-degree grid).
  CalibrationScanOptions scan;
  scan.delta_min = -15.0 * kDeg;
  scan.delta_max = 15.0 * kDeg;
  scan.sweep_time = 4.0;
  scan.psi_base = robot.psi_home();
  scan.psi_base[robot.psi_index("insertion")] = 0.01;
  const CalibrationScanResult cal =
      calibrate_uncertainty_table(robot, plant, scan, derive_seed(options.seed, 1000));
  res.metrics["calibration.samples"] = cal.samples;
  res.metrics["calibration.simulated_time_s"] = cal.simulated_time;
  const statics::CapstanFriction capstan =
      statics::identify_capstan_friction(robot, robot.stage_index("seg1"), cal.table, scan.psi_base, 0.05,
                                         cal.configuration_samples > 0 ? &cal.configuration : nullptr);
  res.metrics["friction.c0"] = capstan.c0;
  res.metrics["friction.c1_per_rad"] = capstan.c1;
  res.metrics["friction.fit_rms_n"] = capstan.rms;
  res.metrics["friction.nodes"] = capstan.nodes;

  // Force calibration of the estimator against the tip force sensor on a stiffer calibration
  // block, at theta = 15, 25, ... 75 deg (between the trial configurations; beyond 75 deg the
  // 75-degree fit holds), pressing along +x and +y (beyond the reference, docs/hybrid.md). Only
  // the *_force_calibrated_g columns use it; the checks are on the tables alone.
  ForceCalibrationOptions fco;
  for (int d = 15; d <= 75; d += 10) fco.thetas.push_back(d * kDeg);
  fco.directions = {Vec3::UnitX(), Vec3::UnitY()};
  fco.trial.psi0 = scan.psi_base;
  fco.trial.table = &cal.table;
  fco.trial.capstan = capstan;
  fco.trial.plant = plant;
  fco.trial.sensing.estimate.shape_iterations = shape_iterations;
  const ForceCalibrationResult fcal = calibrate_force_estimator(robot, fco, derive_seed(options.seed, 2000));
  res.metrics["force_calibration.rms_before_g"] = fcal.rms_before / kGram;
  res.metrics["force_calibration.rms_after_g"] = fcal.rms_after / kGram;

  struct Row {
    const char* axis;
    double theta_deg, force_g;
  };
  std::vector<Row> grid;
  for (double th : {80.0, 60.0, 40.0}) {
    for (double g : {5.0, 10.0, 15.0}) grid.push_back({"x", th, g});
  }
  for (double th : {80.0, 60.0, 40.0}) grid.push_back({"y", th, 10.0});

  double sse_x = 0.0, sse_y = 0.0, rise_max = 0.0, over_max = 0.0, est_max = 0.0;
  double cal_x = 0.0, cal_y = 0.0, trk_x = 0.0, trk_y = 0.0;
  int lost = 0, failures = 0;
  ReportPlot plot_y;
  plot_y.id = "force-step-y";
  plot_y.title = "Force step in y, 10 g, theta = 80, 60, 40 deg (Fig. V.12)";
  plot_y.y_label = "force";
  ReportPlot plot_x;
  for (size_t i = 0; i < grid.size(); ++i) {
    const Row& g = grid[i];
    const bool is_x = std::string(g.axis) == "x";
    ForceTrialOptions o;
    o.psi0 = scan.psi_base;
    o.psi0[robot.psi_index("seg1.theta")] = g.theta_deg * kDeg;
    o.psi0[robot.psi_index("seg1.delta")] = 0.0;
    o.push_direction = is_x ? Vec3::UnitX() : Vec3::UnitY();
    o.force = g.force_g * kGram;
    o.table = &cal.table;
    o.capstan = capstan;
    o.plant = plant;
    // K_f,p = 10 /s: the y rows at theta = 40 deg rise in 1.6 s with the default 6 /s (the model
    // underestimates the compliance in delta there); x rows stay without overshoot.
    o.hybrid.kp_force = 10.0;
    // The lines stay stuck in their capstan band until theta has come back by about
    // 2 sinh(kappa) |tau| c_a / r (0.9 deg for 1.5 N on a line at kappa = 0.12): without the
    // band, load-cell noise flips the direction, the friction factor with it, and the loop
    // chatters (contact lost at 40 deg, 5 g). 0.3 and 1 deg give the same figures.
    o.sensing.direction_band = 0.5 * kDeg;
    // With --set shape_iterations=N the tip force's lever on the segment's shape under the load
    // instead of the arc (V.30 beyond constant curvature, docs/statics.md).
    o.sensing.estimate.shape_iterations = shape_iterations;
    // The trial with the tables and the friction identified from them (the figures of the
    // checks), the same at the tracked configuration, and with the force calibration added.
    const ForceTrialResult r = run_force_trial(robot, o, derive_seed(options.seed, i));
    o.estimator_configuration = EstimatorConfiguration::kTracked;
    const ForceTrialResult rt = run_force_trial(robot, o, derive_seed(options.seed, i));
    o.estimator_configuration = EstimatorConfiguration::kCommanded;
    o.force_calibration = &fcal.table;
    const ForceTrialResult rc = run_force_trial(robot, o, derive_seed(options.seed, i));
    const double sse_g = r.sse / kGram, est_g = r.estimate_error / kGram;
    ExperimentRow row;
    row.add("axis", g.axis)
        .add("theta_deg", g.theta_deg)
        .add("force_g", g.force_g)
        .add("rise_time_s", r.rise_time)
        .add("sse_g", sse_g)
        .add("estimate_error_g", est_g)
        .add("overshoot", r.overshoot)
        .add("steady_force_g", r.steady_true / kGram)
        .add("steady_estimate_g", r.steady_est / kGram)
        .add("contact_lost", r.contact_lost ? 1.0 : 0.0)
        .add("sse_tracked_g", rt.sse / kGram)
        .add("estimate_error_tracked_g", rt.estimate_error / kGram)
        .add("sse_force_calibrated_g", rc.sse / kGram)
        .add("estimate_error_force_calibrated_g", rc.estimate_error / kGram);
    res.rows.push_back(std::move(row));
    options.report_progress(static_cast<int>(i) + 1, static_cast<int>(grid.size()));
    (is_x ? sse_x : sse_y) = std::max(is_x ? sse_x : sse_y, sse_g);
    (is_x ? trk_x : trk_y) = std::max(is_x ? trk_x : trk_y, rt.sse / kGram);
    (is_x ? cal_x : cal_y) = std::max(is_x ? cal_x : cal_y, rc.sse / kGram);
    rise_max = std::max(rise_max, r.rise_time);
    over_max = std::max(over_max, r.overshoot);
    est_max = std::max(est_max, est_g);
    lost += r.contact_lost;
    failures += r.plant_failures;

    // Figures V.9-V.12: desired, true (the reference's ATI Nano 17) and estimated force.
    auto grams = [](const std::vector<double>& v) {
      std::vector<double> out(v.size());
      std::transform(v.begin(), v.end(), out.begin(), [](double f) { return f / kGram; });
      return out;
    };
    const std::string tag = label(g.force_g) + " g" + (std::string(g.axis) == "y" ? ", theta " + label(g.theta_deg) : "");
    ReportPlot& p = std::string(g.axis) == "x" ? plot_x : plot_y;
    if (std::string(g.axis) == "x" && g.force_g == 5.0) {
      plot_x = ReportPlot{};
      plot_x.id = "force-step-x-theta" + label(g.theta_deg);
      plot_x.title = "Force step in x at theta = " + label(g.theta_deg) + " deg (Fig. V." +
                     (g.theta_deg == 80.0 ? "9" : g.theta_deg == 60.0 ? "10" : "11") + ")";
      plot_x.y_label = "force";
    }
    if (p.time.empty()) p.time = r.time;
    p.series.push_back({"desired " + tag, "g", grams(r.f_ref)});
    p.series.push_back({"true " + tag, "g", grams(r.f_true)});
    p.series.push_back({"estimated " + tag, "g", grams(r.f_est)});
    if (std::string(g.axis) == "x" && g.force_g == 15.0) res.plots.push_back(plot_x);
  }
  res.plots.push_back(plot_y);

  res.metrics["force.x.sse_max_g"] = sse_x;
  res.metrics["force.y.sse_max_g"] = sse_y;
  res.metrics["force.rise_time_max_s"] = rise_max;
  res.metrics["force.overshoot_max"] = over_max;
  res.metrics["force.estimate_error_max_g"] = est_max;
  res.metrics["force.contact_lost_trials"] = lost;
  res.metrics["force.tracked.x.sse_max_g"] = trk_x;
  res.metrics["force.tracked.y.sse_max_g"] = trk_y;
  res.metrics["force.force_calibrated.x.sse_max_g"] = cal_x;
  res.metrics["force.force_calibrated.y.sse_max_g"] = cal_y;
  res.metrics["plant.failures"] = failures;
  add_check(res, "force.x.sse_max_g", "<=", 1.0);
  add_check(res, "force.y.sse_max_g", "<=", 2.0);
  add_check(res, "force.rise_time_max_s", "<=", 1.2);
  add_check(res, "force.overshoot_max", "<=", 0.3);
  add_check(res, "force.contact_lost_trials", "==", 0.0);
  res.notes.push_back("probe1seg against a silicone block of 300 N/m; plant defaults (line friction 0.1 over 45 deg, line compliance, load-cell noise 0.05 N)");
  res.notes.push_back("look-up table from the Ch. V workspace scan over delta in [-15, 15] deg, 5-degree grid, bending and straightening tables; the lines' capstan friction identified from the two tables (friction.c0, friction.c1_per_rad) takes the load increment back to the robot side");
  res.metrics["estimator.shape_iterations"] = shape_iterations;
  if (shape_iterations > 0) {
    res.notes.push_back("the estimator takes the tip force's lever on the segment's shape under the load (the section moment balance beyond constant curvature, " + std::to_string(shape_iterations) + " re-estimates per tick)");
  }
  res.notes.push_back("force gain K_f,p = 10 /s, no integral term; checks on the tables alone at the commanded configuration; *_tracked_g: the estimator at the EM-tracked configuration (III.9-III.11); *_force_calibrated_g: the estimator also force-calibrated against the tip sensor (1000 N/m block, theta 15-75 deg by 10 deg)");
  res.notes.push_back("sse: |mean true contact force over the last second - reference|; rise time 10 % to 90 % of the true force");
  res.trials = static_cast<int>(grid.size());
  return res;
}

}  // namespace tendril::app::experiments
