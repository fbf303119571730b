// Online collision detection in the runner (sensing.collision): the scenario section, the tick
// (allocation-free, reaction applied), the recorded signals and the trial API. Fast: the plant
// is replaced by test::NullSimulation (static tracker poses, so the SMD of a moving command
// deviates at once) or the scenarios run only for the placement checks.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "../support/null_simulation.hpp"
#include "tendril/app/collision_trial.hpp"
#include "tendril/app/loop.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/math/trajectory.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::app {
namespace {

constexpr double kDeg = M_PI / 180.0;

Scenario moving_scenario(const model::Robot& robot) {
  Scenario sc;
  sc.name = "test-collision";
  sc.robot = robot.name();
  sc.text = "name: test-collision\n";
  sc.duration = 2.5;
  sc.controller.compensation = true;
  sc.trajectory.type = "quintic";
  sc.trajectory.from = VecX(6);
  sc.trajectory.to = VecX(6);
  sc.trajectory.from << 72 * kDeg, 0, 72 * kDeg, 0, 72 * kDeg, 45 * kDeg;
  sc.trajectory.to << 45 * kDeg, 45 * kDeg, 45 * kDeg, -45 * kDeg, 45 * kDeg, 45 * kDeg;
  sc.trajectory.duration = 2.0;
  sc.sensing.collision.enabled = true;
  return sc;
}

TEST(CollisionRunner, ScenarioSectionIsReadWrittenAndValidated) {
  const std::string yaml = R"(name: s
robot: bajo3seg
units: mm
angles: deg
sensing:
  collision:
    enabled: true
    detectors: both
    threshold: fixed
    epsilon: 4
    window_q: 10
    zeta: 5.7295779513082321
    zeta_alpha: 6
    gate_wait_s: 0.1
    baseline_cusum_weight: 0.5
    reaction: stop_segments
    rearm_s: 1.5
    locate_with_load_cells: false
    identify_with_load_cells: false
    jfd: {xi_floor: 0.003, window_q: 8}
)";
  const Scenario s = load_scenario_yaml(yaml, "test.yaml", "");
  const CollisionSpec& c = s.sensing.collision;
  EXPECT_TRUE(c.enabled);
  EXPECT_EQ(c.detectors, "both");
  EXPECT_EQ(c.threshold, "fixed");
  EXPECT_DOUBLE_EQ(c.epsilon, 4e-3);
  EXPECT_EQ(c.window_q, 10);
  EXPECT_NEAR(c.zeta, 0.1, 1e-15);
  EXPECT_DOUBLE_EQ(c.zeta_alpha, 6.0);
  EXPECT_DOUBLE_EQ(c.gate_wait_s, 0.1);
  EXPECT_DOUBLE_EQ(c.baseline_cusum_weight, 0.5);
  EXPECT_EQ(s.controller.reaction, "stop_segments");
  EXPECT_DOUBLE_EQ(c.rearm_s, 1.5);
  EXPECT_DOUBLE_EQ(c.jfd_xi_floor, 0.003);
  EXPECT_EQ(c.jfd_window_q, 8);
  EXPECT_FALSE(c.locate_with_load_cells);
  EXPECT_FALSE(c.identify_with_load_cells);
  EXPECT_FALSE(scenario_detector_options(s).force_location.enabled);
  const sensing::ForceLocationOptions on =
      scenario_detector_options(load_scenario_yaml("name: s\nsensing: {collision: {enabled: true}}\n", "d.yaml", ""))
          .force_location;
  EXPECT_TRUE(on.enabled && on.locate && on.identify) << "on by default";
  // Identification alone keeps the load cells' history but not their location.
  const sensing::ForceLocationOptions id = scenario_detector_options(
      load_scenario_yaml("name: s\nsensing: {collision: {enabled: true, locate_with_load_cells: false}}\n", "i.yaml", ""))
      .force_location;
  EXPECT_TRUE(id.enabled && id.identify);
  EXPECT_FALSE(id.locate);
  // The resolved text loads back to the same section.
  const Scenario t = load_scenario_yaml(s.text, "again.yaml", "");
  EXPECT_EQ(t.sensing.collision.detectors, "both");
  EXPECT_DOUBLE_EQ(t.sensing.collision.epsilon, 4e-3);
  EXPECT_EQ(t.controller.reaction, "stop_segments");
  EXPECT_EQ(t.sensing.collision.jfd_window_q, 8);
  EXPECT_DOUBLE_EQ(t.sensing.collision.zeta_alpha, 6.0);
  EXPECT_DOUBLE_EQ(t.sensing.collision.gate_wait_s, 0.1);
  EXPECT_DOUBLE_EQ(t.sensing.collision.baseline_cusum_weight, 0.5);
  EXPECT_FALSE(t.sensing.collision.locate_with_load_cells);
  EXPECT_FALSE(t.sensing.collision.identify_with_load_cells);

