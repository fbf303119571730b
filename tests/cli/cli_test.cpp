// Runs the `tendril` binary and checks the command-line contract of INTERFACES.md: exit status
// 2 and one `tendril: error: <what> (<where>)` line for bad input, and the JSON fields and sizes.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "tendril/model/loader.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/sensing/collision_log.hpp"
#include "tendril/sensing/force_location.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/workspace.hpp"
#include "tendril/sensing/synthetic.hpp"

namespace {

using Json = nlohmann::json;

struct Result {
  int status = -1;
  std::string out;
  std::string err;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs `tendril args...` without a shell; stdout and stderr are captured separately.
Result run_tendril(const std::vector<std::string>& args) {
  char out_path[] = "/tmp/tendril_cli_test_out_XXXXXX";
  char err_path[] = "/tmp/tendril_cli_test_err_XXXXXX";
  const int out_fd = mkstemp(out_path);
  const int err_fd = mkstemp(err_path);
  Result result;
  if (out_fd < 0 || err_fd < 0) return result;
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(out_fd, STDOUT_FILENO);
    dup2(err_fd, STDERR_FILENO);
    std::vector<char*> argv;
    std::string binary = TENDRIL_BINARY;
    argv.push_back(binary.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  int wstatus = 0;
  waitpid(pid, &wstatus, 0);
  close(out_fd);
  close(err_fd);
  result.status = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
  result.out = read_file(out_path);
  result.err = read_file(err_path);
  std::remove(out_path);
  std::remove(err_path);
  return result;
}

/// Psi of a robot as "v1,v2,..." with 17 significant digits.
std::string psi_text(const tendril::VecX& psi) {
  std::ostringstream s;
  s.precision(17);
  for (Eigen::Index i = 0; i < psi.size(); ++i) s << (i > 0 ? "," : "") << psi[i];
  return s.str();
}

/// A bent configuration of the preset: every segment at theta = 60 deg, delta = 30 deg.
tendril::VecX bent_psi(const tendril::model::Robot& robot) {
  tendril::VecX psi = robot.psi_home();
  for (int s : robot.segment_stages()) {
    psi[robot.stage(s).psi_offset] = std::numbers::pi / 3.0;
    psi[robot.stage(s).psi_offset + 1] = std::numbers::pi / 6.0;
  }
  return psi;
}

/// A bad-input failure: status 2 and exactly one line "tendril: error: <what> (<where>)".
void expect_input_error(const Result& r) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("tendril: error: ", 0), 0u) << r.err;
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "more than one line: " << r.err;
  EXPECT_EQ(r.err.substr(r.err.size() - 2), ")\n") << r.err;
  EXPECT_NE(r.err.find(" ("), std::string::npos) << r.err;
}

Json parse_json(const Result& r) {
  EXPECT_EQ(r.status, 0) << r.err;
  Json j = Json::parse(r.out, nullptr, /*allow_exceptions=*/false);
  EXPECT_FALSE(j.is_discarded()) << r.out;
  return j;
}

void expect_matrix(const Json& m, size_t rows, size_t cols, const std::string& what) {
  ASSERT_TRUE(m.is_array()) << what;
  ASSERT_EQ(m.size(), rows) << what;
  for (const Json& row : m) {
    ASSERT_TRUE(row.is_array()) << what;
    EXPECT_EQ(row.size(), cols) << what;
    for (const Json& v : row) EXPECT_TRUE(v.is_number()) << what << ": " << v;
  }
}

TEST(CliHelp, EveryCommandHasHelpAndExitsZero) {
  const Result top = run_tendril({"--help"});
  EXPECT_EQ(top.status, 0);
  for (const char* cmd : {"robots", "robot", "fk", "run", "scenarios", "experiment", "experiments"}) {
    EXPECT_NE(top.out.find(cmd), std::string::npos) << cmd << " missing from --help";
  }
  if (TENDRIL_HAS_BENCH) {  // the bench command exists only in builds with the benchmarks
    EXPECT_NE(top.out.find("bench"), std::string::npos) << "bench missing from --help";
  }
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"robots", "--help"}, {"robot", "show", "--help"}, {"fk", "--help"}, {"experiment", "--help"},
           {"experiments", "--help"}}) {
    const Result r = run_tendril(args);
    EXPECT_EQ(r.status, 0) << args[0];
    EXPECT_NE(r.out.find("--json"), std::string::npos) << args[0];
  }
}

