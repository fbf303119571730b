// Scenario files: built-in scenarios, overrides, unit conversion, the resolved text, and one
// assertion per bad file of tests/app/bad_scenarios/.

#include "tendril/app/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/math/trajectory.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {
namespace {

namespace fs = std::filesystem;

const std::string kSourceDir = TENDRIL_SOURCE_DIR;
const std::string kBadDir = kSourceDir + "/tests/app/bad_scenarios";
constexpr double kPi = 3.14159265358979323846;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) { return e.what(); }
  return "(no error)";
}

/// A fresh folder under the temporary directory for files a test writes.
fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("tendril_scenario_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// ---- built-in scenarios ----

TEST(BuiltinScenarios, ListsTheFourRequiredOnesSortedWithDescriptions) {
  const auto list = builtin_scenarios();
  std::vector<std::string> names;
  for (const auto& [name, description] : list) {
    names.push_back(name);
    EXPECT_FALSE(description.empty()) << name << " has no description";
  }
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  for (const char* required :
       {"default", "csc-quintic", "csc-phase-lag-seg1-theta", "free-motion"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  EXPECT_STREQ(default_scenario_name(), "default");
}

// A built-in scenario's recorded master motion (data/teleop-track.csv) is the embedded copy of
// scenarios/data/teleop-track.csv, and the resolved scenario.yaml still names it.
TEST(BuiltinScenarios, RecordedMasterMotionIsEmbeddedAndSurvivesTheResolvedFile) {
  const Scenario s = resolve_scenario("teleop-track");
  EXPECT_EQ(s.master.type, "csv");
  EXPECT_EQ(s.master.file, "builtin:data/teleop-track.csv");
  const std::vector<MasterSample> embedded = load_master_csv(s.master.file);
  const std::vector<MasterSample> on_disk = load_master_csv(kSourceDir + "/scenarios/data/teleop-track.csv");
  ASSERT_EQ(embedded.size(), on_disk.size());
  ASSERT_GT(embedded.size(), 1000u);
  for (size_t i = 0; i < embedded.size(); i += 97) {
    EXPECT_EQ(embedded[i].t, on_disk[i].t);
    EXPECT_EQ(embedded[i].X.p, on_disk[i].X.p);
    EXPECT_EQ(embedded[i].clutch, on_disk[i].clutch);
  }
  EXPECT_TRUE(std::any_of(embedded.begin(), embedded.end(), [](const MasterSample& m) { return m.clutch; }));
  const fs::path dir = fs::temp_directory_path() / "tendril_builtin_master";
  const Scenario again = load_scenario_yaml(s.text, (dir / "scenario.yaml").string(), dir.string());
  EXPECT_EQ(again.master.file, s.master.file);
  EXPECT_THROW(load_master_csv("builtin:data/no-such-motion.csv"), InputError);
}

TEST(BuiltinScenarios, EveryOneLoadsWithItsOwnNameAndDescription) {
  for (const auto& [name, description] : builtin_scenarios()) {
    SCOPED_TRACE(name);
    const Scenario s = resolve_scenario(name);
    EXPECT_EQ(s.name, name);
    EXPECT_EQ(s.description, description);
    EXPECT_EQ(s.source, "builtin:" + name);
    const model::Robot robot = model::builtin_robot(s.robot);  // a preset
    EXPECT_GT(s.duration, 0.0);
    EXPECT_EQ(s.trajectory.from.size(), robot.num_psi());
  }
}

TEST(BuiltinScenarios, DefaultIsTheChapterFourTrajectoryUnderJointControl) {
  const Scenario s = resolve_scenario(default_scenario_name());
  const double d = kPi / 180.0;
  VecX from(6), to(6);
  from << 72 * d, 0, 72 * d, 0, 72 * d, 45 * d;
  to << 45 * d, 45 * d, 45 * d, -45 * d, 45 * d, 45 * d;
  EXPECT_EQ(s.trajectory.type, "quintic");
  EXPECT_TRUE(s.trajectory.from.isApprox(from, 1e-15));
  EXPECT_TRUE(s.trajectory.to.isApprox(to, 1e-15));
  EXPECT_EQ(s.trajectory.duration, 5.0);
  EXPECT_EQ(s.duration, 6.0);
  EXPECT_EQ(s.controller.type, "joint");
  ASSERT_EQ(s.obstacles.size(), 1u);
  EXPECT_EQ(s.obstacles[0].type, "sphere");
  EXPECT_EQ(s.obstacles[0].stiffness, 0.0);  // rigid
}

/// Gap [m] between the sphere and the body cross-section of a segment at arc length sigma, the
/// body radius being the plant's default (pitch radius + secondary o.d.).
double body_gap(const model::Robot& robot, kinematics::Workspace& ws, const VecX& psi, int segment,
                double sigma, const ObstacleSpec& sphere) {
  const int stage = robot.segment_stages()[static_cast<size_t>(segment)];
  kinematics::forward_kinematics(robot, ws, psi);
  const model::Stage& st = robot.stage(stage);
  const Pose X_BS = kinematics::segment_frame_at(st.segment.length, psi[st.psi_offset],
                                                 psi[st.psi_offset + 1], sigma);
  const Vec3 p_W =
      robot.X_WB().transform((kinematics::stage_base_frame(robot, ws, stage) * X_BS).p);
  const double body_radius = st.segment.pitch_radius + st.segment.secondary.od;
  return (p_W - sphere.center).norm() - sphere.radius - body_radius;
}

VecX desired_psi(const TrajectorySpec& t, double time) {
  const double tau = std::clamp((time - t.start) / t.duration, 0.0, 1.0);
  return t.from + (t.to - t.from) * math::quintic_blend(tau);
}

TEST(BuiltinScenarios, DefaultSphereMeetsSegmentTwoMiddleDiskAtHalfTimeAndClearsTheStart) {
  const Scenario s = resolve_scenario("default");
  const model::Robot robot = model::resolve_robot(s.robot);
  kinematics::Workspace ws(robot);
  const ObstacleSpec& sphere = s.obstacles.at(0);
  const double L2 = robot.stage(robot.segment_stages()[1]).segment.length;
  const double sigma_d4 = 4.0 / 7.0 * L2;  // disk d4 of d0...d7

  // The desired motion brings disk d4 of segment 2 onto the sphere surface at t = 2.5 s +- 0.05 s:
  // at 2.45 s it is still clear, at 2.55 s it would be inside.
  EXPECT_NEAR(body_gap(robot, ws, desired_psi(s.trajectory, 2.5), 1, sigma_d4, sphere), 0.0,
              0.3e-3);
  EXPECT_GT(body_gap(robot, ws, desired_psi(s.trajectory, 2.45), 1, sigma_d4, sphere), 0.0);
  EXPECT_LT(body_gap(robot, ws, desired_psi(s.trajectory, 2.55), 1, sigma_d4, sphere), 0.0);

  // Nothing of the robot touches the sphere at t = 0 (and until 2.4 s); segments 1 and 3 never do,
  // so it is segment 2 that strikes it.
  std::map<int, double> min_gap;
  for (double t = 0.0; t <= s.duration; t += 0.05) {
    for (int k = 0; k < 3; ++k) {
      const double L = robot.stage(robot.segment_stages()[static_cast<size_t>(k)]).segment.length;
      for (int i = 0; i <= 49; ++i) {
        const double g = body_gap(robot, ws, desired_psi(s.trajectory, t), k, L * i / 49.0, sphere);
        if (t < 2.4) { EXPECT_GT(g, 0.0) << "t = " << t << ", segment " << k + 1; }
        min_gap[k] = min_gap.count(k) ? std::min(min_gap[k], g) : g;
      }
    }
  }
  EXPECT_GT(min_gap[0], 1e-3);
  EXPECT_LT(min_gap[1], -2e-3);  // unobstructed, segment 2 would pass millimetres into the sphere
  EXPECT_GT(min_gap[2], 1e-3);
  for (int i = 0; i <= 49; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double L = robot.stage(robot.segment_stages()[static_cast<size_t>(k)]).segment.length;
      EXPECT_GT(body_gap(robot, ws, s.trajectory.from, k, L * i / 49.0, sphere), 5e-3);
    }
  }
}

TEST(BuiltinScenarios, FreeMotionIsTheDefaultWithoutTheObstacle) {
  const Scenario d = resolve_scenario("default");
  const Scenario f = resolve_scenario("free-motion");
  EXPECT_TRUE(f.obstacles.empty());
  EXPECT_EQ(f.trajectory.type, d.trajectory.type);
  EXPECT_EQ(f.trajectory.from, d.trajectory.from);
  EXPECT_EQ(f.trajectory.to, d.trajectory.to);
  EXPECT_EQ(f.trajectory.duration, d.trajectory.duration);
  EXPECT_EQ(f.controller.type, d.controller.type);
  EXPECT_EQ(f.duration, d.duration);
}

TEST(BuiltinScenarios, ChapterThreeScenariosUseTheConfigurationSpaceController) {
  const double d = kPi / 180.0;
  const Scenario q = resolve_scenario("csc-quintic");
  EXPECT_EQ(q.controller.type, "csc");
  VecX from(6), to(6);
  from << 45 * d, 0, 45 * d, 45 * d, 45 * d, -45 * d;
  to << 60 * d, 15 * d, 60 * d, 30 * d, 30 * d, -30 * d;
  EXPECT_EQ(q.trajectory.from, from);  // multiples of 45 deg are exact; 60, 15, 30 as computed here
  EXPECT_EQ(q.trajectory.to, to);
  EXPECT_EQ(q.trajectory.duration, 5.0);

  const Scenario p = resolve_scenario("csc-phase-lag-seg1-theta");
  EXPECT_EQ(p.controller.type, "csc");
  EXPECT_EQ(p.trajectory.type, "sinusoid");
  EXPECT_EQ(p.trajectory.coordinate, "seg1.theta");
  EXPECT_EQ(p.trajectory.amplitude, 10 * d);
  EXPECT_EQ(p.trajectory.frequency, 0.5);
  EXPECT_EQ(p.trajectory.from[0], 60 * d);
}

// ---- extends: a scenario built on another ----

TEST(Extends, AFileBuildsOnABuiltInScenarioWithItsOwnNameAndTheBasesFields) {
  const fs::path dir = scratch_dir("extends_builtin");
  write_file(dir / "mine.yaml",
             "extends: collision-free\nunits: mm\nangles: deg\nseed: 7\n"
             "sensing: {collision: {detectors: jfd}}\n"
             "checks:\n  - {metric: jfd.false_alarms, op: \"==\", limit: 0}\n");
  const Scenario s = load_scenario_file((dir / "mine.yaml").string());
  const Scenario base = resolve_scenario("collision-free");
  EXPECT_EQ(s.name, "mine");
  EXPECT_TRUE(s.description.empty()) << "the description names the base's file, not this one";
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.duration, base.duration);
  EXPECT_EQ(s.trajectory.to, base.trajectory.to);
  EXPECT_EQ(s.sensing.collision.detectors, "jfd");
  // The rest of the section is the base's (mappings merge key by key).
  EXPECT_EQ(s.sensing.collision.contact_models, base.sensing.collision.contact_models);
  EXPECT_TRUE(s.sensing.collision.jfd_onset_extrapolate);
  ASSERT_EQ(s.checks.size(), 1u) << "a list replaces the base's";
  EXPECT_EQ(s.checks[0].metric, "jfd.false_alarms");
  // Overrides apply to the merged scenario, and the resolved text needs no base.
  const Scenario o = load_scenario_file((dir / "mine.yaml").string(), {"sensing.collision.jfd_onset_fraction=0.25"});
  EXPECT_EQ(o.sensing.collision.jfd_onset_fraction, 0.25);
  EXPECT_EQ(o.text.find("extends"), std::string::npos);
  const Scenario again = load_scenario_yaml(s.text, "again.yaml", "");
  EXPECT_EQ(again.text, s.text);
  fs::remove_all(dir);
}

TEST(Extends, TheCollisionScenariosShareTheirBasesDetector) {
  const Scenario base = resolve_scenario("collision-free");
  for (const char* name : {"collision-seg1", "collision-seg2", "collision-seg3", "collision-dual", "collision-total",
                           "collision-repeat", "jfd-collision"}) {
    const Scenario s = resolve_scenario(name);
    EXPECT_EQ(s.robot, base.robot) << name;
    EXPECT_EQ(s.sensing.collision.contact_models, base.sensing.collision.contact_models) << name;
    EXPECT_EQ(s.sensing.collision.jfd_onset_fraction, base.sensing.collision.jfd_onset_fraction) << name;
    EXPECT_FALSE(s.obstacles.empty()) << name;
  }
  // collision-repeat's waypoints replace the base's quintic: a new type keeps none of its keys.
  const Scenario r = resolve_scenario("collision-repeat");
  EXPECT_EQ(r.trajectory.type, "waypoints");
  EXPECT_EQ(resolve_scenario("jfd-collision").sensing.collision.detectors, "jfd");
}

TEST(Extends, ChainsFilesRelativeToEachOther) {
  const fs::path dir = scratch_dir("extends_chain");
  fs::create_directories(dir / "bases");
  write_file(dir / "bases" / "a.yaml", "robot: bajo3seg\nduration: 3\nseed: 2\n");
  write_file(dir / "bases" / "b.yaml", "extends: a.yaml\nseed: 3\n");
  write_file(dir / "c.yaml", "extends: bases/b.yaml\nduration: 4\n");
  const Scenario s = load_scenario_file((dir / "c.yaml").string());
  EXPECT_EQ(s.duration, 4.0);
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.robot, "bajo3seg");
  fs::remove_all(dir);
}

