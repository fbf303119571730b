// Scenario tests of hybrid motion/force control in the runner (issue 8, docs/scenarios.md):
// the built-in force-step and palpation-scan scenarios meet the issue's figures, the intrinsic
// estimator with its force calibration, determinism, contact loss (retract / hold) and a
// bumpless disengage. Label `scenario` (release stage only).

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "scenario_test_util.hpp"
#include "tendril/app/loop.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {
namespace {

using test::expect_checks_pass;
using test::metric;
using test::run;

bool has_event(const RunResult& r, const std::string& what) {
  for (const std::string& e : r.events) {
    if (e.find(what) != std::string::npos) return true;
  }
  return false;
}

// Figure V.9 with tip-sensor feedback: three steps, each rising in <= 1.2 s with <= 30 %
// overshoot, steady within 1 g of its set-point, contact never lost.
TEST(HybridScenarios, ForceStepMeetsTheIssueFiguresWithTheTipSensor) {
  const RunResult r = run("force-step");
  expect_checks_pass(r);
  EXPECT_EQ(metric(r, "force.steps"), 3.0);
  for (int i = 1; i <= 3; ++i) {
    const std::string p = "force.step" + std::to_string(i) + ".";
    EXPECT_LE(metric(r, p + "rise_time_s"), 1.2) << i;
    EXPECT_LE(metric(r, p + "overshoot"), 0.3) << i;
    EXPECT_NEAR(metric(r, p + "steady_g"), 5.0 * i, 1.0) << i;
  }
  EXPECT_TRUE(has_event(r, "hybrid control engaged"));
  EXPECT_EQ(metric(r, "force.contact_loss_detected"), 0.0);
  // The touch point is held along the free directions.
  EXPECT_LE(metric(r, "motion.tangent_error_mm.max"), 1.0);
}

// The intrinsic estimator (V.14 tables of the calibration scan run at the start) with the force
// calibration against the tip sensor meets the same figures and sse <= 1 g; the tables alone
// leave a larger error (docs/hybrid.md).
TEST(HybridScenarios, ForceStepWithTheForceCalibratedIntrinsicEstimator) {
  const RunResult cal = run("force-step", {"controller.hybrid.source.type=intrinsic",
                                           "controller.hybrid.source.force_calibration=true"});
  expect_checks_pass(cal);
  EXPECT_GT(metric(cal, "calibration.samples"), 1000.0);
  const RunResult table = run("force-step", {"controller.hybrid.source.type=intrinsic"});
  EXPECT_EQ(metric(table, "force.contact_lost"), 0.0);
  EXPECT_LE(metric(table, "force.rise_time_s"), 1.2);
  EXPECT_GT(metric(table, "force.sse_g"), metric(cal, "force.sse_g"));
  // The lines' capstan friction identified from the same tables (and a 0.5 deg stick band of the
  // direction of motion) takes the load increment back to the robot side: a smaller error than
  // the tables alone (docs/hybrid.md).
  const RunResult capstan = run("force-step", {"controller.hybrid.source.type=intrinsic",
                                               "controller.hybrid.source.capstan_friction=true",
                                               "controller.hybrid.source.direction_band=0.5"});
  EXPECT_EQ(metric(capstan, "friction.identified"), 1.0);
  EXPECT_EQ(metric(capstan, "force.contact_lost"), 0.0);
  EXPECT_LT(metric(capstan, "force.sse_g"), 0.6 * metric(table, "force.sse_g"));
}

TEST(HybridScenarios, RunsAreDeterministic) {
  const RunResult a = run("force-step", {"duration=4", "controller.hybrid.source.type=intrinsic"});
  const RunResult b = run("force-step", {"duration=4", "controller.hybrid.source.type=intrinsic"});
  EXPECT_EQ(a.metrics, b.metrics);
  const RunResult c = run("force-step", {"duration=4", "controller.hybrid.source.type=intrinsic", "seed=2"});
  EXPECT_NE(a.metrics.at("force.step1.steady_g"), c.metrics.at("force.step1.steady_g"));
}

// A force-regulated raster over the diamond phantom never loses contact while engaged.
TEST(HybridScenarios, PalpationScanNeverLosesContact) {
  const RunResult r = run("palpation-scan");
  expect_checks_pass(r);
  EXPECT_EQ(metric(r, "force.contact_loss_detected"), 0.0);
  EXPECT_TRUE(has_event(r, "raster completed"));
}

// The block goes away while pressing: the sensed force drops, the loss is detected and the
// probe retracts (full motion control); with `hold` the motion is held and control stays engaged.
TEST(HybridScenarios, ContactLossRetractsOrHolds) {
  const std::vector<std::string> gone = {"duration=5", "environment.obstacles[0].disappear=3"};
  std::vector<std::string> retract = gone;
  retract.push_back("controller.hybrid.contact_loss.action=retract");
  const RunResult r = run("force-step", retract);
  EXPECT_GE(metric(r, "force.contact_loss_detected"), 1.0);
  EXPECT_TRUE(has_event(r, "contact lost (sensed): retracting"));
  EXPECT_GE(metric(r, "force.contact_lost"), 1.0);  // the plant's contact did go
  const RunResult h = run("force-step", gone);
  EXPECT_TRUE(has_event(h, "contact lost (sensed): motion held"));
  EXPECT_FALSE(has_event(h, "retracting"));
}

// Motion type trajectory: the tip follows the scenario's trajectory (a delta sinusoid swings it
// along y) along the free directions while the force branch presses along x.
TEST(HybridScenarios, TrajectoryMotionMovesAlongTheFreeDirectionsWhilePressing) {
  const std::vector<std::string> ov = {"duration=6",
                                       "controller.hybrid.motion.type=trajectory",
                                       "trajectory.type=sinusoid",
                                       "trajectory.coordinate=seg1.delta",
                                       "trajectory.amplitude=10",
                                       "trajectory.frequency=0.25",
                                       "trajectory.start=1",
                                       "checks=[]"};
  const Scenario sc = resolve_scenario("force-step", ov);
  const model::Robot robot = model::resolve_robot(sc.robot);
  std::unique_ptr<Simulation> sim = make_simulation(robot, sc);
  Loop loop(sc, robot, *sim);
  for (int k = 0; k < loop.num_ticks(); ++k) loop.tick(k);
  const RunResult r = loop.finish();
  EXPECT_EQ(metric(r, "force.contact_lost"), 0.0);
  EXPECT_LE(metric(r, "force.sse_g"), 1.0);
  EXPECT_LE(metric(r, "motion.tangent_error_mm.max"), 1.0);
  const Recorder& rec = loop.recorder();
  const int cy = rec.column("tip_true.y");
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < rec.rows(); ++i) {
    lo = std::min(lo, rec.at(i, cy));
    hi = std::max(hi, rec.at(i, cy));
  }
  EXPECT_GT(hi - lo, 2e-3) << "the tip swung " << (hi - lo) * 1e3 << " mm along y";
}

