// Robot description loader: presets, units, defaults, and one assertion per bad file.
#include "tendril/model/loader.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "tendril/model/error.hpp"

namespace tendril::model {
namespace {

constexpr double kPi = 3.14159265358979323846;
const std::string kSourceDir = TENDRIL_SOURCE_DIR;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The message of the InputError the loader throws for `text`, or "" if it loads.
std::string load_error(const std::string& text, const std::string& source = "test.yaml") {
  try {
    load_robot_yaml(text, source);
  } catch (const InputError& e) { return e.what(); }
  return "";
}

const Stage& stage_named(const Robot& robot, const std::string& name) {
  return robot.stage(robot.stage_index(name));
}

TEST(Presets, AreTheFilesOfTheRobotsFolder) {
  const std::vector<std::string> expected = {"bajo3seg", "irep", "probe1seg", "transnasal",
                                             "turbt"};
  EXPECT_EQ(builtin_robot_names(), expected);
  std::vector<std::string> on_disk;
  for (const auto& entry : std::filesystem::directory_iterator(kSourceDir + "/robots")) {
    if (entry.path().extension() == ".yaml") on_disk.push_back(entry.path().stem().string());
  }
  std::sort(on_disk.begin(), on_disk.end());
  EXPECT_EQ(on_disk, expected);
  for (const std::string& name : expected) {
    EXPECT_EQ(builtin_robot_yaml(name), read_text(kSourceDir + "/robots/" + name + ".yaml"))
        << name;
  }
}

TEST(Presets, EveryPresetLoadsUnderItsOwnName) {
  for (const std::string& name : builtin_robot_names()) {
    const Robot robot = builtin_robot(name);
    EXPECT_EQ(robot.name(), name);
    EXPECT_EQ(robot.source(), "preset:" + name);
    EXPECT_FALSE(robot.summary().empty()) << name;
    const Robot from_file = load_robot_file(kSourceDir + "/robots/" + name + ".yaml");
    EXPECT_EQ(from_file.psi_names(), robot.psi_names());
    EXPECT_EQ(from_file.q_names(), robot.q_names());
  }
}

TEST(Presets, Bajo3segHasTheCoordinatesOfInterfacesMd) {
  const Robot robot = builtin_robot("bajo3seg");
  const std::vector<std::string> psi = {"seg1.theta", "seg1.delta", "seg2.theta",
                                        "seg2.delta", "seg3.theta", "seg3.delta"};
  const std::vector<std::string> q = {"seg1.b1", "seg1.b2", "seg1.b3", "seg2.b1", "seg2.b2",
                                      "seg2.b3", "seg3.b1", "seg3.b2", "seg3.b3"};
  EXPECT_EQ(robot.psi_names(), psi);
  EXPECT_EQ(robot.q_names(), q);
  ASSERT_EQ(robot.num_segments(), 3);
  // Table III.1 in SI units.
  const double L[] = {0.050, 0.049, 0.045};
  const double od[] = {0.000889, 0.000635, 0.000406};
  const double id[] = {0.000762, 0.000508, 0.0};
  const double offset_deg[] = {0.0, 40.0, 80.0};
  for (int k = 0; k < 3; ++k) {
    const SegmentParams& s = robot.stage(robot.segment_stages()[static_cast<size_t>(k)]).segment;
    EXPECT_EQ(s.length, L[k]);
    EXPECT_EQ(s.pitch_radius, 0.003);
    EXPECT_EQ(s.secondary.od, od[k]);
    EXPECT_EQ(s.secondary.id, id[k]);
    EXPECT_EQ(s.primary.od, od[k]);
    EXPECT_EQ(s.secondary.E, 6.5e10);
    EXPECT_EQ(s.disks, 8);
    EXPECT_FALSE(s.passive);
    EXPECT_EQ(s.theta_min, 0.0);
    EXPECT_EQ(s.theta_max, kTheta0);
    ASSERT_EQ(s.backbone_angles.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(s.backbone_angles[static_cast<size_t>(i)],
                  (offset_deg[k] + 120.0 * i) * kPi / 180.0, 1e-15);
    }
  }
}

TEST(Presets, IrepHasSevenConfigurationAndSevenJointCoordinates) {
  const Robot robot = builtin_robot("irep");
  const std::vector<std::string> psi = {"parallel.x", "parallel.z", "seg1.theta", "seg1.delta",
                                        "seg2.theta", "seg2.delta", "wrist.gamma"};
  const std::vector<std::string> q = {"parallel.x", "parallel.z", "seg1.b1", "seg1.b2",
                                      "seg2.b1",    "seg2.b2",    "wrist"};
  EXPECT_EQ(robot.num_psi(), 7);
  EXPECT_EQ(robot.num_q(), 7);
  EXPECT_EQ(robot.psi_names(), psi);
  EXPECT_EQ(robot.q_names(), q);
  const WristRollParams& w = stage_named(robot, "wrist").wrist;
  EXPECT_NEAR(w.gamma_min, -kPi / 3.0, 4.5e-16);  // +-60 deg
  EXPECT_NEAR(w.gamma_max, kPi / 3.0, 4.5e-16);
  EXPECT_NEAR(w.line_radius, std::sqrt(2.0) * stage_named(robot, "seg1").segment.pitch_radius,
              1e-18);
  EXPECT_EQ(w.line_angle, -kPi / 4.0);
  EXPECT_EQ(robot.stages().back().type, StageType::kToolOffset);
}

TEST(Presets, ProbeTurbtAndTransnasalHaveTheReferenceCoordinateCounts) {
  const Robot probe = builtin_robot("probe1seg");
  EXPECT_EQ(probe.psi_names(), (std::vector<std::string>{"insertion", "seg1.theta", "seg1.delta"}));
  EXPECT_EQ(probe.q_names(),
            (std::vector<std::string>{"insertion", "seg1.b1", "seg1.b2", "seg1.b3"}));
  const SegmentParams& s = stage_named(probe, "seg1").segment;
  EXPECT_EQ(s.length, 0.0175);  // Table V.1
  EXPECT_EQ(s.pitch_radius, 0.0018);
  EXPECT_EQ(s.secondary.od, 0.0003);
  EXPECT_EQ(s.secondary.id, 0.0);
  EXPECT_NEAR(s.secondary.second_moment(), 3.9761e-4 * 1e-12,
              1e-4 * 1e-12);          // I [mm^4] of Table V.1
  EXPECT_GT(s.line.length, 0.3);      // lines longer than 300 mm ...
  EXPECT_GT(s.line.wrap_angle, 0.0);  // ... re-routed by a cone
  EXPECT_EQ(stage_named(probe, "probe").tool.X.p, Vec3(0, 0, 0.0135));

  const Robot turbt = builtin_robot("turbt");
  EXPECT_EQ(turbt.num_psi(), 5);  // VI.34
  EXPECT_EQ(turbt.num_q(), 7);    // VI.35
  EXPECT_EQ(turbt.stage(0).type, StageType::kInsertion);
  const Vec3 p_tool = turbt.stages().back().tool.X.p;  // VI.33: [r_c cos b, r_c sin b, d_3]
  EXPECT_GT(std::hypot(p_tool.x(), p_tool.y()), 0.0);

  const Robot nasal = builtin_robot("transnasal");
  EXPECT_EQ(nasal.psi_names(),
            (std::vector<std::string>{"stem.theta", "stem.delta", "insertion", "seg1.theta",
                                      "seg1.delta", "seg2.theta", "seg2.delta"}));
  EXPECT_EQ(nasal.num_q(), 7);
  EXPECT_TRUE(stage_named(nasal, "stem").segment.passive);
  EXPECT_TRUE(stage_named(nasal, "stem").segment.backbone_angles.empty());
}

// One robot written twice: in m/rad and in mm/deg.
const char* kRobotSi = R"(
name: twin
angles: rad
units: m
base: {position: [0.001, -0.002, 0.5], rpy: [0, 0, 1.5707963267948966]}
stages:
  - {type: insertion, name: ins, axis: [0, 0, 1], limits: [-0.0125, 0.06]}
  - type: segment
    name: seg1
    length: 0.0175
    pitch_radius: 0.0018
    backbones: 4
    backbone_offset: 0.78539816339744828
    disks: 6
    disk_thickness: 0.0005
    theta_limits: [0.78539816339744828, 1.5707963267948966]
    primary: {od: 0.000889, id: 0.000762}
    secondary: {od: 0.0003, E: 7.0e10, G: 2.6e10}
    actuators: [[1, 3], [2, 4]]
    line: {length: 0.35, E: 2.0e11, area: 2.5e-7, mu: 0.15, wrap_angle: 0.78539816339744828, backlash: 0.00002, preload: 1.5}
  - {type: planar, name: par, x_limits: [-0.005, 0.015], z_limits: [-0.0055, 0.0045]}
  - {type: wrist_roll, name: wrist, radius: 0.001, limits: [-3.1415926535897931, 0.78539816339744828], line_radius: 0.0025, line_angle: -0.78539816339744828}
  - {type: tool_offset, name: tool, position: [0.0012, 0, 0.0135], rpy: [0, 1.5707963267948966, 0]}
)";

const char* kRobotMm = R"(
name: twin
angles: deg
units: mm
base: {position: [1, -2, 500], rpy: [0, 0, 90]}
stages:
  - {type: insertion, name: ins, axis: [0, 0, 1], limits: [-12.5, 60]}
  - type: segment
    name: seg1
    length: 17.5
    pitch_radius: 1.8
    backbones: 4
    backbone_offset: 45
    disks: 6
    disk_thickness: 0.5
    theta_limits: [45, 90]
    primary: {od: 0.889, id: 0.762}
    secondary: {od: 0.3, E: 7.0e10, G: 2.6e10}
    actuators: [[1, 3], [2, 4]]
    line: {length: 350, E: 2.0e11, area: 0.25, mu: 0.15, wrap_angle: 45, backlash: 0.02, preload: 1.5}
  - {type: planar, name: par, x_limits: [-5, 15], z_limits: [-5.5, 4.5]}
  - {type: wrist_roll, name: wrist, radius: 1, limits: [-180, 45], line_radius: 2.5, line_angle: -45}
  - {type: tool_offset, name: tool, position: [1.2, 0, 13.5], rpy: [0, 90, 0]}
)";

