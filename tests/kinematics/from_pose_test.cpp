#include "tendril/kinematics/from_pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kinematics_test_util.hpp"
#include "tendril/kinematics/segment.hpp"

namespace tendril::kinematics {
namespace {

using test::kPi;

double angle_diff(double a, double b) { return std::remainder(a - b, 2 * kPi); }

TEST(ConfigurationFromPose, RoundTripsAwayFromStraight) {
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 5000; ++i) {
    // |Theta| from 1e-6 up to pi/2, log-spread so the near-straight decades are covered.
    const double Theta = -std::pow(10.0, -6.0 + 6.2 * u(rng));
    const double theta = model::kTheta0 + std::max(Theta, -model::kTheta0);
    const double delta = -kPi + 2 * kPi * u(rng);
    const Pose X = segment_pose(0.05, theta, delta);
    const SegmentConfiguration c = configuration_from_rotation(X.R);
    EXPECT_TRUE(c.delta_defined);
    EXPECT_NEAR(c.theta, theta, 1e-10);
    EXPECT_NEAR(angle_diff(c.delta, delta), 0.0, 1e-10) << Theta;
    EXPECT_NEAR(c.gamma, 0.0, 1e-10);
  }
}

TEST(ConfigurationFromPose, StraightReportsDeltaZeroAndUndefined) {
  const SegmentConfiguration c = configuration_from_rotation(segment_pose(0.05, model::kTheta0, 0.7).R);
  EXPECT_FALSE(c.delta_defined);
  EXPECT_EQ(c.delta, 0.0);
  EXPECT_EQ(c.theta, model::kTheta0);
}

TEST(ConfigurationFromPose, RecoversAssemblyTwistIII12) {
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const double theta = 0.1 + 1.4 * u(rng), delta = -kPi + 2 * kPi * u(rng), gamma = -0.2 + 0.4 * u(rng);
    const Mat3 R = segment_pose(0.05, theta, delta).R * math::rot_z(gamma);
    const SegmentConfiguration c = configuration_from_rotation(R);
    EXPECT_NEAR(c.theta, theta, 1e-12);
    EXPECT_NEAR(angle_diff(c.delta, delta), 0.0, 1e-12);
    EXPECT_NEAR(c.gamma, gamma, 1e-12);
  }
}

TEST(ConfigurationFromPose, MeasuredPosesOfConsecutiveDisks) {
  const Pose X_MT = Pose{math::rot_x(0.5) * math::rot_z(-1.1), Vec3(0.1, 0.2, -0.3)};
  const Pose X_B = X_MT * Pose{math::rot_y(0.3), Vec3(0.01, 0, 0)};
  const Pose X_G = X_B * segment_pose(0.049, 0.8, -2.0);
  const SegmentConfiguration c = configuration_from_poses(X_B, X_G);
  EXPECT_NEAR(c.theta, 0.8, 1e-12);
  EXPECT_NEAR(angle_diff(c.delta, -2.0), 0.0, 1e-12);
}

}  // namespace
}  // namespace tendril::kinematics