TEST(Extends, ABasesFilesAreFoundFromItsOwnFolderAndItsFieldsErrorsNameIt) {
  const fs::path dir = scratch_dir("extends_origin");
  fs::create_directories(dir / "bases");
  write_file(dir / "bases" / "still.csv", "t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n2,0,0,0,0,0,0,1\n");
  write_file(dir / "bases" / "still.yaml", "extends: teleop-track\nangles: deg\nmaster:\n  file: still.csv\n");
  write_file(dir / "mine.yaml", "extends: bases/still.yaml\nangles: deg\nduration: 1\n");
  const auto absolute = [](const fs::path& p) { return fs::absolute(p).lexically_normal().string(); };
  // The base's master file is beside the base, not beside this file.
  EXPECT_EQ(load_scenario_file((dir / "mine.yaml").string()).master.file, absolute(dir / "bases" / "still.csv"));
  // A built-in base's data file is its embedded copy, whatever folder the file that extends it is in.
  write_file(dir / "track.yaml", "extends: teleop-track\nangles: deg\nduration: 1\n");
  EXPECT_EQ(load_scenario_file((dir / "track.yaml").string()).master.file, "builtin:data/teleop-track.csv");
  // What this file writes is relative to this file, and a --set value to the scenario's folder.
  write_file(dir / "own.yaml", "extends: bases/still.yaml\nangles: deg\nmaster: {file: bases/still.csv}\n");
  EXPECT_EQ(load_scenario_file((dir / "own.yaml").string()).master.file, absolute(dir / "bases" / "still.csv"));
  EXPECT_EQ(load_scenario_file((dir / "mine.yaml").string(), {"master.file=bases/still.csv"}).master.file,
            absolute(dir / "bases" / "still.csv"));
  // A field of the base made wrong by this file (another robot: the base's configuration has 6
  // values) is reported at the base's file and line, where it is written.
  write_file(dir / "robot.yaml", "extends: collision-free\nunits: mm\nangles: deg\nrobot: probe1seg\n");
  std::string e = error_of([&] { load_scenario_file((dir / "robot.yaml").string()); });
  int from_line = 0;  // the line of trajectory.from in the base
  std::ifstream base_file(kSourceDir + "/scenarios/collision-free.yaml");
  int n = 0;
  for (std::string line; from_line == 0 && std::getline(base_file, line);) {
    ++n;
    if (line.rfind("  from:", 0) == 0) from_line = n;
  }
  ASSERT_GT(from_line, 0);
  EXPECT_NE(e.find("builtin:collision-free:" + std::to_string(from_line) + ": trajectory.from: must be a list of 3 values"),
            std::string::npos)
      << e;
  // Through a chain, each field names the file that wrote it last.
  write_file(dir / "bases" / "probe.yaml", "extends: free-motion\nangles: deg\nrobot: probe1seg\n"
                                           "trajectory: {from: [0, 60, 0], to: [0, 50, 10]}\n");
  write_file(dir / "back.yaml", "extends: bases/probe.yaml\nangles: deg\nrobot: bajo3seg\n");
  e = error_of([&] { load_scenario_file((dir / "back.yaml").string()); });
  EXPECT_NE(e.find((dir / "bases" / "probe.yaml").string() + ":4: trajectory.from: must be a list of 6 values"),
            std::string::npos)
      << e;
  // A base that is wrong alone says which file it is the base of.
  write_file(dir / "over.yaml", "extends: robot.yaml\nunits: mm\nangles: deg\n");
  e = error_of([&] { load_scenario_file((dir / "over.yaml").string()); });
  EXPECT_NE(e.find("(checking 'robot.yaml', the base of " + (dir / "over.yaml").string() + ":1)"), std::string::npos) << e;
  write_file(dir / "fixed.yaml", "extends: collision-free\nunits: mm\nangles: deg\nrobot: probe1seg\n"
                                 "trajectory: {from: [0, 0, 0], to: [0, 0, 0], duration: x}\n");
  e = error_of([&] { load_scenario_file((dir / "fixed.yaml").string()); });
  EXPECT_NE(e.find("fixed.yaml:5: trajectory.duration: must be a number"), std::string::npos) << e;
  fs::remove_all(dir);
}