TEST(Units, MillimetresAndDegreesConvertExactlyToSi) {
  const Robot si = load_robot_yaml(kRobotSi, "si.yaml");
  const Robot mm = load_robot_yaml(kRobotMm, "mm.yaml");
  // Bitwise equality: x/1000 is the correctly rounded double of the decimal in metres, and
  // x/180*pi is exact for multiples of 45 deg.
  EXPECT_EQ(mm.X_WB().p, si.X_WB().p);
  EXPECT_EQ(mm.X_WB().R, si.X_WB().R);
  const InsertionParams &a = si.stage(0).insertion, &b = mm.stage(0).insertion;
  EXPECT_EQ(b.min, a.min);
  EXPECT_EQ(b.max, a.max);
  const SegmentParams &s = si.stage(1).segment, &t = mm.stage(1).segment;
  EXPECT_EQ(t.length, s.length);
  EXPECT_EQ(t.pitch_radius, s.pitch_radius);
  EXPECT_EQ(t.disk_thickness, s.disk_thickness);
  EXPECT_EQ(t.theta_min, s.theta_min);
  EXPECT_EQ(t.theta_max, s.theta_max);
  EXPECT_EQ(t.primary.od, s.primary.od);
  EXPECT_EQ(t.primary.id, s.primary.id);
  EXPECT_EQ(t.secondary.od, s.secondary.od);
  EXPECT_EQ(t.secondary.E, 7.0e10);  // moduli are Pa in every file
  EXPECT_EQ(t.secondary.G, 2.6e10);
  EXPECT_EQ(t.backbone_angles, s.backbone_angles);
  EXPECT_EQ(t.line.length, s.line.length);
  EXPECT_EQ(t.line.area, s.line.area);  // mm^2 -> m^2
  EXPECT_EQ(t.line.E, s.line.E);
  EXPECT_EQ(t.line.mu, s.line.mu);
  EXPECT_EQ(t.line.wrap_angle, s.line.wrap_angle);
  EXPECT_EQ(t.line.backlash, s.line.backlash);
  EXPECT_EQ(t.line.preload, 1.5);  // newtons in every file
  const PlanarParams &p = si.stage(2).planar, &r = mm.stage(2).planar;
  EXPECT_EQ(r.x_min, p.x_min);
  EXPECT_EQ(r.x_max, p.x_max);
  EXPECT_EQ(r.z_min, p.z_min);
  EXPECT_EQ(r.z_max, p.z_max);
  const WristRollParams &w = si.stage(3).wrist, &v = mm.stage(3).wrist;
  EXPECT_EQ(v.radius, w.radius);
  EXPECT_EQ(v.gamma_min, w.gamma_min);
  EXPECT_EQ(v.gamma_max, w.gamma_max);
  EXPECT_EQ(v.line_radius, w.line_radius);
  EXPECT_EQ(v.line_angle, w.line_angle);
  EXPECT_EQ(mm.stage(4).tool.X.p, si.stage(4).tool.X.p);
  EXPECT_EQ(mm.stage(4).tool.X.R, si.stage(4).tool.X.R);
  EXPECT_EQ(t.theta_min, kPi / 4.0);
  EXPECT_EQ(v.gamma_min, -kPi);
}