TEST(CliErrors, UnknownFlagIsBadInput) {
  const Result r = run_tendril({"robots", "--no-such-flag"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--no-such-flag"), std::string::npos) << r.err;
}

TEST(CliErrors, MissingSubcommandIsBadInput) { expect_input_error(run_tendril({})); }

TEST(CliRobots, JsonListsEveryBuiltInPreset) {
  const Json j = parse_json(run_tendril({"robots", "--json"}));
  ASSERT_TRUE(j.contains("robots"));
  std::vector<std::string> names;
  for (const Json& r : j["robots"]) {
    names.push_back(r.at("name").get<std::string>());
    EXPECT_FALSE(r.at("summary").get<std::string>().empty()) << names.back();
  }
  EXPECT_EQ(names, tendril::model::builtin_robot_names());
  for (const char* preset : {"bajo3seg", "probe1seg", "turbt", "transnasal", "irep"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), preset), names.end()) << preset;
  }
}

TEST(CliRobots, HumanOutputIsATableWithEveryPreset) {
  const Result r = run_tendril({"robots"});
  EXPECT_EQ(r.status, 0);
  for (const std::string& name : tendril::model::builtin_robot_names()) {
    EXPECT_NE(r.out.find("\n" + name + " "), std::string::npos) << name << "\n" << r.out;
  }
}

TEST(CliRobotShow, JsonMatchesTheLoadedDescription) {
  for (const std::string& name : tendril::model::builtin_robot_names()) {
    const tendril::model::Robot robot = tendril::model::builtin_robot(name);
    const Json j = parse_json(run_tendril({"robot", "show", name, "--json"}));
    EXPECT_EQ(j.at("name"), name);
    EXPECT_EQ(j.at("psi_names").get<std::vector<std::string>>(), robot.psi_names()) << name;
    EXPECT_EQ(j.at("q_names").get<std::vector<std::string>>(), robot.q_names()) << name;
    ASSERT_EQ(j.at("stages").size(), static_cast<size_t>(robot.num_stages())) << name;
    for (int i = 0; i < robot.num_stages(); ++i) {
      const Json& stage = j["stages"][static_cast<size_t>(i)];
      EXPECT_EQ(stage.at("name"), robot.stage(i).name);
      EXPECT_EQ(stage.at("type"), tendril::model::stage_type_name(robot.stage(i).type));
      if (robot.stage(i).type == tendril::model::StageType::kSegment) {
        EXPECT_EQ(stage.at("length").get<double>(), robot.stage(i).segment.length);
        EXPECT_EQ(stage.at("backbone_angles").size(),
                  robot.stage(i).segment.backbone_angles.size());
        EXPECT_TRUE(stage.at("primary").contains("E"));
        EXPECT_TRUE(stage.at("secondary").contains("od"));
      }
    }
  }
}

