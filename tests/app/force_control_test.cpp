// Force regulation on the plant (Ch. V): the workspace-scan calibration and force steps with the
// hybrid controller against a soft block. Short runs; label `scenario`.

#include "tendril/app/force_control.hpp"
#include "tendril/app/experiment.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kGram = 9.80665e-3;

VecX start(const model::Robot& robot, double theta_deg) {
  VecX psi = robot.psi_home();
  psi[robot.psi_index("insertion")] = 0.01;
  psi[robot.psi_index("seg1.theta")] = theta_deg * kDeg;
  psi[robot.psi_index("seg1.delta")] = 0.0;
  return psi;
}

CalibrationScanResult narrow_scan(const model::Robot& robot) {
  CalibrationScanOptions s;
  s.delta_min = -5.0 * kDeg;
  s.delta_max = 5.0 * kDeg;
  s.sweep_time = 2.0;
  s.psi_base = start(robot, 90.0);
  return calibrate_uncertainty_table(robot, sim::PlantOptions{}, s, 11);
}

TEST(ForceRegulation, TipSensorFeedbackSettlesOnTheStep) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  ForceTrialOptions o;
  o.psi0 = start(robot, 60.0);
  o.force = 10.0 * kGram;
  o.source = control::WrenchSource::kSensor;
  o.duration = 2.5;
  const ForceTrialResult r = run_force_trial(robot, o, 3);
  EXPECT_LT(r.sse, 0.5 * kGram);
  EXPECT_LT(r.rise_time, 1.2);
  EXPECT_LT(r.overshoot, 0.3);
  EXPECT_FALSE(r.contact_lost);
  EXPECT_EQ(r.plant_failures, 0);
  // Before the step the probe only touches the block.
  EXPECT_LT(std::abs(r.f_true.front()), 0.2 * kGram);
}

TEST(ForceRegulation, CalibratedTableReducesTheEstimatorError) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  const CalibrationScanResult cal = narrow_scan(robot);
  EXPECT_GT(cal.samples, 1000);
  ForceTrialOptions o;
  o.psi0 = start(robot, 40.0);
  o.force = 10.0 * kGram;
  o.duration = 2.5;
  const ForceTrialResult bare = run_force_trial(robot, o, 5);
  o.table = &cal.table;
  const ForceTrialResult lut = run_force_trial(robot, o, 5);
  // The loop regulates what it senses: the estimate settles on the reference either way.
  EXPECT_LT(std::abs(lut.steady_est - o.force), 0.5 * kGram);
  EXPECT_LT(lut.sse, 0.6 * bare.sse) << "bare " << bare.sse / kGram << " g, table " << lut.sse / kGram << " g";
  EXPECT_LT(lut.estimate_error, 0.6 * bare.estimate_error);
  EXPECT_FALSE(lut.contact_lost);
  RecordProperty("sse_bare_g", std::to_string(bare.sse / kGram));
  RecordProperty("sse_table_g", std::to_string(lut.sse / kGram));
}

TEST(ForceRegulation, ForceCalibrationAgainstTheTipSensorReducesTheError) {
  // Calibrated at 50 and 70 deg on a stiffer block, tested at 60 deg on the soft one.
  const model::Robot robot = model::builtin_robot("probe1seg");
  const CalibrationScanResult cal = narrow_scan(robot);
  ForceCalibrationOptions f;
  f.thetas = {50.0 * kDeg, 70.0 * kDeg};
  f.directions = {Vec3::UnitX()};
  f.trial.psi0 = start(robot, 90.0);
  f.trial.table = &cal.table;
  const ForceCalibrationResult fc = calibrate_force_estimator(robot, f, 13);
  EXPECT_EQ(fc.trials, 2);
  EXPECT_LT(fc.rms_after, 0.5 * fc.rms_before);
  ForceTrialOptions o;
  o.psi0 = start(robot, 60.0);
  o.force = 10.0 * kGram;
  o.duration = 2.5;
  o.table = &cal.table;
  const ForceTrialResult plain = run_force_trial(robot, o, 5);
  o.force_calibration = &fc.table;
  const ForceTrialResult calibrated = run_force_trial(robot, o, 5);
  EXPECT_LT(calibrated.sse, 0.5 * plain.sse) << "table only " << plain.sse / kGram << " g, calibrated "
                                              << calibrated.sse / kGram << " g";
  EXPECT_FALSE(calibrated.contact_lost);
}