TEST(Units, DegreesThatAreNotMultiplesOf45AreWithinOneUlp) {
  const Robot robot = load_robot_yaml(R"(
name: r
angles: deg
stages:
  - {type: wrist_roll, name: w, radius: 0.001, limits: [-60, 30]}
)",
                                      "t.yaml");
  EXPECT_NEAR(robot.stage(0).wrist.gamma_min, -kPi / 3.0, 4.5e-16);
  EXPECT_NEAR(robot.stage(0).wrist.gamma_max, kPi / 6.0, 2.3e-16);
}

TEST(Defaults, OmittedFieldsTakeTheDocumentedDefaults) {
  const Robot robot = load_robot_yaml(R"(
name: r
stages:
  - type: segment
    name: s
    length: 0.05
    pitch_radius: 0.003
    backbones: 3
    disks: 8
    primary: {od: 0.0005}
    secondary: {od: 0.0004}
  - {type: insertion, name: ins, limits: [0, 0.01]}
  - {type: wrist_roll, name: w, radius: 0.001}
  - {type: tool_offset, name: t}
)",
                                      "t.yaml");
  EXPECT_TRUE(robot.summary().empty());
  EXPECT_EQ(robot.X_WB().p, Vec3::Zero());
  EXPECT_EQ(robot.X_WB().R, Mat3::Identity());
  const SegmentParams& s = robot.stage(0).segment;
  EXPECT_EQ(s.primary.id, 0.0);
  EXPECT_EQ(s.primary.E, 6.5e10);
  EXPECT_EQ(s.primary.G, 2.44e10);
  EXPECT_EQ(s.secondary.E, 6.5e10);
  EXPECT_EQ(s.secondary.G, 2.44e10);
  EXPECT_EQ(s.theta_min, 0.0);
  EXPECT_EQ(s.theta_max, kTheta0);
  EXPECT_FALSE(s.passive);
  EXPECT_EQ(s.disk_thickness, 0.0);
  EXPECT_EQ(s.backbone_angles[0], 0.0);  // backbone_offset 0
  EXPECT_EQ(s.backbone_angles[1], 2.0 * kPi / 3.0);
  const ActuationLine line;
  EXPECT_EQ(s.line.length, line.length);
  EXPECT_EQ(s.line.E, line.E);
  EXPECT_EQ(s.line.area, line.area);
  EXPECT_EQ(s.line.mu, line.mu);
  EXPECT_EQ(s.line.wrap_angle, 0.0);
  EXPECT_EQ(s.line.backlash, 0.0);
  EXPECT_EQ(s.line.preload, 0.0);
  EXPECT_EQ(robot.q_names(), (std::vector<std::string>{"s.b1", "s.b2", "s.b3", "ins",
                                                       "w"}));  // one actuator per backbone
  EXPECT_EQ(robot.stage(1).insertion.axis, Vec3::UnitZ());
  EXPECT_EQ(robot.stage(2).wrist.gamma_min, WristRollParams{}.gamma_min);  // -60 deg
  EXPECT_EQ(robot.stage(2).wrist.gamma_max, WristRollParams{}.gamma_max);
  EXPECT_EQ(robot.stage(2).wrist.line_radius, 0.0);
  EXPECT_EQ(robot.stage(3).tool.X.p, Vec3::Zero());
  EXPECT_EQ(robot.stage(3).tool.X.R, Mat3::Identity());
}