TEST(CliRobotShow, UnknownRobotIsBadInputNamingIt) {
  const Result r = run_tendril({"robot", "show", "no_such_robot_xyz"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("no_such_robot_xyz"), std::string::npos) << r.err;
}

TEST(CliAnalyze, UnknownContactModelIsBadInputNamingIt) {
  const Result r = run_tendril({"analyze", "collision", "bajo3seg", "--log", "unused.csv",
                                "--contact-model", "sideways"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--contact-model"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sideways"), std::string::npos) << r.err;
}

TEST(CliAnalyze, PerSegmentContactModelsMustMatchTheRobotsSegments) {
  Result r = run_tendril({"analyze", "collision", "bajo3seg", "--log", "unused.csv", "--contact-model", "elastic,auto"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--contact-model"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("3 segments"), std::string::npos) << r.err;
  r = run_tendril({"analyze", "collision", "bajo3seg", "--log", "unused.csv", "--contact-model", "elastic,,auto"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--contact-model"), std::string::npos) << r.err;
  r = run_tendril({"analyze", "collision", "bajo3seg", "--log", "unused.csv", "--jfd-extrapolate"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--jfd-onset-fraction"), std::string::npos) << r.err;
  r = run_tendril({"analyze", "collision", "bajo3seg", "--log", "unused.csv", "--jfd-onset-fraction", "1"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--jfd-onset-fraction"), std::string::npos) << r.err;
  r = run_tendril({"analyze", "collision", "bajo3seg", "--log", "unused.csv", "--proximal-onset-keeps", "-0.1"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--proximal-onset-keeps"), std::string::npos) << r.err;
  // A valid list gets as far as the log.
  r = run_tendril({"analyze", "collision", "bajo3seg", "--log", "no_such_log_xyz.csv", "--contact-model",
                   "elastic,elastic,auto", "--exclude-free", "--jfd-onset-fraction", "0.5", "--jfd-extrapolate",
                   "--proximal-onset-keeps", "0.3"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("no_such_log_xyz.csv"), std::string::npos) << r.err;
}

// A log of the Ch. IV motion (exact poses) with a contact on segment 2 at 3/7 of it for the
// tracker from 2.4 s, and load cells carrying the locked-stiffness response (force_location.hpp)
// of a force F at sigma_force on segment `force_segment` from then on.
void write_load_cell_log(const std::string& path, int force_segment, double sigma_force, const tendril::Vec3& F) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  tendril::VecX a, b;
  tendril::sensing::chapter4_trajectory(a, b);
  const double L = robot.stage(robot.segment_stages()[1]).segment.length;
  const tendril::sensing::SyntheticContact contact{1, 2.4, 3.0 * L / 7.0};
  const tendril::sensing::SyntheticRun run = tendril::sensing::synthetic_run(robot, a, b, 5.0, 125.0, {&contact, 1}, nullptr);
  tendril::sensing::CollisionLog log;
  log.t = run.t;
  log.psi = run.psi;
  log.has_forces = true;
  tendril::sensing::ForceLocator model(robot, {});
  tendril::kinematics::Workspace ws(robot);
  tendril::statics::StaticsWorkspace sws(robot);
  for (size_t i = 0; i < run.t.size(); ++i) {
    log.base.push_back(run.base[i][0]);
    log.end.push_back(run.end[i]);
    tendril::VecX tau = tendril::statics::actuation_forces(robot, sws, run.psi[i], tendril::Vec6::Zero());
    if (run.t[i] >= contact.time) {
      const tendril::VecX d = model.predicted_change(force_segment, sigma_force, F, run.psi[i]);
      const tendril::MatX& J = tendril::kinematics::joint_jacobian(robot, ws, run.psi[i]);
      tau -= J.transpose().completeOrthogonalDecomposition().pseudoInverse() * d;
    }
    log.tau_lc.push_back(tau);
  }
  std::ofstream out(path);
  tendril::sensing::write_collision_log(robot, log, out);
}

TEST(CliAnalyze, ALogWithLoadCellsIsLocatedFromThem) {
  // Load cells carrying the force of the tracker's contact on segment 2: the estimate says it
  // came from the load cells and is within a disk, whichever detector fires (the log's load
  // cells always reach the detector), unless --scenario turns it off.
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const double L = robot.stage(robot.segment_stages()[1]).segment.length;
  const double sigma = 3.0 * L / 7.0;
  const std::string path = "/tmp/tendril_cli_test_load_cells.csv";
  write_load_cell_log(path, 1, sigma, tendril::Vec3(0.0, 0.4, 0.3));
  for (const char* detector : {"either", "smd"}) {
    const Result r = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--json", "--detector", detector,
                                  "--contact-model", "elastic,elastic,auto", "--exclude-free"});
    ASSERT_EQ(r.status, 0) << r.err;
    const Json j = parse_json(r);
    const Json& c = j.at("segments").at(1).at("contact");
    ASSERT_TRUE(c.is_object()) << r.out;
    EXPECT_EQ(c.at("located_by"), "load-cells") << detector;
    EXPECT_LE(std::abs(c.at("disk").get<int>() - 3), 1) << r.out;
    EXPECT_NEAR(c.at("sigma").get<double>(), sigma, L / 7.0) << r.out;
  }
  // --tracker-location: Algorithm 5's estimate.
  const Result tr = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--json", "--detector", "either",
                                 "--tracker-location"});
  ASSERT_EQ(tr.status, 0) << tr.err;
  const Json jt = parse_json(tr);
  EXPECT_EQ(jt.at("segments").at(1).at("contact").at("located_by"), "tracker") << tr.out;
  // A scenario with locate_with_load_cells false: Algorithm 5's estimate.
  const std::string scenario = "/tmp/tendril_cli_test_load_cells.yaml";
  {
    std::ofstream out(scenario);
    out << "name: no-cells\nrobot: bajo3seg\nsensing:\n  collision:\n    enabled: true\n    detectors: either\n"
           "    locate_with_load_cells: false\n";
  }
  const Result off = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--json", "--scenario", scenario});
  ASSERT_EQ(off.status, 0) << off.err;
  const Json jo = parse_json(off);
  const Json& c = jo.at("segments").at(1).at("contact");
  ASSERT_TRUE(c.is_object()) << off.out;
  EXPECT_EQ(c.at("located_by"), "tracker");
  EXPECT_EQ(c.at("sigma").get<double>(), c.at("sigma_tracker").get<double>());
  std::remove(scenario.c_str());
  // The text table names where the location came from.
  const Result t = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--detector", "either"});
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("load cells"), std::string::npos) << t.out;
  std::remove(path.c_str());
}

TEST(CliAnalyze, OutWritesAReportOfTheAnalysis) {
  // --out: the robot replayed at the log's commands with the estimated contact, the SMD and JFD
  // of every segment against their thresholds, the events and a table of the detections.
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const double L = robot.stage(robot.segment_stages()[1]).segment.length;
  const std::string log = "/tmp/tendril_cli_test_report_log.csv";
  const std::string dir = "/tmp/tendril_cli_test_report";
  std::filesystem::remove_all(dir);
  write_load_cell_log(log, 1, 3.0 * L / 7.0, tendril::Vec3(0.0, 0.4, 0.3));
  const Result r = run_tendril({"analyze", "collision", "bajo3seg", "--log", log, "--json", "--detector", "either",
                                "--out", dir});
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = parse_json(r);
  EXPECT_EQ(j.at("report"), dir + "/report.html");
  ASSERT_TRUE(j.at("segments").at(1).at("detected").get<bool>()) << r.out;
  const std::string html = read_file(dir + "/report.html");
  EXPECT_NE(html.find("Collision analysis of " + log + " on bajo3seg"), std::string::npos);
  EXPECT_NE(html.find("id=\"replay\""), std::string::npos);
  EXPECT_NE(html.find("<h2>Detections</h2>"), std::string::npos);
  EXPECT_NE(html.find("estimated, sigma"), std::string::npos) << "segment 2's estimate is drawn";
  for (const char* figure : {"smd-seg1", "smd-seg2", "smd-seg3", "jfd-seg1", "jfd-seg2", "jfd-seg3"}) {
    EXPECT_TRUE(std::filesystem::exists(dir + "/figures/" + figure + ".svg")) << figure;
  }
  // The text output names the report.
  const Result t = run_tendril({"analyze", "collision", "bajo3seg", "--log", log, "--out", dir});
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("report: " + dir + "/report.html"), std::string::npos) << t.out;
  // A folder that cannot be made is an error before anything is printed.
  const Result bad = run_tendril({"analyze", "collision", "bajo3seg", "--log", log, "--out", log + "/x"});
  EXPECT_NE(bad.status, 0);
  EXPECT_TRUE(bad.out.empty()) << bad.out;
  EXPECT_NE(bad.err.find(log + "/x"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
  std::remove(log.c_str());
}

TEST(CliAnalyze, TheDisplacementTestRunsOnTheNamedSegments) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const std::string log = "/tmp/tendril_cli_test_displacement_log.csv";
  write_load_cell_log(log, 1, 3.0 * robot.stage(robot.segment_stages()[1]).segment.length / 7.0,
                      tendril::Vec3(0.0, 0.4, 0.3));
  const Result bad = run_tendril({"analyze", "collision", "bajo3seg", "--log", log, "--displacement", "seg1,seg4"});
  expect_input_error(bad);
  EXPECT_NE(bad.err.find("unknown segment 'seg4' of robot 'bajo3seg' (seg1, seg2, seg3) (--displacement)"),
            std::string::npos)
      << bad.err;
  const Result r = run_tendril({"analyze", "collision", "bajo3seg", "--log", log, "--json", "--displacement", "seg1"});
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = parse_json(r);
  for (const Json& s : j.at("segments")) EXPECT_TRUE(s.contains("displacement_time")) << s.dump();
  std::remove(log.c_str());
}

TEST(CliAnalyze, TheLoadCellsPlaceTheContactOnTheSegmentWhoseForceTheyCarry) {
  // The tracker's contact is on segment 2, the load cells' force on segment 3 at 4/7 of it:
  // the contact is placed on segment 3 (identified from segment 2, now affected), unless
  // --no-identify keeps it on segment 2.
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const double L3 = robot.stage(robot.segment_stages()[2]).segment.length;
  const std::string path = "/tmp/tendril_cli_test_identify.csv";
  write_load_cell_log(path, 2, 4.0 * L3 / 7.0, tendril::Vec3(0.0, 0.2, 0.15));
  const Result r = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = parse_json(r);
  const Json& s2 = j.at("segments").at(1);
  const Json& s3 = j.at("segments").at(2);
  EXPECT_EQ(s2.at("role"), "affected") << r.out;
  EXPECT_EQ(s3.at("role"), "contact") << r.out;
  EXPECT_EQ(s3.at("identified_from"), "seg2");
  EXPECT_TRUE(s2.at("identified_from").is_null());
  ASSERT_TRUE(s3.at("contact").is_object()) << r.out;
  EXPECT_EQ(s3.at("contact").at("located_by"), "load-cells");
  EXPECT_NEAR(s3.at("contact").at("sigma").get<double>(), 4.0 * L3 / 7.0, L3 / 7.0);
  bool event = false;
  for (const Json& e : j.at("events")) event = event || (e.at("kind") == "identified" && e.at("segment") == "seg3");
  EXPECT_TRUE(event) << r.out;
  const Result off = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--json", "--no-identify"});
  ASSERT_EQ(off.status, 0) << off.err;
  const Json jo = parse_json(off);
  EXPECT_EQ(jo.at("segments").at(1).at("role"), "contact") << off.out;
  EXPECT_EQ(jo.at("segments").at(2).at("role"), "free") << off.out;
  const Result t = run_tendril({"analyze", "collision", "bajo3seg", "--log", path});
  ASSERT_EQ(t.status, 0) << t.err;
  EXPECT_NE(t.out.find("identified  by the load cells, from seg2"), std::string::npos) << t.out;
  // Beside --scenario the scenario's identify_with_load_cells decides.
  const Result both = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--no-identify", "--scenario",
                                   "collision-seg2"});
  EXPECT_NE(both.status, 0);
  std::remove(path.c_str());
}

TEST(CliAnalyze, EachSegmentIsLocatedWithItsOwnContactModel) {
  // A log of the Ch. IV motion (exact poses) with a contact on segment 2 at d3: the estimate's
  // JSON names the model given for segment 2, whatever the others are.
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  tendril::VecX a, b;
  tendril::sensing::chapter4_trajectory(a, b);
  const double L = robot.stage(robot.segment_stages()[1]).segment.length;
  const tendril::sensing::SyntheticContact contact{1, 2.4, 3.0 * L / 7.0};
  const tendril::sensing::SyntheticRun run = tendril::sensing::synthetic_run(robot, a, b, 5.0, 125.0, {&contact, 1}, nullptr);
  tendril::sensing::CollisionLog log;
  log.t = run.t;
  log.psi = run.psi;
  for (size_t i = 0; i < run.t.size(); ++i) {
    log.base.push_back(run.base[i][0]);
    log.end.push_back(run.end[i]);
  }
  const std::string path = "/tmp/tendril_cli_test_models.csv";
  {
    std::ofstream out(path);
    tendril::sensing::write_collision_log(robot, log, out);
  }
  for (const std::string models : {"elastic,base,elastic", "base,elastic,base"}) {
    const Result r = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--json", "--exclude-free",
                                  "--contact-model", models});
    ASSERT_EQ(r.status, 0) << r.err;
    const Json j = parse_json(r);
    const Json& seg2 = j.at("segments").at(1);
    ASSERT_TRUE(seg2.at("contact").is_object()) << r.out;
    EXPECT_EQ(seg2.at("contact").at("model"), models == "elastic,base,elastic" ? "base" : "elastic") << models;
    EXPECT_EQ(seg2.at("contact").at("located_by"), "tracker") << "no load cells in the log";
    EXPECT_GE(seg2.at("contact").at("disk").get<int>(), 1) << models;
  }
  // --scenario runs a scenario's online detector: a file whose sensing.collision gives segment 2
  // the base model, and d0 left out.
  const std::string scenario = "/tmp/tendril_cli_test_models.yaml";
  {
    std::ofstream out(scenario);
    out << "name: analyze-models\nrobot: bajo3seg\nsensing:\n  collision:\n    enabled: true\n"
           "    detectors: smd\n    contact_model: [elastic, base, elastic]\n    contact_exclude_free: true\n";
  }
  Result r = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--json", "--scenario", scenario});
  ASSERT_EQ(r.status, 0) << r.err;
  const Json js = parse_json(r);
  const Json& s2 = js.at("segments").at(1);
  ASSERT_TRUE(s2.at("contact").is_object()) << r.out;
  EXPECT_EQ(s2.at("contact").at("model"), "base");
  EXPECT_GE(s2.at("contact").at("disk").get<int>(), 1);
  // A scenario that runs the load cells needs them in the log; one for another robot is refused;
  // the detector flags do not combine with it.
  r = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--scenario", "collision-seg2"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--scenario"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("load-cell"), std::string::npos) << r.err;
  r = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--scenario", "force-step"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("probe1seg"), std::string::npos) << r.err;
  r = run_tendril({"analyze", "collision", "bajo3seg", "--log", path, "--scenario", scenario, "--zeta", "0.1"});
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("--zeta"), std::string::npos) << r.err;
  std::remove(scenario.c_str());
  std::remove(path.c_str());
}