TEST(Extends, BadBasesAreErrorsNamingTheFileAndTheRule) {
  const fs::path dir = scratch_dir("extends_bad");
  auto load = [&](const std::string& file) { return error_of([&] { load_scenario_file((dir / file).string()); }); };
  write_file(dir / "missing.yaml", "duration: 2\nextends: no-such-base\n");
  std::string e = load("missing.yaml");
  EXPECT_NE(e.find("missing.yaml:2: extends: 'no-such-base' is neither a built-in scenario"), std::string::npos) << e;
  write_file(dir / "loop_a.yaml", "extends: loop_b.yaml\n");
  write_file(dir / "loop_b.yaml", "extends: loop_a.yaml\n");
  e = load("loop_a.yaml");
  EXPECT_NE(e.find("leads back to itself"), std::string::npos) << e;
  write_file(dir / "units.yaml", "extends: collision-free\nduration: 2\n");
  e = load("units.yaml");
  EXPECT_NE(e.find("units.yaml:1: extends: 'collision-free' reads its numbers in units: mm, this file in m (the default)"),
            std::string::npos)
      << e;
  write_file(dir / "broken_base.yaml", "duration: -1\n");
  write_file(dir / "child.yaml", "extends: broken_base.yaml\n");
  e = load("child.yaml");
  EXPECT_NE(e.find("broken_base.yaml:1: duration"), std::string::npos) << "the base's own file and line: " << e;
  write_file(dir / "list.yaml", "extends: [a, b]\n");
  e = load("list.yaml");
  EXPECT_NE(e.find("list.yaml:1: extends: must name a built-in scenario or a scenario file"), std::string::npos) << e;
  // A built-in scenario given as text has no folder: only built-in bases.
  e = error_of([] { load_scenario_yaml("extends: some_file.yaml\n", "text", ""); });
  EXPECT_NE(e.find("'some_file.yaml' is neither a built-in scenario"), std::string::npos) << e;
  fs::remove_all(dir);
}

TEST(ResolveScenario, UnknownNameListsTheBuiltInOnes) {
  const std::string msg = error_of([] { resolve_scenario("no-such-scenario"); });
  EXPECT_NE(msg.find("scenario 'no-such-scenario' is neither a built-in scenario ("),
            std::string::npos)
      << msg;
  EXPECT_NE(msg.find("default"), std::string::npos) << msg;
}

// ---- overrides ----

TEST(Overrides, SetTopLevelNestedAndVectorFields) {
  const Scenario s = resolve_scenario(
      "default",
      {"duration=2", "seed=7", "controller.type=csc", "controller.csc.kp=8", "plant.servo.kp=150",
       "plant.tracker.latency=0.004", "rates.force=250",
       "trajectory.to=[1.0, 0.5, 1.0, -0.5, 1.0, 0.5]", "environment.obstacles[0].radius=5"});
  EXPECT_EQ(s.duration, 2.0);
  EXPECT_EQ(s.seed, 7u);
  EXPECT_EQ(s.controller.type, "csc");
  EXPECT_EQ(s.controller.csc_kp, 8.0);
  EXPECT_EQ(s.plant.servo_kp, 150.0);  // plant and plant.servo did not exist: created
  EXPECT_EQ(s.plant.tracker.latency, 0.004);
  EXPECT_EQ(s.rates.force, 250.0);
  // The default scenario is in deg and mm: overridden values are in the file's units too.
  const double d = kPi / 180.0;
  VecX to(6);
  to << 1.0 * d, 0.5 * d, 1.0 * d, -0.5 * d, 1.0 * d, 0.5 * d;
  EXPECT_EQ(s.trajectory.to, to);
  EXPECT_EQ(s.obstacles.at(0).radius, 0.005);
  // Untouched fields keep their values.
  const Scenario base = resolve_scenario("default");
  EXPECT_EQ(s.trajectory.from, base.trajectory.from);
  EXPECT_EQ(s.obstacles.at(0).center, base.obstacles.at(0).center);
}

TEST(Overrides, LaterOverrideWins) {
  const Scenario s = resolve_scenario("free-motion", {"duration=2", "duration=3"});
  EXPECT_EQ(s.duration, 3.0);
}

TEST(Overrides, ChangingTheTrajectoryTypeRevalidatesIt) {
  const Scenario s =
      resolve_scenario("free-motion", {"trajectory.type=sinusoid",
                                       "trajectory.to=", "trajectory.coordinate=seg2.delta",
                                       "trajectory.amplitude=20", "trajectory.frequency=0.25"});
  EXPECT_EQ(s.trajectory.type, "sinusoid");
  EXPECT_EQ(s.trajectory.coordinate, "seg2.delta");
  EXPECT_EQ(s.trajectory.amplitude, 20.0 / 180.0 * kPi);
}