TEST(Poses, RpyIsYawPitchRollAboutFixedAxes) {
  // R = Rot(yaw, z) Rot(pitch, y) Rot(roll, x): with roll = pitch = 90 deg, y -> z -> x.
  const Robot robot = load_robot_yaml(R"(
name: r
angles: deg
base: {rpy: [90, 90, 0]}
stages:
  - {type: tool_offset, name: t, rpy: [0, 0, 90]}
)",
                                      "t.yaml");
  EXPECT_LT((robot.X_WB().R * Vec3::UnitY() - Vec3::UnitX()).norm(), 1e-15);
  EXPECT_LT((robot.X_WB().R * Vec3::UnitX() - (-Vec3::UnitZ())).norm(), 1e-15);
  EXPECT_LT((robot.stage(0).tool.X.R * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
}

TEST(Poses, NearlyOrthonormalMatricesAndAxesAreProjected) {
  const Robot robot = load_robot_yaml(R"(
name: r
base: {rotation: [[0.7071068, -0.7071068, 0], [0.7071068, 0.7071068, 0], [0, 0, 1]]}
stages:
  - {type: insertion, name: ins, axis: [0, 0.7071068, 0.7071068], limits: [0, 0.01]}
)",
                                      "t.yaml");
  const Mat3& R = robot.X_WB().R;
  EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-14);
  EXPECT_NEAR(R(1, 0), std::sqrt(0.5), 1e-7);
  EXPECT_NEAR(robot.stage(0).insertion.axis.norm(), 1.0, 1e-15);
}