TEST(CliFk, UnknownRobotIsBadInputNamingIt) {
  const Result r = run_tendril({"fk", "no_such_robot_xyz", "--psi", "1,0"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("no_such_robot_xyz"), std::string::npos) << r.err;
}

TEST(CliFk, WrongLengthPsiIsBadInputNamingTheCount) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const tendril::VecX psi = robot.psi_home();
  const int n = robot.num_psi();
  const Result r = run_tendril({"fk", "bajo3seg", "--psi", psi_text(psi.head(n - 1))});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--psi"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("expected " + std::to_string(n)), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("got " + std::to_string(n - 1)), std::string::npos) << r.err;
}

TEST(CliFk, NonFiniteOrMalformedPsiIsBadInputNamingTheElement) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "abc", "1.0x", ""}) {
    std::vector<std::string> values(static_cast<size_t>(robot.num_psi()), "0");
    values[1] = bad;
    std::string text;
    for (size_t i = 0; i < values.size(); ++i) text += (i > 0 ? "," : "") + values[i];
    const Result r = run_tendril({"fk", "bajo3seg", "--psi", text});
    expect_input_error(r);
    EXPECT_NE(r.err.find("--psi"), std::string::npos) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("element 2"), std::string::npos) << bad << ": " << r.err;
  }
}

