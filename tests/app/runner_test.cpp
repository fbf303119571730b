#include "tendril/app/runner.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <iomanip>
#include <fstream>
#include <sstream>

#include <Eigen/Dense>

#include "tendril/app/loop.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/testing/alloc_counter.hpp"
#include "../support/null_simulation.hpp"

namespace tendril::app {
namespace {

namespace fs = std::filesystem;

// A test double of a robot: joints reach their setpoints at once, the shape is the model's at
// the configuration q(Psi) = q_cmd solves (optionally bent `gain` times as much as commanded,
// a robot that "does not bend as commanded"), trackers are exact. Tests only: product code
// runs the mechanics-based plant.
class FakeSimulation final : public Simulation, public hal::RobotInterface {
 public:
  explicit FakeSimulation(const model::Robot& robot, double gain = 1.0)
      : robot_(robot), ws_(robot), gain_(gain), psi_(robot.psi_home()), q_(VecX::Zero(robot.num_q())) {
    declare_joints(robot.q_names());
    declare_tracker("tracker.base", false);
    for (int s : robot.segment_stages()) declare_tracker("tracker." + robot.stage(s).name, false);
    truth_psi_ = psi_;
  }

  hal::RobotInterface& robot() override { return *this; }
  void initialize(const Eigen::Ref<const VecX>& q) override {
    q_ = q;
    solve();
  }
  void schedule(double) override {}
  void step(double) override {}
  void truth(PlantTruth& out) const override {
    const int nseg = robot_.num_segments();
    out.X_W_segment_base.resize(static_cast<size_t>(nseg));
    out.X_W_segment_end.resize(static_cast<size_t>(nseg));
    out.centrelines.resize(static_cast<size_t>(nseg));
    for (int s = 0; s < nseg; ++s) {
      const int st = robot_.segment_stages()[static_cast<size_t>(s)];
      out.X_W_segment_base[static_cast<size_t>(s)] = kinematics::stage_base_frame(robot_, ws_, st);
      out.X_W_segment_end[static_cast<size_t>(s)] = ws_.X_0[static_cast<size_t>(st)];
      out.centrelines[static_cast<size_t>(s)].resize(2);
      out.centrelines[static_cast<size_t>(s)][0] = out.X_W_segment_base[static_cast<size_t>(s)].p;
      out.centrelines[static_cast<size_t>(s)][1] = out.X_W_segment_end[static_cast<size_t>(s)].p;
    }
    out.X_W_tip = ws_.tip;
    out.converged = true;
    out.residual = 0.0;
  }
  void read(double time, double) override {
    VecX pos(num_joints());
    for (int j = 0; j < num_joints(); ++j) mutable_state().set(joint_state_index(j), q_[j]);
    (void)pos;
    for (size_t k = 0; k < trackers().size(); ++k) {
      const Pose X = k == 0 ? robot_.X_WB() : ws_.X_0[static_cast<size_t>(robot_.segment_stages()[k - 1])];
      set_tracker_state(static_cast<int>(k), X, true, time);
    }
  }
  void write(double, double) override {
    if (fail_after_ >= 0 && ++writes_ > fail_after_) throw std::runtime_error("fake plant failed");
    position_commands(q_);
    solve();
  }
  int fail_after_ = -1;

 private:
  // psi such that q(psi) = q_, by Gauss-Newton from the last solution; then the bend scaled.
  void solve() {
    for (int it = 0; it < 20; ++it) {
      const VecX r = q_ - kinematics::inverse_position(robot_, ws_, psi_);
      if (r.norm() < 1e-14) break;
      const MatX& J = kinematics::joint_jacobian(robot_, ws_, psi_);
      psi_ += J.completeOrthogonalDecomposition().solve(r);
    }
    truth_psi_ = psi_;
    for (int s : robot_.segment_stages()) {
      const int j = robot_.stage(s).psi_offset;
      truth_psi_[j] = model::kTheta0 + gain_ * (psi_[j] - model::kTheta0);
    }
    kinematics::forward_kinematics(robot_, ws_, truth_psi_);
  }