  auto error_of = [](const std::string& text) {
    try {
      load_scenario_yaml(text, "bad.yaml", "");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  // One bad line of sensing.collision each, and a fragment its error must contain.
  const std::pair<const char*, const char*> bad_lines[] = {
      {"detectors: eyes", "detectors"},
      {"window_q: 2.5", "whole number"},
      {"filter_window: 64", "odd"},
      {"zeta_alpha: 0.5", "must be > 1"},
      {"gate_wait_s: -1", "gate_wait_s"},
      {"baseline_cusum_weight: 1.5", "[0, 1]"},
      {"sigma: 1", "unknown key"},
      {"locate_with_load_cells: maybe", "locate_with_load_cells"},
      {"identify_with_load_cells: 2", "identify_with_load_cells"},
  };
  for (const auto& [line, fragment] : bad_lines) {
    EXPECT_NE(error_of(std::string("name: s\nsensing:\n  collision:\n    ") + line + "\n").find(fragment),
              std::string::npos)
        << line;
  }
  EXPECT_NE(error_of("name: s\ncontroller:\n  reaction: hold\nsensing:\n  collision:\n    reaction: none\n")
                .find("contradicts"),
            std::string::npos);
  // --set reaches the section.
  const Scenario o = load_scenario_yaml("name: s\n", "o.yaml", "",
                                        {"sensing.collision.enabled=true", "sensing.collision.window_q=7"});
  EXPECT_TRUE(o.sensing.collision.enabled);
  EXPECT_EQ(o.sensing.collision.window_q, 7);
}

TEST(CollisionRunner, DetectorWithoutTrackersIsRejected) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  Scenario sc = moving_scenario(robot);
  sc.plant.tracker.enabled = false;
  sc.obstacles.clear();
  RunOptions opt;
  opt.write_files = false;
  EXPECT_THROW(run_scenario(sc, opt), InputError);
}

// Static tracker poses under a moving command: the SMD deviates at once, every segment is
// detected within the first detection window, the reaction stops the constrained segments
// (their command holds) and Algorithm 5 runs -- all without allocating.
TEST(CollisionRunner, TickWithDetectionReactionAndLocationAllocatesNothing) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  for (const char* detectors : {"smd", "either"}) {
    SCOPED_TRACE(detectors);
    test::NullSimulation sim(robot);
    Scenario sc = moving_scenario(robot);
    sc.sensing.collision.detectors = detectors;
    sc.controller.reaction = "stop_segments";
    Loop loop(sc, robot, sim);
    testing::AllocationScope scope;
    for (int k = 0; k < loop.num_ticks(); ++k) loop.tick(k);
    EXPECT_EQ(scope.count(), 0u);
    ASSERT_NE(loop.collision(), nullptr);
    const RunResult r = loop.finish();
    for (const char* seg : {"seg1", "seg2", "seg3"}) {
      EXPECT_EQ(r.metrics.at(std::string("collision.detected.") + seg), 1.0) << seg;
    }
    // The detection stops its segment: from then on its commanded coordinates hold. (The
    // load cells of NullSimulation read 0: with "either" the JFD fires first.)
    const Recorder& rec = loop.recorder();
    const std::string flag = std::string(detectors) == "smd" ? "smd_detected.seg3" : "jfd_detected.seg3";
    const int c_flag = rec.column(flag), c_cmd = rec.column("psi_cmd.seg3.theta");
    const int c_des = rec.column("psi_des.seg3.theta");
    ASSERT_GE(c_flag, 0);
    ASSERT_GE(c_cmd, 0);
    int first = -1;
    for (int i = 0; i < rec.rows() && first < 0; ++i) {
      if (rec.at(i, c_flag) > 0.5) first = i;
    }
    ASSERT_GT(first, 0);
    ASSERT_LT(first + 20, rec.rows());
    EXPECT_NEAR(rec.at(first + 20, c_cmd), rec.at(first + 2, c_cmd), 1e-12);
    EXPECT_GT(std::abs(rec.at(first + 20, c_des) - rec.at(first + 20, c_cmd)), 1e-3);
  }
}

TEST(CollisionRunner, RecordsTheSignalsAndReportsEvents) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  test::NullSimulation sim(robot);
  Scenario sc = moving_scenario(robot);
  Loop loop(sc, robot, sim);
  for (int k = 0; k < loop.num_ticks(); ++k) loop.tick(k);
  const Recorder& rec = loop.recorder();
  for (const char* c : {"smd.seg1", "smd_threshold.seg2", "smd_detected.seg3", "contact_true.seg1"}) {
    EXPECT_GE(rec.column(c), 0) << c;
  }
  EXPECT_GE(rec.column("jfd.seg1"), 0);  // detectors: either by default (the SMD or the capstan JFD)
  {
    Scenario smd_only = moving_scenario(robot);
    smd_only.sensing.collision.detectors = "smd";
    test::NullSimulation sim2(robot);
    Loop l2(smd_only, robot, sim2);
    EXPECT_LT(l2.recorder().column("jfd.seg1"), 0);  // the JFD only when asked for
  }
  const RunResult r = loop.finish();
  const bool has_smd_event =
      std::any_of(r.events.begin(), r.events.end(),
                  [](const std::string& e) { return e.find("smd-detected seg2") != std::string::npos; });
  EXPECT_TRUE(has_smd_event);
  // No plant contact at all: every detection is a false alarm.
  EXPECT_GE(r.metrics.at("smd.false_alarms"), 3.0);
  ReportData data;
  loop.fill_report(data, r);
  const bool has_plot = std::any_of(data.plots.begin(), data.plots.end(),
                                    [](const ReportPlot& p) { return p.id == "smd-seg2"; });
  EXPECT_TRUE(has_plot);
}