TEST(CliFk, PsiOutsideTheLimitsIsBadInputNamingTheCoordinate) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const int s = robot.segment_stages()[2];
  const int i = robot.stage(s).psi_offset;
  tendril::VecX psi = robot.psi_home();
  psi[i] = robot.psi_max()[i] + 0.01;  // bent past straight
  const Result r = run_tendril({"fk", "bajo3seg", "--psi", psi_text(psi)});
  expect_input_error(r);
  EXPECT_NE(r.err.find(robot.psi_names()[static_cast<size_t>(i)]), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("limits"), std::string::npos) << r.err;
  psi[i] = robot.psi_max()[i];  // the limit itself is allowed
  EXPECT_EQ(run_tendril({"fk", "bajo3seg", "--psi", psi_text(psi)}).status, 0);
}

TEST(CliFk, JsonHasTheInterfaceFieldsWithTheirSizes) {
  for (const std::string& name : tendril::model::builtin_robot_names()) {
    const tendril::model::Robot robot = tendril::model::builtin_robot(name);
    const size_t n = static_cast<size_t>(robot.num_psi());
    const size_t m = static_cast<size_t>(robot.num_q());
    const Json j = parse_json(
        run_tendril({"fk", name, "--psi", psi_text(bent_psi(robot)), "--samples", "7", "--json"}));
    EXPECT_EQ(j.at("robot"), name);
    EXPECT_EQ(j.at("psi").size(), n);
    EXPECT_EQ(j.at("q").size(), m);
    ASSERT_EQ(j.at("tip").at("p").size(), 3u);
    expect_matrix(j["tip"].at("R"), 3, 3, name + " tip.R");
    expect_matrix(j.at("J_task"), 6, n, name + " J_task");
    expect_matrix(j.at("J_joint"), m, n, name + " J_joint");
    ASSERT_EQ(j.at("frames").size(), static_cast<size_t>(robot.num_stages()));
    for (int i = 0; i < robot.num_stages(); ++i) {
      const Json& frame = j["frames"][static_cast<size_t>(i)];
      EXPECT_EQ(frame.at("name"), robot.stage(i).name + ".end");
      EXPECT_EQ(frame.at("p").size(), 3u);
      expect_matrix(frame.at("R"), 3, 3, name + " frame R");
    }
    // The tip is the last frame of the chain.
    EXPECT_EQ(j["frames"].back().at("p"), j["tip"]["p"]) << name;
    EXPECT_EQ(j["frames"].back().at("R"), j["tip"]["R"]) << name;
    // The centreline has every sample of every segment (7 per segment, consecutive segments
    // sharing a disk) and ends where the chain ends.
    const Json& shape = j.at("shape");
    expect_matrix(shape, shape.size(), 3, name + " shape");
    EXPECT_GE(shape.size(), 6u * static_cast<size_t>(robot.num_segments()) + 1u) << name;
    for (size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(shape.back()[k].get<double>(), j["frames"].back()["p"][k].get<double>(), 1e-12)
          << name;
    }
  }
}

