#include "tendril/control/redundancy.hpp"

#include <gtest/gtest.h>

#include <random>

#include "../kinematics/kinematics_test_util.hpp"
#include "tendril/control/motion.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::control {
namespace {

using kinematics::Workspace;

struct Bent {
  model::Robot robot = test::synthetic_robot();
  Workspace ws{robot};
  VecX psi;
  explicit Bent(int i) {
    std::mt19937_64 rng(100 + i);
    psi = test::random_psi(robot, rng, 2 + i % 6);  // bent, away from straight
    kinematics::forward_kinematics(robot, ws, psi);
    kinematics::task_jacobian(robot, ws);
  }
};

RedundancyOptions options(TaskMode mode, double alpha, bool joint_limit_weights = false) {
  RedundancyOptions o;
  o.mode = mode;
  o.alpha = alpha;
  o.joint_limit_weights = joint_limit_weights;
  return o;
}

Vec6 random_twist(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Vec6 t;
  for (int i = 0; i < 6; ++i) t[i] = n(rng);
  t.head<3>() *= 0.005;
  t.tail<3>() *= 0.2;
  return t;
}

TEST(RedundancyResolution, RedundantRobotAchievesTheTwistAwayFromSingularities) {
  std::mt19937_64 rng(1);
  for (int i = 0; i < 50; ++i) {
    Bent s(i);
    RedundancyResolver rr(s.robot, options(TaskMode::kFull, 0.0));
    const Vec6 t = random_twist(rng);
    const VecX& psi_dot = rr.solve(s.psi, s.ws.J_task, s.ws.tip.R, t);
    const Vec6 achieved = s.ws.J_task * psi_dot;
    EXPECT_LT((achieved - t).norm() / t.norm(), 1e-6) << i;
  }
}

TEST(RedundancyResolution, NullSpaceRatesDoNotDisturbTheTask) {
  std::mt19937_64 rng(2);
  Bent s(3);
  RedundancyResolver rr(s.robot, options(TaskMode::kFull, 0.0));
  const Vec6 t = random_twist(rng);
  const VecX a = rr.solve(s.psi, s.ws.J_task, s.ws.tip.R, t);
  VecX psi_dot_0 = VecX::Ones(s.robot.num_psi()) * 0.3;
  const VecX b = rr.solve(s.psi, s.ws.J_task, s.ws.tip.R, t, nullptr, &psi_dot_0);
  EXPECT_GT((a - b).norm(), 1e-3);  // the secondary task moved the robot
  EXPECT_LT((s.ws.J_task * (a - b)).norm(), 1e-6);
}

TEST(RedundancyResolution, FiveDofModeIgnoresRollAboutTheToolAxis) {
  Bent s(4);
  RedundancyResolver rr(s.robot, options(TaskMode::kFiveDof, 0.0));
  Vec6 t = Vec6::Zero();
  t.tail<3>() = s.ws.tip.R.col(2) * 0.3;  // pure roll about the tool z axis
  EXPECT_LT(rr.solve(s.psi, s.ws.J_task, s.ws.tip.R, t).norm(), 1e-9);
}

TEST(RedundancyResolution, PrioritisedModeMeetsThePrimaryRowsExactly) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 20; ++i) {
    Bent s(i);
    RedundancyResolver rr(s.robot, options(TaskMode::kPrioritized, 0.0));
    const Vec6 t = random_twist(rng);
    const VecX& psi_dot = rr.solve(s.psi, s.ws.J_task, s.ws.tip.R, t);
    const Vec6 a = s.ws.J_task * psi_dot;
    const Mat3 RT = s.ws.tip.R.transpose();
    const Vec3 v_tool = RT * a.head<3>(), w_tool = RT * a.tail<3>();
    const Vec3 v_des = RT * t.head<3>(), w_des = RT * t.tail<3>();
    EXPECT_NEAR(v_tool.z(), v_des.z(), 1e-8);
    EXPECT_NEAR(w_tool.x(), w_des.x(), 1e-7);
    EXPECT_NEAR(w_tool.y(), w_des.y(), 1e-7);
  }
}

TEST(RedundancyResolution, FiniteAndBoundedThroughStraightConfigurations) {
  model::Robot robot = test::synthetic_robot();
  Workspace ws(robot);
  RedundancyResolver rr(robot, RedundancyOptions{});
  std::mt19937_64 rng(6);
  const Vec6 t = random_twist(rng);
  for (double Theta : {0.0, 1e-12, 1e-8, 1e-5, -1e-5, -1e-3}) {
    VecX psi = robot.psi_home();
    for (int sidx : robot.segment_stages()) psi[robot.stage(sidx).psi_offset] = model::kTheta0 + Theta;
    kinematics::forward_kinematics(robot, ws, psi);
    kinematics::task_jacobian(robot, ws);
    const VecX& psi_dot = rr.solve(psi, ws.J_task, ws.tip.R, t);
    ASSERT_TRUE(psi_dot.allFinite()) << Theta;
    EXPECT_LT(psi_dot.norm(), 1e3) << Theta;
    EXPECT_GT(rr.last_damping(), 1e-4);  // III.25 damping is on near straight
  }
}