TEST(Overrides, PathOutsideTheSchemaIsAnErrorNamingIt) {
  EXPECT_EQ(error_of([] { resolve_scenario("default", {"controller.gain=3"}); }),
            "builtin:default: --set controller.gain=3: controller.gain: not a field of the "
            "scenario (allowed here: "
            "compensation, csc, fixture, hybrid, reaction, teleop, type)");
  EXPECT_EQ(error_of([] { resolve_scenario("default", {"durations=3"}); }),
            "builtin:default: --set durations=3: durations: not a field of the scenario (allowed "
            "here: angles, "
            "checks, controller, description, duration, environment, extends, master, metrics, name, plant, "
            "rates, robot, "
            "seed, sensing, trajectory, units)");
  EXPECT_EQ(error_of([] { resolve_scenario("default", {"duration.value=3"}); }),
            "builtin:default: --set duration.value=3: duration.value: 'duration' is a value, not a "
            "group of fields");
  EXPECT_EQ(error_of([] { resolve_scenario("default", {"environment.obstacles[3].radius=3"}); }),
            "builtin:default: --set environment.obstacles[3].radius=3: environment.obstacles[3]: "
            "no such item "
            "(environment.obstacles has 1 items)");
  EXPECT_EQ(error_of([] { resolve_scenario("default", {"duration"}); }),
            "builtin:default: --set duration: expected key.path=value");
}

TEST(Overrides, InvalidValueIsReportedAtTheOverride) {
  EXPECT_EQ(error_of([] { resolve_scenario("default", {"duration=-2"}); }),
            "builtin:default: --set duration=-2: duration: must be positive (got -2)");
  EXPECT_EQ(error_of([] { resolve_scenario("default", {"rates.master=300"}); }),
            "builtin:default: --set rates.master=300: rates.master: must divide the joint rate "
            "1000 Hz (got 300 Hz: "
            "1000 / 300 = 3.33333 is not a whole number)");
  EXPECT_EQ(error_of([] { resolve_scenario("default", {"trajectory.from=[1,2]"}); }),
            "builtin:default: --set trajectory.from=[1,2]: trajectory.from: must be a list of 6 "
            "values, one per "
            "coordinate of bajo3seg [seg1.theta, seg1.delta, seg2.theta, seg2.delta, seg3.theta, "
            "seg3.delta], or a "
            "mapping {coordinate: value} (got 2 values)");
  // The detector's ranges are the scenario's too, so the error names the --set and the field.
  EXPECT_EQ(error_of([] { resolve_scenario("collision-seg2", {"sensing.collision.jfd.alpha=0.5"}); }),
            "builtin:collision-seg2: --set sensing.collision.jfd.alpha=0.5: sensing.collision.jfd.alpha: must be "
            "at least 1 (a margin on the bound; got 0.5)");
  EXPECT_EQ(error_of([] { resolve_scenario("collision-seg2", {"sensing.collision.jfd.residual_fraction=1"}); }),
            "builtin:collision-seg2: --set sensing.collision.jfd.residual_fraction=1: "
            "sensing.collision.jfd.residual_fraction: must be below 1 (a fraction of the robot-side force; got 1)");
}

// ---- units ----

TEST(Units, DegreesAndMillimetresConvertExactly) {
  const std::string text = R"(
name: units
units: mm
angles: deg
environment:
  obstacles:
    - {type: sphere, center: [1.5, -28, 64.8], radius: 8}
    - {type: curved_tube, radius: 4, bend_radius: 50, bend_angle: 90, rpy: [0, -45, 180]}
plant:
  backlash: 0.02
  tracker: {bias_position_rms: 1.4, bias_angle_rms: 0.5}
controller:
  teleop: {v_max: 15, omega_max: 30}
trajectory:
  type: sinusoid
  from: [90, 45, 0, -45, 90, 180]
  coordinate: seg2.theta
  amplitude: 10
  frequency: 0.5
)";
  const Scenario s = load_scenario_yaml(text, "units.yaml", ".");
  // Division by 1000 is correctly rounded: the result is the double nearest the metre value.
  EXPECT_EQ(s.obstacles[0].center, Vec3(0.0015, -0.028, 0.0648));
  EXPECT_EQ(s.obstacles[0].radius, 0.008);
  EXPECT_EQ(s.obstacles[1].bend_radius, 0.05);
  EXPECT_EQ(s.plant.backlash.value(), 0.00002);
  EXPECT_EQ(s.plant.tracker.bias_position_rms, 0.0014);
  EXPECT_EQ(s.controller.v_max, 0.015);
  // Multiples of 45 deg are exact multiples of pi / 4; 90 deg is exactly theta_0 (straight).
  EXPECT_EQ(s.trajectory.from[0], model::kTheta0);
  EXPECT_EQ(s.trajectory.from[1], kPi / 4);
  EXPECT_EQ(s.trajectory.from[2], 0.0);
  EXPECT_EQ(s.trajectory.from[3], -kPi / 4);
  EXPECT_EQ(s.trajectory.from[5], kPi);
  EXPECT_EQ(s.obstacles[1].bend_angle, kPi / 2);
  EXPECT_EQ(s.obstacles[1].rpy, Vec3(0.0, -kPi / 4, kPi));
  EXPECT_EQ(s.plant.tracker.bias_angle_rms, 0.5 / 180.0 * kPi);
  EXPECT_EQ(s.controller.omega_max, 30.0 / 180.0 * kPi);
  EXPECT_EQ(s.trajectory.amplitude, 10.0 / 180.0 * kPi);  // amplitude of an angle coordinate: deg
}

TEST(Units, LengthCoordinatesOfPsiUseTheLengthUnit) {
  // irep: Psi = [parallel.x, parallel.z, seg1.theta, seg1.delta, seg2.theta, seg2.delta,
  // wrist.gamma]; every name not ending in .theta, .delta or .gamma is a length.
  const model::Robot robot = model::builtin_robot("irep");
  std::string list;
  std::vector<bool> angle;
  for (const std::string& n : robot.psi_names()) {
    const bool is_angle =
        n.size() > 6 && (n.ends_with(".theta") || n.ends_with(".delta") || n.ends_with(".gamma"));
    angle.push_back(is_angle);
    list += (list.empty() ? "" : ", ") + std::string(is_angle ? "90" : "2");
  }
  ASSERT_NE(std::find(angle.begin(), angle.end(), false), angle.end())
      << "irep has no length coordinate";
  const Scenario s = load_scenario_yaml(
      "robot: irep\nunits: mm\nangles: deg\ntrajectory: {type: hold, from: [" + list + "]}\n",
      "irep.yaml", ".");
  for (size_t i = 0; i < angle.size(); ++i) {
    EXPECT_EQ(s.trajectory.from[static_cast<Eigen::Index>(i)], angle[i] ? kPi / 2 : 0.002)
        << robot.psi_names()[i];
  }
}

TEST(Units, ConfigurationAsAMappingKeepsHomeForTheOthers) {
  const Scenario s = load_scenario_yaml(
      "angles: deg\ntrajectory: {type: hold, from: {seg2.delta: 45, seg1.theta: 60}}\n", "map.yaml",
      ".");
  const model::Robot robot = model::builtin_robot("bajo3seg");
  VecX expected = robot.psi_home();
  expected[robot.psi_index("seg1.theta")] = 60.0 / 180.0 * kPi;
  expected[robot.psi_index("seg2.delta")] = kPi / 4;
  EXPECT_EQ(s.trajectory.from, expected);
}