TEST(CliFk, TipRotationIsOrthonormal) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const Json j =
      parse_json(run_tendril({"fk", "bajo3seg", "--psi", psi_text(bent_psi(robot)), "--json"}));
  const Json& R = j["tip"]["R"];
  for (size_t a = 0; a < 3; ++a) {
    for (size_t b = 0; b < 3; ++b) {
      double dot = 0.0;
      for (size_t k = 0; k < 3; ++k) dot += R[k][a].get<double>() * R[k][b].get<double>();
      EXPECT_NEAR(dot, a == b ? 1.0 : 0.0, 1e-12) << a << "," << b;
    }
  }
}

TEST(CliFk, JsonPsiRoundTripsEveryDouble) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  tendril::VecX psi = bent_psi(robot);
  psi[robot.stage(robot.segment_stages()[0]).psi_offset] = 1.2345678901234567;
  psi[robot.stage(robot.segment_stages()[0]).psi_offset + 1] = 0.1 + 0.2;  // not 0.3
  const Json j = parse_json(run_tendril({"fk", "bajo3seg", "--psi", psi_text(psi), "--json"}));
  for (Eigen::Index i = 0; i < psi.size(); ++i) {
    EXPECT_EQ(j["psi"][static_cast<size_t>(i)].get<double>(), psi[i]) << i;
  }
}

