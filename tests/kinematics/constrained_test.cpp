#include "tendril/kinematics/constrained.hpp"

#include <gtest/gtest.h>

#include <random>

#include "kinematics_test_util.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"

namespace tendril::kinematics {
namespace {

using test::kPi;

TEST(ConstrainedKinematics, ReducesExactlyToTheFreeSegmentAtSigmaZero) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const double theta = model::kTheta0 * u(rng), delta = -kPi + 2 * kPi * u(rng);
    Pose X, Xc;
    Mat62 J, Jc;
    segment_pose_jacobian(0.05, theta, delta, X, J);
    constrained_pose_jacobian(0.05, 0.0, 0.3, 0.2, theta, delta, Xc, Jc);
    EXPECT_EQ((X.p - Xc.p).norm(), 0.0);
    EXPECT_EQ((X.R - Xc.R).norm(), 0.0);
    EXPECT_EQ((J - Jc).norm(), 0.0);
  }
}

TEST(ConstrainedKinematics, AtTheContactConfigurationThePoseIsTheFreeArc) {
  // Immediately after contact (theta = theta_c, delta = delta_c) nothing has moved yet.
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const double L = 0.05, sigma = L * u(rng);
    const double theta = model::kTheta0 * u(rng), delta = -kPi + 2 * kPi * u(rng);
    Pose X, Xc;
    Mat62 J, Jc;
    segment_pose_jacobian(L, theta, delta, X, J);
    constrained_pose_jacobian(L, sigma, theta, delta, theta, delta, Xc, Jc);
    EXPECT_LT((X.p - Xc.p).norm(), 1e-15);
    EXPECT_LT((X.R - Xc.R).norm(), 1e-14);
  }
}

TEST(ConstrainedKinematics, JacobianMatchesFiniteDifferencesWithTheContactFrameFixed) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double L = 0.049, h = 1e-6;
  for (int i = 0; i < 2000; ++i) {
    const double sigma = L * u(rng);
    const double theta_c = 0.2 + 1.3 * u(rng), delta_c = -kPi + 2 * kPi * u(rng);
    double theta = 1e-3 + (model::kTheta0 - 1e-3) * u(rng);
    // Near-straight remainder: theta such that beta_rem is ~0 or exactly 0.
    const double beta_sigma = (model::kTheta0 - theta_c) * sigma / L;
    if (i % 4 == 0) theta = model::kTheta0 - beta_sigma - 1e-7 * (2 * u(rng) - 1);
    if (i % 16 == 0) theta = model::kTheta0 - beta_sigma;
    const double delta = -kPi + 2 * kPi * u(rng);
    Pose X;
    Mat62 J;
    constrained_pose_jacobian(L, sigma, theta_c, delta_c, theta, delta, X, J);
    Mat62 J_fd;
    for (int c = 0; c < 2; ++c) {
      Pose Xp, Xm;
      Mat62 dummy;
      constrained_pose_jacobian(L, sigma, theta_c, delta_c, theta + (c == 0 ? h : 0), delta + (c == 1 ? h : 0), Xp, dummy);
      constrained_pose_jacobian(L, sigma, theta_c, delta_c, theta - (c == 0 ? h : 0), delta - (c == 1 ? h : 0), Xm, dummy);
      J_fd.block<3, 1>(0, c) = (Xp.p - Xm.p) / (2 * h);
      J_fd.block<3, 1>(3, c) = test::angular_rate(Xp.R, Xm.R, X.R, h);
    }
    ASSERT_TRUE(J.allFinite());
    EXPECT_LT(test::relative_error(J.topRows<3>(), J_fd.topRows<3>()), 1e-6) << i;
    EXPECT_LT(test::relative_error(J.bottomRows<3>(), J_fd.bottomRows<3>()), 1e-6) << i;
  }
}

TEST(ConstrainedKinematics, ProximalPortionStaysWhereTheContactLeftIt) {
  // The centreline up to sigma is the contact-time arc whatever the commanded configuration.
  const model::Robot robot = test::synthetic_robot();
  Workspace ws(robot);
  const int seg = robot.stage_index("seg1");
  const int t = robot.stage(seg).psi_offset;
  VecX psi = robot.psi_home();
  psi[t] = 1.0;
  psi[t + 1] = 0.3;
  set_contact(robot, ws, seg, 0.02, 1.0, 0.3);
  forward_kinematics(robot, ws, psi);
  std::vector<Vec3> before;
  centreline(robot, ws, 51, before);
  psi[t] = 0.6;
  psi[t + 1] = -0.4;
  forward_kinematics(robot, ws, psi);
  std::vector<Vec3> after;
  centreline(robot, ws, 51, after);
  ASSERT_EQ(before.size(), after.size());
  // Points of seg1 up to s = 0.02 (index offset: base, planar end, stem samples, insertion end).
  const size_t seg1_first = 1 + 1 + 50 + 1;  // base + planar + stem (50 samples) + insertion
  for (size_t k = seg1_first; k <= seg1_first + 19; ++k) {  // s = 0.001 ... 0.02
    EXPECT_LT((before[k] - after[k]).norm(), 1e-15) << k;
  }
  EXPECT_GT((before[seg1_first + 40] - after[seg1_first + 40]).norm(), 1e-4);
}

TEST(ConstrainedKinematics, JointJacobianMatchesFiniteDifferencesUnderContact) {
  const model::Robot robot = test::synthetic_robot();
  Workspace ws(robot);
  std::mt19937_64 rng(4);
  const int seg = robot.stage_index("seg1");
  for (int i = 0; i < 200; ++i) {
    const VecX psi = test::random_psi(robot, rng, i);
    set_contact(robot, ws, seg, 0.05 * (i % 10) / 10.0, 0.8, 0.1 * i);
    const MatX Jq = joint_jacobian(robot, ws, psi);
    MatX J_fd(robot.num_q(), robot.num_psi());
    for (int j = 0; j < robot.num_psi(); ++j) {
      VecX pp = psi, pm = psi;
      pp[j] += 1e-6;
      pm[j] -= 1e-6;
      const VecX qp = inverse_position(robot, ws, pp);
      const VecX qm = inverse_position(robot, ws, pm);
      J_fd.col(j) = (qp - qm) / 2e-6;
    }
    EXPECT_LT(test::relative_error(Jq, J_fd), 1e-6) << i;
  }
}

}  // namespace
}  // namespace tendril::kinematics