// ---- resolved text ----

void expect_same(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  EXPECT_EQ(a.robot, b.robot);
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.seed, b.seed);
  for (const auto& [x, y] :
       std::vector<std::pair<double, double>>{{a.rates.joint, b.rates.joint},
                                              {a.rates.config, b.rates.config},
                                              {a.rates.tracker, b.rates.tracker},
                                              {a.rates.force, b.rates.force},
                                              {a.rates.master, b.rates.master},
                                              {a.rates.record, b.rates.record},
                                              {a.rates.replay, b.rates.replay}}) {
    EXPECT_EQ(x, y);
  }
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (size_t i = 0; i < a.obstacles.size(); ++i) {
    const ObstacleSpec& o = a.obstacles[i];
    const ObstacleSpec& p = b.obstacles[i];
    EXPECT_EQ(o.type, p.type);
    EXPECT_EQ(o.name, p.name);
    EXPECT_EQ(o.center, p.center);
    EXPECT_EQ(o.axis, p.axis);
    EXPECT_EQ(o.radius, p.radius);
    EXPECT_EQ(o.length, p.length);
    EXPECT_EQ(o.bend_radius, p.bend_radius);
    EXPECT_EQ(o.bend_angle, p.bend_angle);
    EXPECT_EQ(o.rpy, p.rpy);
    EXPECT_EQ(o.stiffness, p.stiffness);
    EXPECT_EQ(o.mu, p.mu);
    EXPECT_EQ(o.appear, p.appear);
    EXPECT_EQ(o.disappear, p.disappear);
  }
  const PlantSpec& p = a.plant;
  const PlantSpec& q = b.plant;
  EXPECT_EQ(p.ideal, q.ideal);
  EXPECT_EQ(p.gravity, q.gravity);
  EXPECT_EQ(p.mu, q.mu);
  EXPECT_EQ(p.backlash, q.backlash);
  EXPECT_EQ(p.servo_kp, q.servo_kp);
  EXPECT_EQ(p.servo_kd, q.servo_kd);
  EXPECT_EQ(p.servo_velocity_limit, q.servo_velocity_limit);
  EXPECT_EQ(p.servo_acceleration_limit, q.servo_acceleration_limit);
  EXPECT_EQ(p.load_cell_noise, q.load_cell_noise);
  EXPECT_EQ(p.load_cell_offset, q.load_cell_offset);
  EXPECT_EQ(p.tracker.enabled, q.tracker.enabled);
  EXPECT_EQ(p.tracker.bias_position_rms, q.tracker.bias_position_rms);
  EXPECT_EQ(p.tracker.bias_angle_rms, q.tracker.bias_angle_rms);
  EXPECT_EQ(p.tracker.jitter_position_rms, q.tracker.jitter_position_rms);
  EXPECT_EQ(p.tracker.jitter_angle_rms, q.tracker.jitter_angle_rms);
  EXPECT_EQ(p.tracker.latency, q.tracker.latency);
  EXPECT_EQ(p.tracker.dropout_rate, q.tracker.dropout_rate);
  EXPECT_EQ(p.tracker.five_dof, q.tracker.five_dof);
  EXPECT_EQ(p.tip_force_sensor, q.tip_force_sensor);
  EXPECT_EQ(p.tip_wrench, q.tip_wrench);
  EXPECT_EQ(p.tip_wrench_start, q.tip_wrench_start);
  EXPECT_EQ(p.tip_wrench_stop, q.tip_wrench_stop);
  const ControllerSpec& c = a.controller;
  const ControllerSpec& d = b.controller;
  EXPECT_EQ(c.type, d.type);
  EXPECT_EQ(c.csc_kp, d.csc_kp);
  EXPECT_EQ(c.csc_kd, d.csc_kd);
  EXPECT_EQ(c.compensation, d.compensation);
  EXPECT_EQ(c.v_max, d.v_max);
  EXPECT_EQ(c.v_min, d.v_min);
  EXPECT_EQ(c.eps_p, d.eps_p);
  EXPECT_EQ(c.lambda_p, d.lambda_p);
  EXPECT_EQ(c.omega_max, d.omega_max);
  EXPECT_EQ(c.omega_min, d.omega_min);
  EXPECT_EQ(c.eps_o, d.eps_o);
  EXPECT_EQ(c.lambda_o, d.lambda_o);
  EXPECT_EQ(c.task, d.task);
  EXPECT_EQ(c.joint_limit_weights, d.joint_limit_weights);
  EXPECT_EQ(c.fixture, d.fixture);
  EXPECT_EQ(c.fixture_kd, d.fixture_kd);
  EXPECT_EQ(c.q_dot_max, d.q_dot_max);
  EXPECT_EQ(c.reaction, d.reaction);
  if (c.type == "hybrid") {
    const HybridSpec& h = c.hybrid;
    const HybridSpec& k = d.hybrid;
    EXPECT_EQ(h.contact, k.contact);
    EXPECT_EQ(h.direction, k.direction);
    if (h.contact == "line") {
      EXPECT_EQ(h.line, k.line);
    }
    ASSERT_EQ(h.force.size(), k.force.size());
    for (size_t i = 0; i < h.force.size(); ++i) {
      EXPECT_EQ(h.force[i].time, k.force[i].time);
      EXPECT_EQ(h.force[i].force, k.force[i].force);
      EXPECT_EQ(h.force[i].ramp, k.force[i].ramp);
    }
    EXPECT_EQ(h.settle_window, k.settle_window);
    EXPECT_EQ(h.motion, k.motion);
    EXPECT_EQ(h.motion_gain, k.motion_gain);
    if (h.motion == "raster") {
      EXPECT_EQ(h.raster_center, k.raster_center);
      EXPECT_EQ(h.raster_along, k.raster_along);
      EXPECT_EQ(h.raster_across, k.raster_across);
      EXPECT_EQ(h.raster_length, k.raster_length);
      EXPECT_EQ(h.raster_width, k.raster_width);
      EXPECT_EQ(h.raster_lines, k.raster_lines);
      EXPECT_EQ(h.speed, k.speed);
      EXPECT_EQ(h.transit_speed, k.transit_speed);
      EXPECT_EQ(h.settle_time, k.settle_time);
    }
    EXPECT_EQ(h.kp_force, k.kp_force);
    EXPECT_EQ(h.ki_force, k.ki_force);
    EXPECT_EQ(h.integral_limit, k.integral_limit);
    EXPECT_EQ(h.feed_forward_time_constant, k.feed_forward_time_constant);
    EXPECT_EQ(h.source, k.source);
    EXPECT_EQ(h.table, k.table);
    EXPECT_EQ(h.force_calibration, k.force_calibration);
    EXPECT_EQ(h.capstan_friction, k.capstan_friction);
    EXPECT_EQ(h.direction_band, k.direction_band);
    EXPECT_EQ(h.scan_delta_min, k.scan_delta_min);
    EXPECT_EQ(h.scan_delta_max, k.scan_delta_max);
    EXPECT_EQ(h.scan_sweep_time, k.scan_sweep_time);
    EXPECT_EQ(h.engage, k.engage);
    EXPECT_EQ(h.engage_threshold, k.engage_threshold);
    EXPECT_EQ(h.approach_speed, k.approach_speed);
    EXPECT_EQ(h.max_approach_time, k.max_approach_time);
    EXPECT_EQ(h.disengage_time, k.disengage_time);
    EXPECT_EQ(h.on_contact_loss, k.on_contact_loss);
    EXPECT_EQ(h.loss_threshold, k.loss_threshold);
    EXPECT_EQ(h.loss_time, k.loss_time);
    EXPECT_EQ(h.retract_distance, k.retract_distance);
    EXPECT_EQ(h.retract_speed, k.retract_speed);
  }
  const TrajectorySpec& t = a.trajectory;
  const TrajectorySpec& u = b.trajectory;
  EXPECT_EQ(t.type, u.type);
  EXPECT_EQ(t.from, u.from);
  EXPECT_EQ(t.to, u.to);
  ASSERT_EQ(t.waypoints.size(), u.waypoints.size());
  for (size_t i = 0; i < t.waypoints.size(); ++i) EXPECT_EQ(t.waypoints[i], u.waypoints[i]);
  EXPECT_EQ(t.start, u.start);
  EXPECT_EQ(t.duration, u.duration);
  EXPECT_EQ(t.coordinate, u.coordinate);
  EXPECT_EQ(t.amplitude, u.amplitude);
  EXPECT_EQ(t.frequency, u.frequency);
  const MasterSpec& m = a.master;
  const MasterSpec& n = b.master;
  EXPECT_EQ(m.type, n.type);
  EXPECT_EQ(m.file, n.file);
  ASSERT_EQ(m.targets.size(), n.targets.size());
  for (size_t i = 0; i < m.targets.size(); ++i) {
    EXPECT_EQ(m.targets[i].p, n.targets[i].p);
    EXPECT_EQ(m.targets[i].R, n.targets[i].R);
  }
  EXPECT_EQ(m.hold, n.hold);
  EXPECT_EQ(m.scale, n.scale);
  EXPECT_EQ(m.R_0mb, n.R_0mb);
  EXPECT_EQ(m.R_t, n.R_t);
  EXPECT_EQ(m.rotation_frame, n.rotation_frame);
  EXPECT_EQ(m.fixed_orientation, n.fixed_orientation);
  EXPECT_EQ(a.metrics, b.metrics);
  ASSERT_EQ(a.checks.size(), b.checks.size());
  for (size_t i = 0; i < a.checks.size(); ++i) {
    EXPECT_EQ(a.checks[i].name, b.checks[i].name);
    EXPECT_EQ(a.checks[i].metric, b.checks[i].metric);
    EXPECT_EQ(a.checks[i].op, b.checks[i].op);
    EXPECT_EQ(a.checks[i].limit, b.checks[i].limit);
  }
}