// Disengaging goes back to full motion control without a jump: the joint command moves by
// little more than the rate limit between recorded rows; with the feed-forward lag set to zero
// the same switch steps it by several times that (so the test can fail).
TEST(HybridScenarios, DisengagingIsBumpless) {
  auto max_step_around = [](const std::vector<std::string>& overrides, double t_switch) {
    const Scenario sc = resolve_scenario("force-step", overrides);
    const model::Robot robot = model::resolve_robot(sc.robot);
    std::unique_ptr<Simulation> sim = make_simulation(robot, sc);
    Loop loop(sc, robot, *sim);
    for (int k = 0; k < loop.num_ticks(); ++k) loop.tick(k);
    const Recorder& rec = loop.recorder();
    const int ct = rec.column("t"), cq = rec.column("q_cmd.seg1.b1");
    EXPECT_GE(cq, 0);
    double mx = 0.0;
    for (int r = 1; r < rec.rows(); ++r) {
      if (std::abs(rec.at(r, ct) - t_switch) > 0.1) continue;
      for (int j = 0; j < 3; ++j) mx = std::max(mx, std::abs(rec.at(r, cq + j) - rec.at(r - 1, cq + j)));
    }
    return mx;
  };
  const std::vector<std::string> base = {"duration=4", "controller.hybrid.engage.disengage_time=3",
                                         "controller.hybrid.contact_loss.retract_distance=0"};
  const double smooth = max_step_around(base, 3.0);
  std::vector<std::string> sharp = base;
  sharp.push_back("controller.hybrid.gains.feed_forward_time_constant=0");
  const double step = max_step_around(sharp, 3.0);
  EXPECT_GT(step, 2.0 * smooth) << "smooth " << smooth << " m, no lag " << step << " m";
  EXPECT_LT(smooth, 2e-5) << smooth;  // 20 um in 10 ms
}

}  // namespace
}  // namespace tendril::app