TEST(CliFk, DegreesGiveTheSamePoseAsRadians) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const tendril::VecX psi = bent_psi(robot);
  tendril::VecX psi_deg = psi;
  for (int s : robot.segment_stages()) {
    psi_deg.segment(robot.stage(s).psi_offset, 2) *= 180.0 / std::numbers::pi;
  }
  const Json rad = parse_json(run_tendril({"fk", "bajo3seg", "--psi", psi_text(psi), "--json"}));
  const Json deg =
      parse_json(run_tendril({"fk", "bajo3seg", "--psi", psi_text(psi_deg), "--deg", "--json"}));
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(deg["tip"]["p"][k].get<double>(), rad["tip"]["p"][k].get<double>(), 1e-15);
  }
  for (size_t i = 0; i < static_cast<size_t>(psi.size()); ++i) {
    EXPECT_NEAR(deg["psi"][i].get<double>(), rad["psi"][i].get<double>(), 1e-15) << i;
  }
}

TEST(CliFk, ContactAtTheSegmentBaseLeavesThePoseUnchanged) {
  // II.29-II.30 reduce to the unconstrained model at sigma = 0.
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const std::string seg = robot.stage(robot.segment_stages()[1]).name;
  const std::string psi = psi_text(bent_psi(robot));
  const Json free = parse_json(run_tendril({"fk", "bajo3seg", "--psi", psi, "--json"}));
  const Json contact =
      parse_json(run_tendril({"fk", "bajo3seg", "--psi", psi, "--contact", seg + ":0", "--json"}));
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_NEAR(contact["tip"]["p"][k].get<double>(), free["tip"]["p"][k].get<double>(), 1e-12);
  }
}

TEST(CliFk, BadContactIsBadInputNamingIt) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const std::string psi = psi_text(bent_psi(robot));
  const std::string seg = robot.stage(robot.segment_stages()[1]).name;
  for (const std::string& spec : {std::string("seg99:0.01"), seg + ":1.0", seg + ":-0.001",
                                  seg + ":abc", std::string("nocolon")}) {
    const Result r = run_tendril({"fk", "bajo3seg", "--psi", psi, "--contact", spec});
    expect_input_error(r);
    EXPECT_NE(r.err.find(spec), std::string::npos) << spec << ": " << r.err;
  }
}

TEST(CliFk, HumanOutputNamesEveryCoordinate) {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  const Result r = run_tendril({"fk", "bajo3seg", "--psi", psi_text(bent_psi(robot))});
  EXPECT_EQ(r.status, 0) << r.err;
  for (const std::string& name : robot.psi_names()) {
    EXPECT_NE(r.out.find(name), std::string::npos) << name;
  }
}

#if TENDRIL_HAS_BENCH
TEST(CliBench, FilterMatchingNothingIsBadInput) {
  const Result r = run_tendril({"bench", "--filter", "^no_such_benchmark$", "--json"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("--filter"), std::string::npos) << r.err;
}

TEST(CliBench, JsonReportsCpuCoresAndNamedBenchmarks) {
  const Json j =
      parse_json(run_tendril({"bench", "--min-time", "0.001", "--repetitions", "1", "--json"}));
  EXPECT_FALSE(j.at("cpu").get<std::string>().empty());
  EXPECT_GE(j.at("cores").get<int>(), 1);
  ASSERT_TRUE(j.at("benchmarks").is_array());
  for (const Json& b : j["benchmarks"]) {
    const std::string name = b.at("name").get<std::string>();
    // <layer>.<robot>.<what>
    EXPECT_EQ(std::count(name.begin(), name.end(), '.'), 2) << name;
    EXPECT_GT(b.at("median_ns").get<double>(), 0.0) << name;
    EXPECT_TRUE(b.contains("allocations_per_call")) << name;
  }
}
#endif

}  // namespace

// ---- tendril run / tendril scenarios ---------------------------------------------------------