const char* const kRichScenario = R"(
name: rich
description: "every section: obstacles of each kind, plant options, teleop, targets, checks"
robot: bajo3seg
duration: 3.5
seed: 18446744073709551615
units: mm
angles: deg
rates: {joint: 2000, config: 250, tracker: 125, force: 400, master: 100, record: 500, replay: 20}
environment:
  obstacles:
    - {type: sphere, name: ball, center: [34.6, -18.0, 64.8], radius: 8, stiffness: 300, mu: 0.2, appear: 1, disappear: 2.5}
    - {type: cylinder, center: [0, 20, 50], axis: [1, 0, 0], radius: 3, length: 40}
    - {type: plane, center: [0, 0, 120], axis: [0, 0, -1]}
    - {type: straight_tube, center: [0, 0, -10], axis: [0, 0, 1], radius: 7.5, length: 200}
    - {type: curved_tube, center: [0, 0, 5], radius: 6, bend_radius: 60, bend_angle: 33.3, rpy: [10, 20, 30]}
plant:
  ideal: false
  gravity: true
  mu: 0.15
  backlash: 0.033
  servo: {kp: 120.5, kd: 3.3, velocity_limit: 20, acceleration_limit: 400}
  load_cells: {noise: 0.07, offset: -0.01}
  tracker: {enabled: true, bias_position_rms: 1.1, bias_angle_rms: 0.4, jitter_position_rms: 0.2,
            jitter_angle_rms: 0.1, latency: 0.008, dropout_rate: 0.01, five_dof: true}
  tip_force_sensor: true
  tip_wrench: {wrench: [0, 0, -0.098, 0, 0.001, 0], start: 1.5, stop: 3}
controller:
  type: teleop
  csc: {kp: 3.3, kd: 0.1}
  compensation: false
  teleop: {v_max: 12, v_min: 0.4, eps_p: 0.6, lambda_p: 2.5, omega_max: 25, omega_min: 1.3, eps_o: 0.7,
           lambda_o: 2.1, task: prioritized, joint_limit_weights: true, q_dot_max: 7}
  fixture: {type: resectoscope, kd: 15}
  reaction: stop_segments
trajectory:
  type: waypoints
  from: [72, 0, 72, 0, 72, 45]
  waypoints: [[60, 10, 60, 10, 60, 10], {seg3.delta: -20}]
  start: 0.25
  duration: 1.2
master:
  type: targets
  targets:
    - {position: [10, 20, 130], rpy: [5, -10, 15]}
    - {position: [-10, 0, 125]}
  hold: 1.5
  scale: 0.5
  R_0mb: [0, 0, 90]
  R_t: [[1, 0, 0], [0, 0, -1], [0, 1, 0]]
  rotation_frame: base
  fixed_orientation: true
metrics: [tracking, contacts]
checks:
  - {metric: tip.rms_error, op: "<", limit: 0.002}
  - {name: settles, metric: q.final_error, op: ">=", limit: -1e-3}
)";

TEST(ResolvedText, ReloadsToTheSameScenarioForEveryBuiltin) {
  for (const auto& [name, description] : builtin_scenarios()) {
    SCOPED_TRACE(name);
    const Scenario s = resolve_scenario(name, {"duration=4.25"});
    const Scenario again = load_scenario_yaml(s.text, "run/scenario.yaml", "run");
    expect_same(s, again);
    EXPECT_EQ(again.text, s.text);  // the text is a fixed point
  }
}