TEST(Backbones, ExplicitAnglesAndCouplingAreKept) {
  const Robot robot = load_robot_yaml(R"(
name: r
angles: deg
units: mm
stages:
  - type: segment
    name: s
    length: 20
    pitch_radius: 2
    backbone_angles: [10, 100, 190, 280]
    disks: 5
    primary: {od: 0.5}
    secondary: {od: 0.4}
    actuators: [[2, 4], [3, 1]]
)",
                                      "t.yaml");
  const SegmentParams& s = robot.stage(0).segment;
  EXPECT_EQ(s.backbone_angles[2], 190.0 / 180.0 * kPi);
  EXPECT_EQ(s.actuators, (std::vector<std::vector<int>>{{1, 3}, {2, 0}}));
  EXPECT_EQ(robot.q_names(), (std::vector<std::string>{"s.b2", "s.b3"}));
}

TEST(Files, TheExampleOfTheFormatDocumentLoads) {
  const std::string doc = read_text(kSourceDir + "/docs/robots.md");
  const size_t begin = doc.find("```yaml\n");
  ASSERT_NE(begin, std::string::npos);
  const size_t end = doc.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const Robot robot = load_robot_yaml(doc.substr(begin + 8, end - begin - 8), "docs/robots.md");
  EXPECT_EQ(robot.num_stages(), 5);
  EXPECT_EQ(robot.num_psi(), 2 + 1 + 2 + 1);
  EXPECT_EQ(robot.num_q(), 3 + 1 + 2 + 1);
}

TEST(Files, UnreadableFileNamesThePath) {
  const std::string path = kSourceDir + "/tests/model/no_such_robot.yaml";
  try {
    load_robot_file(path);
    FAIL() << "loaded a file that does not exist";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": cannot read the robot description file"),
              std::string::npos)
        << e.what();
  }
}

TEST(Files, UnknownPresetListsTheKnownOnes) {
  try {
    builtin_robot_yaml("bajo4seg");
    FAIL() << "found a preset that does not exist";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'bajo4seg'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bajo3seg, irep, probe1seg, transnasal, turbt"),
              std::string::npos)
        << e.what();
  }
}