TEST(VirtualFixture, ForbiddenDirectionMovesOnlyByTheAttraction) {
  std::mt19937_64 rng(7);
  Bent s(5);
  RedundancyResolver rr(s.robot, options(TaskMode::kFull, 0.0));
  FixtureCommand f = make_fixture_command(s.robot, 2);
  const int j = s.robot.psi_index("seg1.theta");
  f.active = true;
  f.k = 1;
  f.V_bar(j, 0) = 1.0;
  f.psi_dot_fix[j] = 0.05;
  const Vec6 t = random_twist(rng);
  const VecX& psi_dot = rr.solve(s.psi, s.ws.J_task, s.ws.tip.R, t, &f);
  EXPECT_NEAR(psi_dot[j], 0.05, 1e-12);
  // The robot has coordinates to spare, so the task is still met by the others.
  EXPECT_LT((s.ws.J_task * psi_dot - t).norm() / t.norm(), 1e-6);
}

TEST(RedundancyResolution, SolveAllocatesNothing) {
  std::mt19937_64 rng(8);
  Bent s(2);
  RedundancyResolver rr(s.robot, options(TaskMode::kPrioritized, 1e-3, true));
  FixtureCommand f = make_fixture_command(s.robot, 1);
  f.active = true;
  f.k = 1;
  f.V_bar(0, 0) = 1.0;
  const Vec6 t = random_twist(rng);
  VecX psi_dot_0 = VecX::Zero(s.robot.num_psi());
  testing::AllocationScope scope;
  for (int i = 0; i < 5; ++i) rr.solve(s.psi, s.ws.J_task, s.ws.tip.R, t, &f, &psi_dot_0);
  EXPECT_EQ(scope.count(), 0u);
}

TEST(ResolvedRates, ScalesUniformlyToTheActuatorSpeedLimit) {
  model::Robot robot = test::synthetic_robot();
  Workspace ws(robot);
  std::mt19937_64 rng(9);
  const VecX psi = test::random_psi(robot, rng, 3);
  const MatX Jq = kinematics::joint_jacobian(robot, ws, psi);
  VecX psi_dot = VecX::Ones(robot.num_psi()) * 2.0;
  VecX next;
  RateLimits lim{.q_dot_max = 0.005, .psi_dot_max = 10.0};
  const VecX lo = VecX::Constant(robot.num_psi(), -1e9), hi = VecX::Constant(robot.num_psi(), 1e9);
  const std::uint32_t st = integrate_rates(psi, psi_dot, Jq, 0.001, lo, hi, lim, next);
  EXPECT_TRUE(st & kRateScaled);
  const VecX step = (next - psi) / 0.001;
  EXPECT_LE((Jq * step).cwiseAbs().maxCoeff(), 0.005 * (1 + 1e-12));
  EXPECT_LT((step.normalized() - psi_dot.normalized()).norm(), 1e-9);  // direction kept
}

TEST(ResolvedRates, NonFiniteRatesAreRejectedAndPsiHeld) {
  VecX psi = VecX::Ones(3), psi_dot = VecX::Zero(3), next;
  psi_dot[1] = std::nan("");
  const MatX J = MatX::Identity(3, 3);
  const std::uint32_t st = integrate_rates(psi, psi_dot, J, 0.001, VecX::Zero(3), VecX::Constant(3, 2.0), {}, next);
  EXPECT_TRUE(st & kRateRejected);
  EXPECT_EQ(next, psi);
}

TEST(ResolvedRates, LimitsAreAlwaysEnforced) {
  VecX psi = VecX::Ones(2), psi_dot = VecX::Constant(2, 1.0), next;
  const std::uint32_t st = integrate_rates(psi, psi_dot, MatX::Zero(0, 2), 0.5, VecX::Zero(2),
                                           VecX::Constant(2, 1.2), {}, next);
  EXPECT_TRUE(st & kRateClamped);
  EXPECT_DOUBLE_EQ(next[0], 1.2);
}

TEST(ConfigurationSpaceController, RemovesAStaticBendingErrorOfThePlant) {
  // A plant that bends 10 % less than commanded plus an offset: Psi_meas = 0.9 Psi_cmd + b.
  model::Robot robot = test::synthetic_robot();
  ConfigurationSpaceController csc(robot, {.kp = 5.0});
  const VecX psi_d = robot.psi_home() + VecX::Constant(robot.num_psi(), -0.2);
  Eigen::Matrix<bool, Eigen::Dynamic, 1> measured = Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(robot.num_psi(), true);
  VecX cmd = psi_d;
  const double dt = 1.0 / 125.0;
  for (int k = 0; k < 125 * 5; ++k) {
    const VecX meas = 0.9 * cmd + VecX::Constant(robot.num_psi(), 0.01);
    cmd = csc.update(psi_d, VecX::Zero(robot.num_psi()), meas, measured, dt);
  }
  const VecX meas = 0.9 * cmd + VecX::Constant(robot.num_psi(), 0.01);
  EXPECT_LT((meas - psi_d).cwiseAbs().maxCoeff(), 1e-6);
}

}  // namespace
}  // namespace tendril::control