TEST(ResolvedText, ReloadsToTheSameScenarioWithEverySection) {
  const Scenario s = load_scenario_yaml(kRichScenario, "rich.yaml", ".", {"plant.servo.kd=4.4"});
  EXPECT_EQ(s.seed, 18446744073709551615u);
  EXPECT_EQ(s.obstacles.size(), 5u);
  EXPECT_EQ(s.obstacles[1].name, "cylinder2");  // default name: type and 1-based position
  EXPECT_EQ(s.obstacles[0].mu, 0.2);           // contact friction of the ball
  EXPECT_EQ(s.trajectory.waypoints.size(), 2u);
  EXPECT_EQ(s.master.targets.size(), 2u);
  EXPECT_EQ(s.checks[0].name, "tip.rms_error < 0.002");
  EXPECT_EQ(s.plant.servo_kd, 4.4);
  EXPECT_TRUE(s.master.R_0mb.isApprox((Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished(), 1e-15));
  const Scenario again = load_scenario_yaml(s.text, "run/scenario.yaml", "run");
  expect_same(s, again);
  EXPECT_EQ(again.text, s.text);
}

TEST(ResolvedText, RelativePathsBecomeAbsoluteSoTheRunFolderCopyStillFindsThem) {
  const fs::path dir = scratch_dir("paths");
  write_file(dir / "master.csv",
             "t,x,y,z,qx,qy,qz,qw,clutch\n0,0,0,0.1,0,0,0,1,0\n0.008,0.001,0,0.1,0,0,0,1,0\n"
             "0.016,0.002,0,0.1,0,0,0.0087265,0.9999619,1\n");
  write_file(dir / "my_robot.yaml", model::builtin_robot_yaml("probe1seg"));
  write_file(
      dir / "s.yaml",
      "robot: my_robot.yaml\ncontroller: {type: teleop}\nmaster: {type: csv, file: master.csv}\n");
  const Scenario s = load_scenario_file((dir / "s.yaml").string());
  EXPECT_EQ(fs::path(s.robot), fs::absolute(dir / "my_robot.yaml").lexically_normal());
  EXPECT_EQ(fs::path(s.master.file), fs::absolute(dir / "master.csv").lexically_normal());
  EXPECT_EQ(s.name, "s");  // no name: the file's stem
  const fs::path run = scratch_dir("paths_run");
  write_file(run / "scenario.yaml", s.text);
  const Scenario again = load_scenario_file((run / "scenario.yaml").string());
  expect_same(s, again);
}

// ---- master CSV ----

TEST(MasterCsv, ReadsPosesAndClutchInSi) {
  const fs::path dir = scratch_dir("csv");
  write_file(dir / "m.csv",
             "# recorded master\nt,x,y,z,qx,qy,qz,qw,clutch\n0,0.01,0.02,0.1,0,0,0,1,0\n\n"
             "0.5,0.01,0.02,0.1,0,0,0.70710678,0.70710678,1\n");
  const std::vector<MasterSample> m = load_master_csv((dir / "m.csv").string());
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].X.p, Vec3(0.01, 0.02, 0.1));
  EXPECT_FALSE(m[0].clutch);
  EXPECT_TRUE(m[1].clutch);
  EXPECT_EQ(m[1].t, 0.5);
  // qz = qw = 1/sqrt(2): a quarter turn about z.
  EXPECT_TRUE(m[1].X.R.isApprox((Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished(), 1e-7));
}

TEST(MasterCsv, MalformedLinesNameLineAndColumn) {
  const fs::path dir = scratch_dir("csv_bad");
  const std::string p = (dir / "m.csv").string();
  write_file(p, "0,0,0,0.1,0,0,0,1\n0.1,0,0,0.1,0,0,0\n");
  EXPECT_EQ(error_of([&] { load_master_csv(p); }),
            p + ":2:8: expected 8 or 9 columns t,x,y,z,qx,qy,qz,qw[,clutch] (got 7)");
  write_file(p, "0,0,0,0.1,0,0,0,1\n0,0,0,0.1,0,0,0,1\n");
  EXPECT_EQ(error_of([&] { load_master_csv(p); }),
            p + ":2:1: t: times must increase strictly (got 0 after 0)");
  write_file(p, "0,0,0,0.1,0,0,0,2\n");
  EXPECT_EQ(error_of([&] { load_master_csv(p); }),
            p + ":1:5: qx..qw: the quaternion must have unit norm (got 2)");
  write_file(p, "0,0,0,nan,0,0,0,1\n");
  EXPECT_EQ(error_of([&] { load_master_csv(p); }),
            p + ":1:4: z: must be a finite number (got 'nan')");
  write_file(p, "0,0,0,0.1,0,0,0,1,2\n");
  EXPECT_EQ(error_of([&] { load_master_csv(p); }), p + ":1:9: clutch: must be 0 or 1 (got 2)");
}

// ---- bad scenario files ----