TEST(Files, ResolveTakesAPresetNameOrAPath) {
  EXPECT_EQ(resolve_robot("irep").source(), "preset:irep");
  const std::string path = kSourceDir + "/robots/turbt.yaml";
  EXPECT_EQ(resolve_robot(path).source(), path);
  try {
    resolve_robot("nowhere/robot.yaml");
    FAIL() << "resolved a robot that does not exist";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("'nowhere/robot.yaml' is neither a built-in robot (bajo3seg"),
              std::string::npos)
        << msg;
  }
}

// Each bad file and a fragment of its message: "<file>:<line>: <field>: <rule broken>".
const std::map<std::string, std::string> kBadFiles = {
    {"unknown_top_key.yaml",
     "unknown_top_key.yaml:4: colour: unknown key (allowed here: angles, base, name, stages, "
     "summary, units)"},
    {"unknown_stage_key.yaml",
     "unknown_stage_key.yaml:13: stages[0].lenght: unknown key (allowed here: actuators, "
     "backbone_angles,"},
    {"unknown_tube_key.yaml",
     "unknown_tube_key.yaml:11: stages[0].primary.wall: unknown key (allowed here: E, G, id, od)"},
    {"unknown_line_key.yaml",
     "unknown_line_key.yaml:13: stages[0].line.stiffness: unknown key (allowed here: E, area, "
     "backlash, id, length, mu, od, preload, wrap_angle)"},
    {"unknown_key_for_stage_type.yaml",
     "unknown_key_for_stage_type.yaml:5: stages[0].length: unknown key (allowed here: axis, "
     "limits, name, type)"},
    {"missing_name.yaml", "missing_name.yaml:1: name: required field is missing"},
    {"missing_stages.yaml", "missing_stages.yaml:1: stages: required field is missing"},
    {"missing_length.yaml", "missing_length.yaml:5: stages[0].length: required field is missing"},
    {"missing_type.yaml", "missing_type.yaml:5: stages[0].type: required field is missing"},
    {"missing_primary_od.yaml",
     "missing_primary_od.yaml:11: stages[0].primary.od: required field is missing"},
    {"missing_backbones.yaml",
     "missing_backbones.yaml:5: stages[0].backbones: required field is missing (or give "
     "backbone_angles)"},
    {"string_for_number.yaml",
     "string_for_number.yaml:7: stages[0].length: must be a number (got the string \"50\")"},
    {"word_for_number.yaml",
     "word_for_number.yaml:7: stages[0].length: must be a number (got 'fifty')"},
    {"scalar_for_list.yaml",
     "scalar_for_list.yaml:13: stages[0].theta_limits: must be a list [min, max] (got '90')"},
    {"list_for_number.yaml",
     "list_for_number.yaml:8: stages[0].pitch_radius: must be a number (got a list)"},
    {"mapping_for_list.yaml",
     "mapping_for_list.yaml:5: stages: must be a list of stages (got a mapping)"},
    {"negative_length.yaml",
     "negative_length.yaml:7: stages[0].length: must be positive (got -50)"},
    {"zero_pitch_radius.yaml",
     "zero_pitch_radius.yaml:8: stages[0].pitch_radius: must be positive (got 0)"},
    {"zero_diameter.yaml",
     "zero_diameter.yaml:12: stages[0].secondary.od: must be positive (got 0)"},
    {"id_not_below_od.yaml",
     "id_not_below_od.yaml:11: stages[0].primary.id: inner diameter must be below the outer "
     "diameter (got id 0.5, od 0.5)"},
    {"two_backbones.yaml",
     "two_backbones.yaml:9: stages[0].backbones: an active segment needs at least 3 secondary "
     "backbones (got 2)"},
    {"two_backbone_angles.yaml",
     "two_backbone_angles.yaml:12: stages[0].backbone_angles: an active segment needs at least 3 "
     "secondary backbones (got 2)"},
    {"nan_length.yaml", "nan_length.yaml:7: stages[0].length: must be a finite number (got .nan)"},
    {"inf_radius.yaml", "inf_radius.yaml:8: stages[0].pitch_radius: must be a finite number (got .inf)"},
    {"bad_units.yaml", "bad_units.yaml:2: units: must be m or mm (got 'cm')"},
    {"bad_angles.yaml", "bad_angles.yaml:3: angles: must be rad or deg (got 'grad')"},
    {"duplicate_stage_name.yaml",
     "duplicate_stage_name.yaml:14: stages[1].name: duplicate stage name 'seg1' (already the name "
     "of stages[0])"},
    {"duplicate_key.yaml",
     "duplicate_key.yaml:13: stages[0].length: duplicate key (first given at line 7)"},
    {"coupling_not_opposite.yaml",
     "coupling_not_opposite.yaml:13: stages[0].actuators[0][1]: backbone 2 is not diametrically "
     "opposite backbone 1 (90 deg apart)"},
    {"coupling_backbone_twice.yaml",
     "coupling_backbone_twice.yaml:13: stages[0].actuators[2][0]: backbone 3 is driven twice (it "
     "is already in stages[0].actuators[0])"},
    {"coupling_undriven.yaml",
     "coupling_undriven.yaml:13: stages[0].actuators: backbone 4 has no actuator"},
    {"coupling_no_such_backbone.yaml",
     "coupling_no_such_backbone.yaml:13: stages[0].actuators[0][1]: backbone 5 does not exist (the "
     "segment has backbones 1 to 4)"},
    {"coupling_empty_group.yaml",
     "coupling_empty_group.yaml:13: stages[0].actuators[2]: an actuator needs at least one "
     "backbone"},
    {"theta_limits_reversed.yaml",
     "theta_limits_reversed.yaml:13: stages[0].theta_limits: min must be below max (got [90, 0])"},
    {"insertion_limits_equal.yaml",
     "insertion_limits_equal.yaml:5: stages[0].limits: min must be below max (got [10, 10])"},
    {"wrist_limits_reversed.yaml",
     "wrist_limits_reversed.yaml:5: stages[0].limits: min must be below max (got [60, -60])"},
    {"insertion_axis_zero.yaml",
     "insertion_axis_zero.yaml:5: stages[0].axis: must be a unit vector (got norm 0)"},
    {"insertion_axis_not_unit.yaml",
     "insertion_axis_not_unit.yaml:7: stages[0].axis: must be a unit vector (got norm 2)"},
    {"rotation_not_orthonormal.yaml",
     "rotation_not_orthonormal.yaml:5: stages[0].rotation: is not a rotation matrix (|R^T R - I| = "
     "3"},
    {"rotation_reflection.yaml",
     "rotation_reflection.yaml:5: base.rotation: is not a rotation matrix (determinant -1)"},
    {"rotation_wrong_shape.yaml",
     "rotation_wrong_shape.yaml:5: stages[0].rotation: must be a 3 x 3 matrix given as 3 rows of 3 "
     "numbers (got 2 items)"},
    {"rpy_and_rotation.yaml",
     "rpy_and_rotation.yaml:8: stages[0].rotation: give either rpy or rotation, not both"},
    {"empty_file.yaml", "empty_file.yaml:1: empty robot description"},
    {"only_comments.yaml", "only_comments.yaml:1: empty robot description"},
    {"not_a_mapping.yaml",
     "not_a_mapping.yaml:1: the robot description must be a mapping with name and stages (got a "
     "list)"},
    {"yaml_syntax_error.yaml", "yaml_syntax_error.yaml:3: YAML syntax error"},
    {"unknown_stage_type.yaml",
     "unknown_stage_type.yaml:5: stages[0].type: unknown stage type 'elbow' (allowed: segment, "
     "insertion, planar, wrist_roll, tool_offset)"},
    {"passive_with_backbones.yaml",
     "passive_with_backbones.yaml:10: stages[0].backbones: a passive segment has no backbones or "
     "actuators of its own"},
    {"segment_after_tool_offset.yaml",
     "segment_after_tool_offset.yaml:6: stages[1].type: a continuum segment cannot follow a wrist "
     "roll or tool offset (stages[0])"},
    {"stages_empty.yaml", "stages_empty.yaml:4: stages: a robot needs at least one stage"},
    {"one_disk.yaml",
     "one_disk.yaml:10: stages[0].disks: must be at least 2: the base disk and the end disk (got "
     "1)"},
    {"fractional_disks.yaml",
     "fractional_disks.yaml:10: stages[0].disks: must be an integer (got 7.5)"},
    {"bad_stage_name.yaml",
     "bad_stage_name.yaml:6: stages[0].name: must be a name of letters, digits, '_' and '-' that "
     "starts with a letter or '_' (got 'seg 1')"},
    {"backbones_and_angles.yaml",
     "backbones_and_angles.yaml:13: stages[0].backbone_angles: give either backbones (a count) or "
     "backbone_angles, not both"},
    {"same_backbone_angles.yaml",
     "same_backbone_angles.yaml:12: stages[0].backbone_angles[1]: backbones 1 and 2 are at the "
     "same angle"},
    {"line_area_and_od.yaml",
     "line_area_and_od.yaml:13: stages[0].line.area: give either area or od/id, not both"},
    {"line_negative_friction.yaml",
     "line_negative_friction.yaml:15: stages[0].line.mu: must not be negative (got -0.1)"},
    {"zero_modulus.yaml", "zero_modulus.yaml:11: stages[0].primary.E: must be positive (got 0)"},
    {"pitch_radius_too_small.yaml",
     "pitch_radius_too_small.yaml:8: stages[0].pitch_radius: must exceed (primary.od + "
     "secondary.od) / 2 = 0.889 so the secondary backbones clear the primary backbone (got 0.5)"},
    {"passive_not_bool.yaml",
     "passive_not_bool.yaml:13: stages[0].passive: must be true or false (got 'maybe')"},
    {"stage_not_mapping.yaml",
     "stage_not_mapping.yaml:5: stages[0]: must be a mapping with a type and a name (got "
     "'segment')"},
    {"planar_missing_z_limits.yaml",
     "planar_missing_z_limits.yaml:5: stages[0].z_limits: required field is missing"},
    {"wrist_negative_radius.yaml",
     "wrist_negative_radius.yaml:5: stages[0].radius: must be positive (got -1)"},
    {"position_two_items.yaml",
     "position_two_items.yaml:4: base.position: must be a list of 3 lengths [x, y, z] (got 2 "
     "items)"},
    {"second_stage_error.yaml",
     "second_stage_error.yaml:14: stages[2].z_limits: min must be below max (got [1, 0])"},
};