  const model::Robot& robot_;
  mutable kinematics::Workspace ws_;
  double gain_;
  VecX psi_, truth_psi_, q_;
  int writes_ = 0;
};

Scenario quintic_scenario(const model::Robot& robot) {
  Scenario sc;
  sc.name = "test-quintic";
  sc.robot = robot.name();
  sc.text = "name: test-quintic\n";
  sc.duration = 1.0;
  sc.controller.compensation = false;
  sc.trajectory.type = "quintic";
  sc.trajectory.from = VecX(6);
  sc.trajectory.to = VecX(6);
  const double d = M_PI / 180.0;
  sc.trajectory.from << 72 * d, 0, 72 * d, 0, 72 * d, 45 * d;
  sc.trajectory.to << 45 * d, 45 * d, 45 * d, -45 * d, 45 * d, 45 * d;
  sc.trajectory.duration = 0.8;
  sc.checks.push_back({"tip error small", "tip.pos_error_mm.rms", "<=", 1e-6});
  return sc;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(Runner, ExactRobotFollowsTheQuinticAndWritesTheRunFolder) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  FakeSimulation sim(robot);
  const Scenario sc = quintic_scenario(robot);
  const fs::path dir = fs::temp_directory_path() / "tendril_runner_test_run";
  fs::remove_all(dir);
  RunOptions opt;
  opt.out_dir = dir;
  opt.quiet = true;
  const RunResult r = run_scenario(sc, robot, sim, opt);
  EXPECT_LT(r.metrics.at("tip.pos_error_mm.rms"), 1e-6);
  EXPECT_LT(r.metrics.at("rms_error_deg.joint.seg2.theta"), 1e-6);
  ASSERT_EQ(r.checks.size(), 1u);
  EXPECT_TRUE(r.checks[0].ok);
  for (const char* f : {"scenario.yaml", "timeseries.csv", "summary.json", "report.html"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
  const std::string csv = slurp(dir / "timeseries.csv");
  EXPECT_EQ(csv.substr(0, 18), "t,psi_des.seg1.the");
  // 1 s at 125 Hz: 125 rows plus t = 0, plus the header.
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 127);
}

TEST(Runner, SameScenarioGivesByteIdenticalRecordings) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const Scenario sc = quintic_scenario(robot);
  std::string a, b;
  for (std::string* out : {&a, &b}) {
    FakeSimulation sim(robot);
    const fs::path dir = fs::temp_directory_path() / "tendril_runner_test_det";
    RunOptions opt;
    opt.out_dir = dir;
    opt.quiet = true;
    opt.write_report = false;
    run_scenario(sc, robot, sim, opt);
    *out = slurp(dir / "timeseries.csv") + slurp(dir / "summary.json");
  }
  EXPECT_EQ(a, b);
}

TEST(Runner, ConfigurationSpaceControllerRemovesTheBendingDeficit) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  Scenario sc = quintic_scenario(robot);
  sc.duration = 3.0;
  RunOptions opt;
  opt.write_files = false;
  opt.quiet = true;
  FakeSimulation joint_sim(robot, 0.85);
  const RunResult joint = run_scenario(sc, robot, joint_sim, opt);
  sc.controller.type = "csc";
  sc.controller.csc_kp = 8.0;
  FakeSimulation csc_sim(robot, 0.85);
  const RunResult csc = run_scenario(sc, robot, csc_sim, opt);
  const double e_joint = joint.metrics.at("rms_error_deg.joint.seg1.theta");
  const double e_csc = csc.metrics.at("rms_error_deg.csc.seg1.theta");
  EXPECT_GT(e_joint, 1.0);
  EXPECT_LT(e_csc, e_joint / 3.0);
}

TEST(Runner, TelemanipulationReachesScriptedTargets) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  kinematics::Workspace ws(robot);
  Scenario sc;
  sc.name = "test-teleop";
  sc.robot = robot.name();
  sc.duration = 6.0;
  sc.controller.type = "teleop";
  sc.controller.compensation = false;
  sc.trajectory.type = "hold";
  sc.trajectory.from = VecX(6);
  const double d = M_PI / 180.0;
  sc.trajectory.from << 60 * d, 0, 60 * d, 90 * d, 60 * d, 0;
  const Pose X0 = kinematics::forward_kinematics(robot, ws, sc.trajectory.from);
  sc.master.type = "targets";
  sc.master.hold = 6.0;
  // A reachable target: the tip pose of a nearby configuration.
  VecX psi_target(6);
  psi_target << 55 * d, 10 * d, 65 * d, 80 * d, 57 * d, -8 * d;
  sc.master.targets = {kinematics::forward_kinematics(robot, ws, psi_target)};
  RunOptions opt;
  opt.write_files = false;
  opt.quiet = true;
  FakeSimulation sim(robot);
  const RunResult r = run_scenario(sc, robot, sim, opt);
  EXPECT_LE(r.metrics.at("teleop.pos_error_mm.final"), 0.5);
  EXPECT_LE(r.metrics.at("teleop.ori_error_deg.final"), 1.0);
  // The robot moved onto the target (several millimetres away from the start).
  PlantTruth truth;
  sim.truth(truth);
  EXPECT_LT((truth.X_W_tip.p - sc.master.targets[0].p).norm(), 0.5e-3);
  EXPECT_LT(math::rotation_angle(truth.X_W_tip.R.transpose() * sc.master.targets[0].R), 1.0 * d);
  EXPECT_GT((sc.master.targets[0].p - X0.p).norm(), 5e-3);
}

