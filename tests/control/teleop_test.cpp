#include "tendril/control/teleop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tendril/math/so3.hpp"

namespace tendril::control {
namespace {

constexpr double kDeg = M_PI / 180.0;

Pose random_pose(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  return Pose{math::exp_so3(Vec3(n(rng), n(rng), n(rng))), Vec3(n(rng), n(rng), n(rng)) * 0.01};
}

TEST(MasterMapping, EngagingDoesNotMoveTheDesiredPose) {
  std::mt19937_64 rng(1);
  MasterMapping map({.scale = 0.3, .R_0mb = math::rot_z(0.7), .R_t = math::rot_x(M_PI)});
  const Pose slave = random_pose(rng);
  MasterSample m{random_pose(rng), false};
  EXPECT_LT((map.update(m, slave).p - slave.p).norm(), 1e-15);
  m.clutch = true;
  const Pose& X = map.update(m, slave);
  EXPECT_LT((X.p - slave.p).norm(), 1e-15);
  EXPECT_LT((X.R - slave.R).norm(), 1e-14);
}

TEST(MasterMapping, PositionIsScaledAndRotatedIntoTheRobotBase) {
  MasterMappingOptions o;
  o.scale = 0.25;
  o.R_0mb = math::rot_z(M_PI / 2);
  MasterMapping map(o);
  const Pose slave{Mat3::Identity(), Vec3(0.01, 0.02, 0.03)};
  MasterSample m{Pose{}, true};
  map.update(m, slave);
  m.X_mb_stylus.p = Vec3(0.04, 0.0, 0.0);  // 4 cm along master x
  const Pose& X = map.update(m, slave);
  EXPECT_LT((X.p - (slave.p + Vec3(0.0, 0.01, 0.0))).norm(), 1e-15);  // 1 cm along robot y
}

TEST(MasterMapping, ToolFrameRotationFollowsTheStylusAxes) {
  // A stylus roll about its own z with R_t = I is a roll of the tool about its own z.
  MasterMapping map(MasterMappingOptions{});
  std::mt19937_64 rng(2);
  const Pose slave = random_pose(rng);
  MasterSample m{random_pose(rng), true};
  map.update(m, slave);
  m.X_mb_stylus.R = m.X_mb_stylus.R * math::rot_z(0.3);
  const Pose& X = map.update(m, slave);
  EXPECT_LT((X.R - slave.R * math::rot_z(0.3)).norm(), 1e-14);
}

TEST(MasterMapping, ReclutchingRegistersAgain) {
  MasterMapping map(MasterMappingOptions{});
  const Pose slave{Mat3::Identity(), Vec3(0, 0, 0.1)};
  MasterSample m{Pose{}, true};
  map.update(m, slave);
  m.X_mb_stylus.p = Vec3(0.01, 0, 0);
  map.update(m, slave);
  m.clutch = false;  // release, move the master back, engage again: no jump
  m.X_mb_stylus.p = Vec3(-0.05, 0, 0);
  map.update(m, slave);
  m.clutch = true;
  EXPECT_LT((map.update(m, slave).p - slave.p).norm(), 1e-15);
}

TEST(TrackingError, AngleAndAxisAreExactIncludingLargeRotations) {
  std::mt19937_64 rng(3);
  for (double angle : {1e-9, 1e-3, 0.5, 2.0, 3.1}) {
    const Pose cur = random_pose(rng);
    const Vec3 axis = Vec3(0.3, -0.5, 0.8).normalized();
    const Pose des{math::rot_axis(axis, angle) * cur.R, cur.p + Vec3(0.001, 0, 0)};
    const TrackingError e = tracking_error(des, cur, false);
    EXPECT_NEAR(e.zeta, angle, 1e-9);
    EXPECT_LT((e.axis - axis).norm(), 1e-6);
    EXPECT_LT((e.p_e - Vec3(0.001, 0, 0)).norm(), 1e-16);
  }
}

TEST(TrackingError, FiveDofIgnoresRollAboutTheToolAxis) {
  const Pose cur{math::rot_x(0.2), Vec3::Zero()};
  const Pose des{cur.R * math::rot_z(1.0), Vec3::Zero()};
  EXPECT_NEAR(tracking_error(des, cur, true).zeta, 0.0, 1e-12);
  EXPECT_NEAR(tracking_error(des, cur, false).zeta, 1.0, 1e-12);
}

TEST(DesiredTwist, SpeedProfileFollowsIII21) {
  TwistProfileOptions o;  // Table VI.1
  EXPECT_EQ(profile_speed(0.0004, o.eps_p, o.lambda_p, o.v_min, o.v_max), 0.0);
  EXPECT_NEAR(profile_speed(o.eps_p * 1.000001, o.eps_p, o.lambda_p, o.v_min, o.v_max), o.v_min, 1e-7);
  EXPECT_NEAR(profile_speed(o.eps_p * o.lambda_p, o.eps_p, o.lambda_p, o.v_min, o.v_max), o.v_max, 1e-15);
  EXPECT_EQ(profile_speed(1.0, o.eps_p, o.lambda_p, o.v_min, o.v_max), o.v_max);
  const double mid = profile_speed(2.0 * o.eps_p, o.eps_p, o.lambda_p, o.v_min, o.v_max);
  EXPECT_NEAR(mid, 0.5 * (o.v_min + o.v_max), 1e-15);  // linear ramp
}

TEST(DesiredTwist, PointsAlongTheErrorAndStopsWithinTolerance) {
  TwistProfileOptions o;
  TrackingError e;
  e.p_e = Vec3(0.0, 0.003, 0.004);
  e.zeta = 10 * kDeg;
  e.axis = Vec3::UnitX();
  const Vec6 t = desired_twist(e, o);
  EXPECT_NEAR(t.head<3>().norm(), o.v_max, 1e-15);
  EXPECT_LT((t.head<3>().normalized() - e.p_e.normalized()).norm(), 1e-15);
  EXPECT_NEAR(t[3], o.omega_max, 1e-15);
  e.p_e = Vec3(0.0001, 0, 0);
  e.zeta = 0.5 * kDeg;
  EXPECT_EQ(desired_twist(e, o).norm(), 0.0);
}

}  // namespace
}  // namespace tendril::control