TEST(ForceRegulationExperiment, FiguresOfIssue8) {
  // Tables V.2-V.3 on the plant. The experiment's checks are on the scanned tables alone, with
  // the capstan friction identified from them and the scan's tracked configuration: sse <= 1 g
  // in x and <= 2 g in y, rise <= 1.2 s, overshoot <= 30 % and no contact lost, all required
  // (docs/hybrid.md). With the force calibration against the tip sensor added, the sse targets
  // are met as well.
  ExperimentOptions o;
  o.seed = 1;
  o.quiet = true;
  o.write_files = false;
  const ExperimentResult r = run_experiment("force-regulation", o);
  ASSERT_EQ(r.rows.size(), 12u);
  ASSERT_EQ(r.checks.size(), 5u);
  for (const CheckResult& c : r.checks) EXPECT_TRUE(c.ok) << c.name << ": " << c.value;
  EXPECT_LE(r.metrics.at("force.x.sse_max_g"), 1.0);
  EXPECT_LE(r.metrics.at("force.y.sse_max_g"), 2.0);
  EXPECT_LE(r.metrics.at("force.force_calibrated.x.sse_max_g"), 1.0);
  EXPECT_LE(r.metrics.at("force.force_calibrated.y.sse_max_g"), 2.0);
  EXPECT_GT(r.metrics.at("friction.c0"), 0.0);
  EXPECT_GE(r.plots.size(), 4u);
  RecordProperty("sse_x_max_g", std::to_string(r.metrics.at("force.x.sse_max_g")));
  RecordProperty("sse_y_max_g", std::to_string(r.metrics.at("force.y.sse_max_g")));
}

TEST(ForceRegulation, CapstanFrictionFromTheScanReducesTheEstimatorError) {
  // The lines' friction identified from the two direction tables takes the load increment
  // back to the robot side: at 40 deg, 10 g in x the additive table alone leaves the largest
  // error of the x rows.
  const model::Robot robot = model::builtin_robot("probe1seg");
  const CalibrationScanResult cal = narrow_scan(robot);
  ForceTrialOptions o;
  o.psi0 = start(robot, 40.0);
  o.force = 10.0 * kGram;
  o.duration = 2.5;
  o.table = &cal.table;
  o.hybrid.kp_force = 10.0;
  o.sensing.direction_band = 0.5 * kDeg;
  const ForceTrialResult additive = run_force_trial(robot, o, 5);
  ASSERT_GT(cal.configuration_samples, 1000);
  o.capstan = statics::identify_capstan_friction(robot, robot.stage_index("seg1"), cal.table, start(robot, 90.0),
                                                 0.05, &cal.configuration);
  ASSERT_TRUE(o.capstan.identified);
  // The plant's lines (read here to score the identification, never by the estimator): kappa =
  // mu (wrap + bend), mu = 0.1 over a 45-degree wrap and the backbone's bend. This fast, narrow
  // scan (2 s sweeps over delta in [-5, 5] deg) identifies c0 = 0.130, c1 = 0.048 /rad (within
  // 0.034 over 30-70 deg); the additive fit of the two tables without the lag and the internal
  // load was 0.047 low at 40 deg on the experiment's scan.
  const model::Stage& st = robot.stage(robot.stage_index("seg1"));
  for (double th : {30.0, 50.0, 70.0}) {
    const double plant_kappa = st.segment.line.mu * (st.segment.line.wrap_angle + (90.0 - th) * kDeg);
    EXPECT_NEAR(o.capstan.exponent(th * kDeg), plant_kappa, 0.035) << "theta " << th << " c0 " << o.capstan.c0 << " c1 " << o.capstan.c1;
  }
  const ForceTrialResult capstan = run_force_trial(robot, o, 5);
  EXPECT_LT(capstan.estimate_error, 0.8 * additive.estimate_error)
      << "additive " << additive.estimate_error / kGram << " g, capstan " << capstan.estimate_error / kGram << " g";
  EXPECT_LT(capstan.sse, 0.8 * additive.sse);
  EXPECT_FALSE(capstan.contact_lost);
  // The estimator evaluated at the tracked configuration runs too (the figures: docs/hybrid.md).
  o.estimator_configuration = EstimatorConfiguration::kTracked;
  const ForceTrialResult tracked = run_force_trial(robot, o, 5);
  EXPECT_FALSE(tracked.contact_lost);
  EXPECT_LT(tracked.sse, 0.5 * o.force);
  RecordProperty("estimate_error_additive_g", std::to_string(additive.estimate_error / kGram));
  RecordProperty("estimate_error_capstan_g", std::to_string(capstan.estimate_error / kGram));
  RecordProperty("friction_c0", std::to_string(o.capstan.c0));
  RecordProperty("friction_c1_per_rad", std::to_string(o.capstan.c1));
}