TEST(Runner, RecordedMasterMotionDrivesTheTip) {
  // A master CSV that moves the stylus, over 2 s, by the displacement and tool-frame rotation
  // that take the tip from its start pose to the pose of a nearby configuration (scale 1,
  // R_t = I): the slave tip must end on that pose.
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const double d = M_PI / 180.0;
  VecX psi0(6), psi1(6);
  psi0 << 60 * d, 0, 60 * d, 90 * d, 60 * d, 0;
  psi1 << 55 * d, 10 * d, 65 * d, 80 * d, 57 * d, -8 * d;
  kinematics::Workspace ws(robot);
  const Pose X0 = kinematics::forward_kinematics(robot, ws, psi0);
  const Pose X1 = kinematics::forward_kinematics(robot, ws, psi1);
  const Eigen::Quaterniond q1(Mat3(X0.R.transpose() * X1.R));
  const fs::path csv = fs::temp_directory_path() / "tendril_runner_master.csv";
  {
    std::ofstream f(csv);
    f << std::setprecision(17) << "t,x,y,z,qx,qy,qz,qw,clutch\n";
    for (int i = 0; i <= 40; ++i) {
      const double t = 0.05 * i, u = std::min(t / 2.0, 1.0);
      const Vec3 p = u * (X1.p - X0.p);
      const Eigen::Quaterniond q = Eigen::Quaterniond::Identity().slerp(u, q1);
      f << t << "," << p.x() << "," << p.y() << "," << p.z() << "," << q.x() << "," << q.y() << "," << q.z()
        << "," << q.w() << ",0\n";
    }
  }
  Scenario sc;
  sc.name = "test-master-csv";
  sc.robot = robot.name();
  sc.duration = 5.0;
  sc.controller.type = "teleop";
  sc.controller.compensation = false;
  sc.trajectory.from = psi0;
  sc.master.type = "csv";
  sc.master.file = csv.string();
  RunOptions opt;
  opt.write_files = false;
  opt.quiet = true;
  FakeSimulation sim(robot);
  const RunResult r = run_scenario(sc, robot, sim, opt);
  PlantTruth truth;
  sim.truth(truth);
  EXPECT_LT((truth.X_W_tip.p - X1.p).norm(), 0.5e-3);
  EXPECT_LT(math::rotation_angle(truth.X_W_tip.R.transpose() * X1.R), 1.0 * d);
  EXPECT_GT((X1.p - X0.p).norm(), 5e-3);
  EXPECT_LE(r.metrics.at("teleop.pos_error_mm.final"), 0.5);
}

TEST(Runner, AFailedRunLeavesNoRunFolder) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  FakeSimulation sim(robot);
  sim.fail_after_ = 100;
  const fs::path dir = fs::temp_directory_path() / "tendril_runner_test_fail";
  fs::remove_all(dir);
  RunOptions opt;
  opt.out_dir = dir;
  opt.quiet = true;
  EXPECT_THROW(run_scenario(quintic_scenario(robot), robot, sim, opt), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
}

TEST(Runner, RatesThatDoNotDivideTheJointRateAreRejected) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  FakeSimulation sim(robot);
  Scenario sc = quintic_scenario(robot);
  sc.rates.tracker = 300.0;
  EXPECT_THROW(Loop(sc, robot, sim), tendril::InputError);
}

TEST(Runner, TickAllocatesNothing) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  for (const char* controller : {"joint", "csc"}) {
    test::NullSimulation sim(robot);
    Scenario sc = quintic_scenario(robot);
    sc.controller.type = controller;
    sc.controller.compensation = true;
    Loop loop(sc, robot, sim);
    testing::AllocationScope scope;
    for (int k = 0; k < 200; ++k) loop.tick(k);
    EXPECT_EQ(scope.count(), 0u) << controller;
  }
}

TEST(Runner, TeleopTickAllocatesNothing) {
  const model::Robot robot = model::builtin_robot("turbt");
  test::NullSimulation sim(robot);
  Scenario sc;
  sc.name = "alloc-teleop";
  sc.robot = robot.name();
  sc.controller.type = "teleop";
  sc.controller.task = "prioritized";
  sc.controller.fixture = "resectoscope";
  sc.trajectory.from = robot.psi_home();
  sc.trajectory.from[robot.psi_index("seg1.theta")] = 1.0;
  sc.master.type = "targets";
  sc.master.targets = {Pose{Mat3::Identity(), Vec3(0.005, 0.0, 0.03)}};
  Loop loop(sc, robot, sim);
  testing::AllocationScope scope;
  for (int k = 0; k < 200; ++k) loop.tick(k);
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace tendril::app