TEST(BadFiles, EveryFileHasAnExpectedMessageAndViceVersa) {
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(kSourceDir + "/tests/model/bad")) {
    files.push_back(entry.path().filename().string());
  }
  std::sort(files.begin(), files.end());
  std::vector<std::string> listed;
  for (const auto& [file, message] : kBadFiles) listed.push_back(file);
  EXPECT_EQ(files, listed);
  EXPECT_GE(kBadFiles.size(), 30u);
}

TEST(BadFiles, EachIsRejectedNamingTheLineTheFieldAndTheRule) {
  for (const auto& [file, expected] : kBadFiles) {
    const std::string path = kSourceDir + "/tests/model/bad/" + file;
    std::string message;
    try {
      load_robot_file(path);
    } catch (const InputError& e) { message = e.what(); }
    ASSERT_FALSE(message.empty()) << file << " was accepted";
    EXPECT_EQ(message.rfind(path + ":", 0), 0u)
        << "message does not start with the path: " << message;
    EXPECT_NE(message.find(expected), std::string::npos)
        << file << "\n  expected: " << expected << "\n  got:      " << message;
  }
}

TEST(BadFiles, PresetErrorsNameThePreset) {
  std::string text = builtin_robot_yaml("bajo3seg");
  text.replace(text.find("length: 50"), 10, "length: -50");
  const std::string msg = load_error(text, "preset:bajo3seg");
  EXPECT_NE(msg.find("preset:bajo3seg:"), std::string::npos) << msg;
  EXPECT_NE(msg.find(": stages[0].length: must be positive (got -50)"), std::string::npos) << msg;
}

}  // namespace
}  // namespace tendril::model