TEST(CalibrationScan, FrictionMakesTheTwoDirectionsDiffer) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  const CalibrationScanResult cal = narrow_scan(robot);
  VecX bend(3), straighten(3);
  cal.table.lookup(statics::MotionDirection::kBending, 30.0 * kDeg, 0.0, bend);
  cal.table.lookup(statics::MotionDirection::kStraightening, 30.0 * kDeg, 0.0, straighten);
  EXPECT_GT((bend - straighten).cwiseAbs().maxCoeff(), 0.05) << bend.transpose() << " / " << straighten.transpose();
  EXPECT_TRUE(bend.allFinite() && straighten.allFinite());
}

TEST(CalibrationScan, RecordsTheConfigurationEachDirectionReached) {
  // The EM trackers on the base and end disks: the bending sweep stays less bent than commanded
  // (theta above the command), the straightening sweep more (below), as the lines' compliance,
  // backlash and friction leave them (docs/hybrid.md); delta stays near the command.
  const model::Robot robot = model::builtin_robot("probe1seg");
  const CalibrationScanResult cal = narrow_scan(robot);
  EXPECT_EQ(cal.configuration_samples, cal.samples);
  EXPECT_EQ(cal.configuration.num_values(), 2);
  for (double th : {30.0, 50.0, 70.0}) {
    Eigen::Vector2d bend, straighten;
    cal.configuration.lookup(statics::MotionDirection::kBending, th * kDeg, 0.0, bend);
    cal.configuration.lookup(statics::MotionDirection::kStraightening, th * kDeg, 0.0, straighten);
    EXPECT_GT(bend[0], 0.3 * kDeg) << th;
    EXPECT_LT(straighten[0], -0.3 * kDeg) << th;
    EXPECT_LT(std::abs(bend[1]), 0.5 * kDeg) << th;
  }
  // Without recording, the configuration table stays empty.
  CalibrationScanOptions s;
  s.delta_min = 0.0;
  s.delta_max = 0.0;
  s.sweep_time = 1.0;
  s.record_configuration = false;
  EXPECT_EQ(calibrate_uncertainty_table(robot, sim::PlantOptions{}, s, 3).configuration_samples, 0);
}

TEST(ForceRegulationExperiment, UnknownOrBadOverridesAreRejected) {
  ExperimentOptions o;
  o.quiet = true;
  o.write_files = false;
  o.overrides = {"bogus=1"};
  EXPECT_THROW(run_experiment("force-regulation", o), InputError);
  for (const char* bad : {"shape_iterations=x", "shape_iterations=-1", "shape_iterations=2.5", "shape_iterations=21"}) {
    o.overrides = {bad};
    EXPECT_THROW(run_experiment("force-regulation", o), InputError) << bad;
  }
}

TEST(ForceRegulation, BadOptionsAreRejected) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  ForceTrialOptions o;
  o.psi0 = VecX::Zero(2);
  EXPECT_THROW(run_force_trial(robot, o, 1), InputError);
  o.psi0 = start(robot, 60.0);
  o.push_direction = Vec3::Zero();
  EXPECT_THROW(run_force_trial(robot, o, 1), InputError);
  o.push_direction = Vec3::UnitX();
  o.block_stiffness = -1.0;
  EXPECT_THROW(run_force_trial(robot, o, 1), InputError);
  CalibrationScanOptions s;
  s.segment = "probe";
  EXPECT_THROW(calibrate_uncertainty_table(robot, sim::PlantOptions{}, s, 1), InputError);
}

}  // namespace
}  // namespace tendril::app
