// Scenario tests of the Ch. III / Ch. VI control experiments (issue 6) against the plant with
// its default, non-ideal actuation: each runs a built-in scenario (shortened where that keeps the
// claim) and asserts the figure it must reach. Label `scenario` (release stage only).

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "scenario_test_util.hpp"
#include "tendril/app/experiment.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"

namespace tendril::app {
namespace {

using test::expect_checks_pass;
using test::metric;
using test::run;

// Figure: the CSC cuts the phase lag of seg1.theta at 0.5 Hz by >= 30 % against joint control
// alone (the joint loop without CSC or compensation, as in Ch. III).
TEST(ControlScenarios, CscCutsThePhaseLagOfSeg1ThetaAtHalfAHertzByAThird) {
  const RunResult csc = run("csc-phase-lag-seg1-theta");
  const RunResult joint =
      run("csc-phase-lag-seg1-theta", {"controller.type=joint", "controller.compensation=false"});
  expect_checks_pass(csc);
  const double lag_csc = metric(csc, "phase_lag_deg.csc.seg1.theta.f0_5");
  const double lag_joint = metric(joint, "phase_lag_deg.joint.seg1.theta.f0_5");
  EXPECT_GT(lag_joint, 0.0);
  EXPECT_LE(lag_csc, 0.7 * lag_joint) << "csc " << lag_csc << " deg, joint " << lag_joint << " deg";
}

// Figure: in csc-quintic every coordinate's RMS error <= 0.5 deg with the CSC and >= 3x below
// conventional joint control for the theta coordinates.
TEST(ControlScenarios, CscQuinticWithinHalfADegreeAndThreeTimesBelowJointControl) {
  const RunResult csc = run("csc-quintic");
  const RunResult joint = run("csc-quintic", {"controller.type=joint", "controller.compensation=false"});
  expect_checks_pass(csc);
  for (const char* c : {"seg1.theta", "seg1.delta", "seg2.theta", "seg2.delta", "seg3.theta", "seg3.delta"}) {
    EXPECT_LE(metric(csc, std::string("rms_error_deg.csc.") + c), 0.5) << c;
  }
  for (const char* c : {"seg1.theta", "seg2.theta", "seg3.theta"}) {
    const double e_csc = metric(csc, std::string("rms_error_deg.csc.") + c);
    const double e_joint = metric(joint, std::string("rms_error_deg.joint.") + c);
    EXPECT_GE(e_joint, 3.0 * e_csc) << c << ": joint " << e_joint << ", csc " << e_csc;
  }
}

// The experiment behind the comparison: three controllers, ratios as metrics, its checks pass,
// and the ratio against joint control with compensation is reported (about 2x, not 3x).
TEST(ControlScenarios, CscQuinticExperimentComparesTheThreeControllers) {
  ExperimentOptions o;
  o.quiet = true;
  o.write_files = false;
  const ExperimentResult r = run_experiment("csc-quintic", o);
  EXPECT_TRUE(r.all_checks_ok());
  EXPECT_EQ(r.rows.size(), 6u);
  EXPECT_GE(r.metrics.at("rms_ratio.joint_over_csc.theta_min"), 3.0);
  const double comp = r.metrics.at("rms_ratio.joint_comp_over_csc.theta_min");
  EXPECT_GT(comp, 1.0);
  EXPECT_LT(comp, r.metrics.at("rms_ratio.joint_over_csc.theta_min"));
}

// A 100 g weight on the tip: the CSC brings every theta back into its band within 1 s; joint
// control alone does not (the disturbance is real).
TEST(ControlScenarios, CscRecoversFromATipWeightAndJointControlDoesNot) {
  const RunResult csc = run("csc-disturbance", {"duration=4.5"});
  expect_checks_pass(csc);
  const RunResult joint = run("csc-disturbance", {"duration=4.5", "controller.type=joint"});
  for (const char* c : {"seg1.theta", "seg2.theta", "seg3.theta"}) {
    EXPECT_EQ(metric(csc, std::string("recovered.") + c), 1.0) << c;
    EXPECT_EQ(metric(joint, std::string("recovered.") + c), 0.0) << c;
    EXPECT_GT(metric(csc, std::string("disturbance.max_error_deg.") + c), metric(csc, std::string("disturbance.band_deg.") + c)) << c;
  }
}

// Telemanipulation from the recorded master motion on bajo3seg and turbt: eps_p and eps_o at
// rest, no NaN (no rejected rates), no actuator faster than the configured limit.
TEST(ControlScenarios, TeleopTrackReachesEpsPAndEpsOAtRestOnBothRobots) {
  for (const char* name : {"teleop-track", "teleop-track-turbt"}) {
    const RunResult r = run(name);
    expect_checks_pass(r);
    EXPECT_LE(metric(r, "teleop.model_pos_error_mm.final"), 0.5) << name;
    EXPECT_LE(metric(r, "teleop.model_ori_error_deg.final"), 1.0) << name;
    EXPECT_LE(metric(r, "teleop.max_joint_speed_mm_s"), 1.01 * metric(r, "teleop.joint_speed_limit_mm_s")) << name;
    EXPECT_EQ(metric(r, "teleop.rate_rejections"), 0.0) << name;
    EXPECT_TRUE(std::isfinite(metric(r, "teleop.pos_error_mm.final"))) << name;
  }
}

// Retraction into the resectoscope: theta1 never below theta1,safe by more than 0.5 deg on the
// true robot, while the primary task continues (segment 1 really goes in).
TEST(ControlScenarios, TurbtRetractKeepsTheFixtureWhileRetracting) {
  const RunResult r = run("turbt-retract");
  expect_checks_pass(r);
  EXPECT_LE(metric(r, "vf.violation_deg.max"), 0.5);
  EXPECT_LE(metric(r, "vf.insertion_min_mm"), -10.0);
}

}  // namespace
}  // namespace tendril::app
