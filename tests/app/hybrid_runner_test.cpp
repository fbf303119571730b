// The runner's hybrid motion/force controller (controller.type hybrid, docs/scenarios.md): the
// schema in SI, the force set-point profile, the allocation-free tick and the errors of a
// scenario the robot cannot run. The plant runs in hybrid_scenarios_test.cpp (label scenario).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tendril/app/loop.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/testing/alloc_counter.hpp"
#include "../support/null_simulation.hpp"

namespace tendril::app {
namespace {

constexpr double kGram = 9.80665e-3;

const char* kHybrid = R"(
robot: probe1seg
units: mm
angles: deg
duration: 1
plant: {probe_radius: 5, tip_force_sensor: true}
controller:
  type: hybrid
  hybrid:
    contact: {type: line, direction: [2, 0, 0], line: [0, 1, 1]}
    force:
      unit: g
      settle_window: 0.5
      setpoints:
        - {time: 0.5, force: 5, ramp: 0.5}
        - {time: 2, force: 10}
    motion:
      type: raster
      gain: 3
      speed: 5
      raster: {center: [18, 0, 50], along: [0, 0, 1], across: [0, 1, 0], length: 10, width: 4, lines: 3}
    gains: {kp_force: 10, ki_force: 1, integral_limit: 0.02, feed_forward_time_constant: 0.1}
    source: {type: intrinsic, table: none, force_calibration: false}
    engage: {on: contact, threshold: 3, approach_speed: 2, max_approach_time: 4, disengage_time: 8}
    contact_loss: {action: retract, threshold: 1, time: 0.2, retract_distance: 4, retract_speed: 2}
trajectory: {type: hold, from: {insertion: 20, seg1.theta: 72, seg1.delta: 0}}
)";

TEST(HybridScenario, LoadsInSiWithGramsAndNormalisedDirections) {
  const Scenario s = load_scenario_yaml(kHybrid, "h.yaml", ".");
  const HybridSpec& h = s.controller.hybrid;
  EXPECT_EQ(s.controller.type, "hybrid");
  EXPECT_EQ(h.contact, "line");
  EXPECT_EQ(h.direction, Vec3::UnitX());
  EXPECT_NEAR(h.line.dot(Vec3(0, 1, 1).normalized()), 1.0, 1e-15);
  ASSERT_EQ(h.force.size(), 2u);
  EXPECT_DOUBLE_EQ(h.force[0].force, 5 * kGram);
  EXPECT_EQ(h.force[0].ramp, 0.5);
  EXPECT_DOUBLE_EQ(h.force[1].force, 10 * kGram);
  EXPECT_DOUBLE_EQ(h.engage_threshold, 3 * kGram);
  EXPECT_DOUBLE_EQ(h.loss_threshold, 1 * kGram);
  EXPECT_EQ(h.raster_length, 0.01);
  EXPECT_EQ(h.raster_lines, 3);
  EXPECT_EQ(h.speed, 0.005);
  EXPECT_EQ(h.retract_distance, 0.004);
  EXPECT_EQ(h.source, "intrinsic");
  EXPECT_EQ(h.table, "none");
  EXPECT_EQ(h.on_contact_loss, "retract");
  // The resolved text (SI) reloads to itself.
  const Scenario again = load_scenario_yaml(s.text, "run/scenario.yaml", "run");
  EXPECT_EQ(again.text, s.text);
  EXPECT_EQ(again.controller.hybrid.force[1].force, h.force[1].force);
  EXPECT_EQ(again.controller.hybrid.line, h.line);
}

TEST(HybridScenario, OverridesReachTheHybridSection) {
  const Scenario s = load_scenario_yaml(kHybrid, "h.yaml", ".",
                                        {"controller.hybrid.gains.kp_force=7", "controller.hybrid.contact_loss.time=0.3"});
  EXPECT_EQ(s.controller.hybrid.kp_force, 7.0);
  EXPECT_EQ(s.controller.hybrid.loss_time, 0.3);
  // Switching the source re-validates the section: the intrinsic-only keys of the file now fail.
  try {
    load_scenario_yaml(kHybrid, "h.yaml", ".", {"controller.hybrid.source.type=tip_sensor"});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.hybrid.source.table: applies to the intrinsic force source only"),
              std::string::npos)
        << e.what();
  }
}

// The hybrid tick at 1 kHz (force loop at 200 Hz: the estimator, the state machine, both
// branches, the merge, the compensation) allocates nothing; also while engaged.
TEST(HybridRunner, TickAllocatesNothing) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  for (const char* engage : {"contact", "start"}) {
    for (const char* motion : {"hold", "raster", "trajectory"}) {
      SCOPED_TRACE(std::string(engage) + " " + motion);
      Scenario s = load_scenario_yaml(kHybrid, "h.yaml", ".");
      s.controller.hybrid.engage = engage;
      s.controller.hybrid.motion = motion;
      s.controller.hybrid.settle_time = 0.05;
      s.plant.tip_force_sensor = false;
      test::NullSimulation sim(robot);
      Loop loop(s, robot, sim);
      testing::AllocationScope scope;
      for (int k = 0; k < 600; ++k) loop.tick(k);
      EXPECT_EQ(scope.count(), 0u);
    }
  }
}

TEST(HybridRunner, ScenariosTheRobotCannotRunAreInputErrors) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  Scenario s = load_scenario_yaml(kHybrid, "h.yaml", ".");
  {
    Scenario t = s;
    t.controller.hybrid.source = "tip_sensor";
    test::NullSimulation sim(robot);  // no force/torque sensor
    try {
      Loop loop(t, robot, sim);
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("tip_sensor needs plant.tip_force_sensor"), std::string::npos) << e.what();
    }
  }
  {
    Scenario t = s;
    t.plant.probe_radius = 0.0;
    test::NullSimulation sim(robot);
    EXPECT_THROW(Loop(t, robot, sim), InputError);
  }
  {
    Scenario t = s;
    t.controller.hybrid.force.clear();
    test::NullSimulation sim(robot);
    EXPECT_THROW(Loop(t, robot, sim), InputError);
  }
  {
    Scenario t = s;
    t.controller.hybrid.raster_lines = 0;
    test::NullSimulation sim(robot);
    EXPECT_THROW(Loop(t, robot, sim), InputError);
  }
}

}  // namespace
}  // namespace tendril::app