namespace {

TEST(CliRun, ShortRunWritesTheRunFolderAndSummary) {
  const std::string dir = "/tmp/tendril_cli_test_run";
  std::system(("rm -rf " + dir).c_str());
  const Result r = run_tendril({"run", "free-motion", "--set", "duration=0.2", "--out", dir, "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  const Json summary = Json::parse(read_file(dir + "/summary.json"));
  EXPECT_EQ(summary["scenario"], "free-motion");
  EXPECT_EQ(summary["seed"], 1);
  EXPECT_TRUE(summary["metrics"].contains("tip.pos_error_mm.rms"));
  EXPECT_TRUE(summary["checks"].is_array());
  for (const char* f : {"/scenario.yaml", "/timeseries.csv", "/report.html"}) {
    EXPECT_FALSE(read_file(dir + f).empty()) << f;
  }
}

// Hybrid motion/force control from a scenario file (controller.type hybrid): the force signals
// in the time series, the force metrics and checks in summary.json, --strict passes.
TEST(CliRun, HybridForceStepWritesTheForceSignalsAndMetrics) {
  const std::string dir = "/tmp/tendril_cli_test_hybrid";
  std::system(("rm -rf " + dir).c_str());
  const Result r = run_tendril({"run", "force-step", "--out", dir, "--quiet", "--strict", "--no-report"});
  ASSERT_EQ(r.status, 0) << r.err;
  const Json summary = Json::parse(read_file(dir + "/summary.json"));
  EXPECT_EQ(summary["scenario"], "force-step");
  for (const char* m : {"force.sse_g", "force.rise_time_s", "force.overshoot", "force.contact_lost",
                        "force.estimate_error_g", "motion.tangent_error_mm.rms"}) {
    EXPECT_TRUE(summary["metrics"].contains(m)) << m;
  }
  const std::string csv = read_file(dir + "/timeseries.csv");
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* c : {"force.desired", "force.estimated", "force.true", "hybrid.engaged"}) {
    EXPECT_NE(header.find(c), std::string::npos) << c;
  }
  // A hybrid section with a bad value exits 2 naming the field.
  const Result bad = run_tendril({"run", "force-step", "--set", "controller.hybrid.contact.type=edge", "--quiet"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("controller.hybrid.contact.type"), std::string::npos) << bad.err;
}

TEST(CliRun, UnknownScenarioExitsTwoNamingIt) {
  const Result r = run_tendril({"run", "no-such-scenario", "--quiet"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no-such-scenario"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.rfind("tendril: error: ", 0), 0u) << r.err;
}

TEST(CliRun, BadScenarioLeavesNoRunFolder) {
  const std::string dir = "/tmp/tendril_cli_test_bad_run";
  std::system(("rm -rf " + dir + " " + dir + ".partial").c_str());
  const std::string bad = std::string(TENDRIL_SOURCE_DIR) + "/tests/app/bad_scenarios/negative_duration.yaml";
  const Result r = run_tendril({"run", bad, "--out", dir, "--quiet"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("duration"), std::string::npos) << r.err;
  EXPECT_TRUE(read_file(dir + "/summary.json").empty());
  EXPECT_NE(std::system(("test -e " + dir).c_str()), 0);
  EXPECT_NE(std::system(("test -e " + dir + ".partial").c_str()), 0);
}

TEST(CliRun, BadOverrideExitsTwo) {
  const Result r = run_tendril({"run", "free-motion", "--set", "duration=-1", "--quiet"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("duration"), std::string::npos) << r.err;
}

TEST(CliScenarios, JsonListsTheBuiltInScenarios) {
  const Result r = run_tendril({"scenarios", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(r.out);
  bool has_default = false;
  for (const Json& s : j["scenarios"]) has_default |= s["name"] == "default";
  EXPECT_TRUE(has_default);
}

TEST(CliExperiments, JsonListsTheIssueExperiments) {
  const Result r = run_tendril({"experiments", "--json"});
  ASSERT_EQ(r.status, 0) << r.err;
  const Json j = Json::parse(r.out);
  std::set<std::string> names;
  for (const Json& e : j.at("experiments")) {
    names.insert(e.at("name").get<std::string>());
    EXPECT_GE(e.at("default_trials").get<int>(), 1);
  }
  for (const char* n : {"collision-stats", "contact-estimation", "csc-phase-lag", "force-regulation",
                        "shape-estimation", "stiffness-imaging"}) {
    EXPECT_TRUE(names.count(n)) << n << " missing from tendril experiments";
  }
}

TEST(CliExperiment, UnknownNameIsBadInputListingTheKnownOnes) {
  const Result r = run_tendril({"experiment", "no-such-sweep"});
  expect_input_error(r);
  EXPECT_NE(r.err.find("unknown name 'no-such-sweep'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("collision-stats"), std::string::npos) << r.err;
}

TEST(CliExperiment, ZeroTrialsOrANegativeSeedIsBadInput) {
  expect_input_error(run_tendril({"experiment", "collision-stats", "--trials", "0"}));
  expect_input_error(run_tendril({"experiment", "collision-stats", "--seed", "-3"}));
}

}  // namespace

namespace {

TEST(CliRun, SameSeedGivesByteIdenticalRecordingsAndAnotherSeedChangesTheNoise) {
  auto run = [](const std::string& dir, const std::string& seed) {
    std::system(("rm -rf " + dir).c_str());
    const Result r = run_tendril({"run", "free-motion", "--set", "duration=0.3", "--seed", seed, "--out", dir,
                                  "--quiet", "--no-report"});
    EXPECT_EQ(r.status, 0) << r.err;
    return read_file(dir + "/timeseries.csv") + read_file(dir + "/summary.json");
  };
  const std::string a = run("/tmp/tendril_cli_det_a", "5");
  const std::string b = run("/tmp/tendril_cli_det_b", "5");
  const std::string c = run("/tmp/tendril_cli_det_c", "6");
  ASSERT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

}  // namespace