// ---- Placement of the built-in collision scenarios (constant-curvature model) ----

double body_gap(const model::Robot& robot, kinematics::Workspace& ws, const VecX& psi, int segment,
                double sigma, const ObstacleSpec& sphere) {
  const int stage = robot.segment_stages()[static_cast<size_t>(segment)];
  kinematics::forward_kinematics(robot, ws, psi);
  const model::Stage& st = robot.stage(stage);
  const Pose X_BS = kinematics::segment_frame_at(st.segment.length, psi[st.psi_offset],
                                                 psi[st.psi_offset + 1], sigma);
  const Vec3 p_W = robot.X_WB().transform((kinematics::stage_base_frame(robot, ws, stage) * X_BS).p);
  return (p_W - sphere.center).norm() - sphere.radius - (st.segment.pitch_radius + st.segment.secondary.od);
}

VecX desired_psi(const TrajectorySpec& t, double time) {
  if (t.type == "waypoints") {
    const double u = (time - t.start) / t.duration;
    const int nw = static_cast<int>(t.waypoints.size());
    const int i = std::clamp(static_cast<int>(std::floor(u)), 0, nw - 1);
    const VecX& a = i == 0 ? t.from : t.waypoints[static_cast<size_t>(i - 1)];
    const double tau = std::clamp(u - i, 0.0, 1.0);
    return a + (t.waypoints[static_cast<size_t>(i)] - a) * math::quintic_blend(tau);
  }
  const double tau = std::clamp((time - t.start) / t.duration, 0.0, 1.0);
  return t.from + (t.to - t.from) * math::quintic_blend(tau);
}

struct Touch {
  int obstacle;
  int segment;     ///< the segment meant to touch it
  double time;     ///< first touch of that segment by the model [s] +- 0.1 s
  int disk;        ///< the disk it touches first, +- 1
};

void expect_placement(const std::string& name, const std::vector<Touch>& touches) {
  SCOPED_TRACE(name);
  const Scenario s = resolve_scenario(name);
  const model::Robot robot = model::resolve_robot(s.robot);
  kinematics::Workspace ws(robot);
  for (const Touch& t : touches) {
    const ObstacleSpec& sphere = s.obstacles.at(static_cast<size_t>(t.obstacle));
    // First touch of every segment along the desired motion (5 ms steps, 50 body samples).
    for (int k = 0; k < robot.num_segments(); ++k) {
      const model::Stage& st = robot.stage(robot.segment_stages()[static_cast<size_t>(k)]);
      double first = -1.0, first_sigma = 0.0;
      for (double time = 0.0; time <= s.duration && first < 0.0; time += 0.005) {
        for (int i = 0; i <= 49 && first < 0.0; ++i) {
          const double sigma = st.segment.length * i / 49.0;
          if (body_gap(robot, ws, desired_psi(s.trajectory, time), k, sigma, sphere) < 0.0) {
            first = time;
            first_sigma = sigma;
          }
        }
      }
      if (k == t.segment) {
        ASSERT_GE(first, 0.0) << "segment " << k + 1 << " never meets obstacle " << t.obstacle;
        EXPECT_NEAR(first, t.time, 0.1);
        const double disk = first_sigma / st.segment.length * (st.segment.disks - 1);
        EXPECT_NEAR(disk, t.disk, 1.0);
      } else if (first >= 0.0) {
        // Another segment may only meet it well after the intended one (it never does here).
        ADD_FAILURE() << "segment " << k + 1 << " meets obstacle " << t.obstacle << " at " << first;
      }
    }
  }
}

TEST(CollisionScenarios, SpheresMeetTheIntendedSegmentAndDisk) {
  expect_placement("collision-seg1", {{0, 0, 2.0, 5}});
  expect_placement("collision-seg2", {{0, 1, 2.5, 3}});
  expect_placement("collision-seg3", {{0, 2, 2.45, 4}});
  expect_placement("collision-dual", {{0, 0, 1.8, 5}, {1, 1, 2.5, 4}});
  expect_placement("collision-total", {{0, 0, 1.8, 5}, {1, 1, 2.5, 4}, {2, 2, 2.7, 4}});
  expect_placement("collision-repeat", {{0, 1, 1.0, 4}});
}

}  // namespace
}  // namespace tendril::app