// Each bad file and its whole message "<file>:<line>: <field>: <rule broken>" ({dir}: the folder).
const std::map<std::string, std::string>& bad_cases() {
  static const std::map<std::string, std::string> cases = {
      {"unknown_top_key.yaml",
       "unknown_top_key.yaml:3: colour: unknown key (allowed here: angles, checks, controller, "
       "description, "
       "duration, environment, extends, master, metrics, name, plant, rates, robot, seed, sensing, "
       "trajectory, units)"},
      {"unknown_nested_key.yaml",
       "unknown_nested_key.yaml:5: plant.servo.kq: unknown key (allowed here: acceleration_limit, "
       "kd, kp, "
       "velocity_limit)"},
      {"duration_not_number.yaml",
       "duration_not_number.yaml:2: duration: must be a number (got 'fast')"},
      {"duration_quoted_number.yaml",
       "duration_quoted_number.yaml:2: duration: must be a number (got the string \"5\")"},
      {"unknown_robot.yaml",
       "unknown_robot.yaml:2: robot: unknown robot 'bajo4seg': not a built-in robot (bajo3seg, "
       "irep, probe1seg, "
       "transnasal, turbt) and no file {dir}/bajo4seg"},
      {"negative_duration.yaml", "negative_duration.yaml:2: duration: must be positive (got -1)"},
      {"zero_trajectory_duration.yaml",
       "zero_trajectory_duration.yaml:7: trajectory.duration: must be positive (got 0)"},
      {"rate_not_dividing.yaml",
       "rate_not_dividing.yaml:4: rates.force: must divide the joint rate 1000 Hz (got 300 Hz: "
       "1000 / 300 = "
       "3.33333 is not a whole number)"},
      {"rate_above_joint.yaml",
       "rate_above_joint.yaml:5: rates.record: must divide the joint rate 500 Hz (got 1000 Hz: 500 "
       "/ 1000 = 0.5 "
       "is not a whole number)"},
      {"rate_zero.yaml", "rate_zero.yaml:3: rates.config: must be positive (got 0)"},
      {"rates_not_mapping.yaml",
       "rates_not_mapping.yaml:2: rates: must be a mapping of keys to values (got a list)"},
      {"vector_length.yaml",
       "vector_length.yaml:5: trajectory.from: must be a list of 6 values, one per coordinate of "
       "bajo3seg "
       "[seg1.theta, seg1.delta, seg2.theta, seg2.delta, seg3.theta, seg3.delta], or a mapping "
       "{coordinate: "
       "value} (got 5 values)"},
      {"unknown_coordinate.yaml",
       "unknown_coordinate.yaml:5: trajectory.coordinate: unknown coordinate 'seg4.theta' of "
       "bajo3seg (known: "
       "seg1.theta, seg1.delta, seg2.theta, seg2.delta, seg3.theta, seg3.delta)"},
      {"unknown_coordinate_in_map.yaml",
       "unknown_coordinate_in_map.yaml:5: trajectory.from.seg1.gamma: unknown key (allowed here: "
       "seg1.delta, "
       "seg1.theta, seg2.delta, seg2.theta, seg3.delta, seg3.theta)"},
      {"unknown_controller.yaml",
       "unknown_controller.yaml:3: controller.type: unknown controller type 'pid' (allowed: joint, "
       "csc, teleop, hybrid)"},
      {"hybrid_unknown_key.yaml",
       "hybrid_unknown_key.yaml:9: controller.hybrid.gains.kd_force: unknown key (allowed here: "
       "feed_forward_time_constant, integral_limit, ki_force, kp_force)"},
      {"hybrid_missing_force.yaml",
       "hybrid_missing_force.yaml:6: controller.hybrid.force: required field is missing (the force "
       "set-point profile)"},
      {"hybrid_setpoints_out_of_order.yaml",
       "hybrid_setpoints_out_of_order.yaml:12: controller.hybrid.force.setpoints[1].time: must be "
       "after the previous set-point's time (got 1 s after 2 s)"},
      {"hybrid_ramp_overlap.yaml",
       "hybrid_ramp_overlap.yaml:12: controller.hybrid.force.setpoints[1].time: starts before the "
       "previous set-point's ramp ends (0 s + 1.5 s)"},
      {"hybrid_line_without_line.yaml",
       "hybrid_line_without_line.yaml:8: controller.hybrid.contact.line: required field is missing "
       "(a line contact needs its line direction)"},
      {"hybrid_zero_direction.yaml",
       "hybrid_zero_direction.yaml:8: controller.hybrid.contact.direction: must be a non-zero "
       "direction (got [0, 0, 0])"},
      {"hybrid_tip_sensor_missing.yaml",
       "hybrid_tip_sensor_missing.yaml:6: controller: hybrid.source.type tip_sensor needs "
       "plant.tip_force_sensor: true"},
      {"hybrid_with_reaction.yaml",
       "hybrid_with_reaction.yaml:7: controller.reaction: controller type hybrid does not apply a "
       "collision reaction ('hold'): use reaction: none (the collision detector still runs and reports)"},
      {"hybrid_with_sensing_reaction.yaml",
       "hybrid_with_sensing_reaction.yaml:14: sensing.collision.reaction: controller type hybrid does "
       "not apply a collision reaction ('stop_segments'): use reaction: none (the collision detector "
       "still runs and reports)"},
      {"hybrid_without_probe.yaml",
       "hybrid_without_probe.yaml:3: controller: type hybrid needs plant.probe_radius > 0 (the probe "
       "sphere that presses the surface)"},
      {"hybrid_raster_keys_for_hold.yaml",
       "hybrid_raster_keys_for_hold.yaml:10: controller.hybrid.motion.speed: applies to motion type "
       "raster only"},
      {"hybrid_table_for_tip_sensor.yaml",
       "hybrid_table_for_tip_sensor.yaml:11: controller.hybrid.source.table: applies to the "
       "intrinsic force source only"},
      {"hybrid_loss_above_engage.yaml",
       "hybrid_loss_above_engage.yaml:11: controller.hybrid.contact_loss.threshold: "
       "contact_loss.threshold (0.02942 N) must be below engage.threshold (0.0196133 N)"},
      {"hybrid_missing_section.yaml",
       "hybrid_missing_section.yaml:4: controller.hybrid: required field is missing (type hybrid "
       "needs its contact, force set-points, motion and force source)"},
      {"unknown_trajectory.yaml",
       "unknown_trajectory.yaml:3: trajectory.type: unknown trajectory type 'spline' (allowed: "
       "hold, quintic, "
       "sinusoid, waypoints)"},
      {"unknown_master.yaml",
       "unknown_master.yaml:3: master.type: unknown master type 'joystick' (allowed: none, csv, "
       "targets)"},
      {"unknown_obstacle.yaml",
       "unknown_obstacle.yaml:4: environment.obstacles[0].type: unknown obstacle type 'cube' "
       "(allowed: sphere, "
       "cylinder, plane, straight_tube, curved_tube, block, diamond_block)"},
      {"bad_check_op.yaml",
       "bad_check_op.yaml:4: checks[0].op: unknown comparison '=<' (allowed: <=, >=, <, >, ==)"},
      {"check_missing_metric.yaml",
       "check_missing_metric.yaml:3: checks[0].metric: required field is missing (the name of a "
       "metric, e.g. "
       "tip.rms_error)"},
      {"negative_radius.yaml",
       "negative_radius.yaml:7: environment.obstacles[0].radius: must be positive (got -5)"},
      {"plane_axis_not_unit.yaml",
       "plane_axis_not_unit.yaml:6: environment.obstacles[0].axis: must be a unit vector (got norm "
       "2)"},
      {"obstacles_not_list.yaml",
       "obstacles_not_list.yaml:4: environment.obstacles: must be a list of obstacles (got a "
       "mapping)"},
      {"disappear_before_appear.yaml",
       "disappear_before_appear.yaml:8: environment.obstacles[0].disappear: must be after appear "
       "(got disappear "
       "1 s, appear 2 s)"},
      {"missing_master_csv.yaml",
       "missing_master_csv.yaml:4: master.file: the master CSV file {dir}/no_such_master.csv does "
       "not exist"},
      {"malformed_master_csv.yaml",
       "malformed_master_csv.yaml:4: master.file: malformed master CSV: "
       "{dir}/malformed_master.csv:3:5: qx: must "
       "be a finite number (got 'abc')"},
      {"nan_value.yaml", "nan_value.yaml:3: plant.mu: must be a finite number (got .nan)"},
      {"bad_units.yaml", "bad_units.yaml:2: units: unknown length unit 'cm' (allowed: m, mm)"},
      {"quintic_missing_to.yaml",
       "quintic_missing_to.yaml:3: trajectory.to: required field is missing"},
      {"to_for_sinusoid.yaml",
       "to_for_sinusoid.yaml:7: trajectory.to: does not apply to a sinusoid trajectory (only "
       "quintic has a goal)"},
      {"yaml_syntax_error.yaml",
       "yaml_syntax_error.yaml:3: YAML syntax error: end of map flow not found"},
      {"empty.yaml",
       "empty.yaml:1: empty scenario (expected a mapping of scenario fields, see "
       "docs/scenarios.md)"},
      {"seed_negative.yaml",
       "seed_negative.yaml:2: seed: must be an integer from 0 to 18446744073709551615 (got '-3')"},
      {"list_for_bool.yaml",
       "list_for_bool.yaml:3: plant.ideal: must be true or false (got a list)"},
      {"teleop_without_master.yaml",
       "teleop_without_master.yaml:3: controller: type teleop needs a master (master.type csv or "
       "targets)"},
      {"contact_models_count.yaml",
       "contact_models_count.yaml:5: sensing.collision.contact_model: has 2 contact models, robot 'bajo3seg' has "
       "3 segments: give one per segment, or one for all"},
      {"displacement_unknown_segment.yaml",
       "displacement_unknown_segment.yaml:5: sensing.collision.displacement.segments[1]: unknown segment 'seg4' of robot "
       "'bajo3seg' (seg1, seg2, seg3)"},
      {"duplicate_key.yaml",
       "duplicate_key.yaml:4: duration: duplicate key (first given at line 2)"},
      {"dropout_probability.yaml",
       "dropout_probability.yaml:4: plant.tracker.dropout_rate: must be a probability below 1 (got "
       "1.5)"},
      {"tip_wrench_five_items.yaml",
       "tip_wrench_five_items.yaml:4: plant.tip_wrench.wrench: must be a list of 6 numbers [fx, "
       "fy, fz, mx, my, "
       "mz] (N, N m) (got 5 items)"},
  };
  return cases;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t i = s.find(from); i != std::string::npos; i = s.find(from, i + to.size()))
    s.replace(i, from.size(), to);
  return s;
}

TEST(BadScenarios, EachFileGivesItsMessage) {
  const std::string dir = fs::absolute(kBadDir).lexically_normal().string();
  for (const auto& [file, expected] : bad_cases()) {
    SCOPED_TRACE(file);
    const std::string path = kBadDir + "/" + file;
    EXPECT_EQ(error_of([&] { load_scenario_file(path); }),
              kBadDir + "/" + replace_all(expected, "{dir}", dir));
  }
}

TEST(BadScenarios, EveryFileOfTheFolderHasACaseAndThereAreAtLeastTwenty) {
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(kBadDir)) {
    if (entry.path().extension() == ".yaml") files.insert(entry.path().filename().string());
  }
  EXPECT_GE(files.size(), 20u);
  for (const std::string& f : files)
    EXPECT_TRUE(bad_cases().count(f)) << f << " has no expected message";
  for (const auto& [f, msg] : bad_cases()) EXPECT_TRUE(files.count(f)) << f << " is missing";
}

}  // namespace
}  // namespace tendril::app
