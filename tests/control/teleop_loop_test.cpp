// The telemanipulation pipeline closed on the kinematic model (Algorithm 2, redundancy
// resolution, resolved rates with limits, inverse position) on the bajo3seg preset: the
// controller's own convergence, without a plant.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "tendril/control/motion.hpp"
#include "tendril/control/redundancy.hpp"
#include "tendril/control/teleop.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::control {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct LoopResult {
  double pos_error = 0.0;        ///< final |p_des - p| [m]
  double ori_error = 0.0;        ///< final orientation error [rad]
  double max_joint_speed = 0.0;  ///< largest |q(Psi_k+1) - q(Psi_k)| / dt [m/s]
  double max_abs_delta = 0.0;    ///< largest |delta| of any segment over the run [rad]
  bool finite = true;
};

/// Runs Algorithm 2 -> resolver -> integrate_rates at 1 kHz from psi toward X_des for `seconds`.
LoopResult run_loop(const model::Robot& robot, VecX psi, const Pose& X_des, double seconds,
                    RedundancyOptions ro = {}, TwistProfileOptions tp = {}) {
  kinematics::Workspace ws(robot);
  RedundancyResolver resolver(robot, ro);
  RateLimits limits;
  const double dt = 1e-3;
  VecX psi_next(psi.size());
  VecX q_prev = kinematics::inverse_position(robot, ws, psi);
  LoopResult r;
  const int ticks = static_cast<int>(std::lround(seconds / dt));
  for (int k = 0; k < ticks; ++k) {
    const Pose X = kinematics::forward_kinematics(robot, ws, psi);
    const Mat6X& J = kinematics::task_jacobian(robot, ws);
    const Vec6 t = desired_twist(tracking_error(X_des, X, tp.five_dof), tp);
    const VecX& psi_dot = resolver.solve(psi, J, X.R, t);
    const MatX Jq = kinematics::joint_jacobian(robot, ws, psi);
    integrate_rates(robot, psi, psi_dot, Jq, dt, robot.psi_min(), robot.psi_max(), limits, psi_next);
    psi = psi_next;
    if (!psi.allFinite()) {
      r.finite = false;
      return r;
    }
    for (int st : robot.segment_stages()) {
      const int j = robot.stage(st).psi_offset;
      r.max_abs_delta = std::max(r.max_abs_delta, std::abs(psi[j + 1]));
    }
    const VecX& q = kinematics::inverse_position(robot, ws, psi);
    r.max_joint_speed = std::max(r.max_joint_speed, (q - q_prev).cwiseAbs().maxCoeff() / dt);
    q_prev = q;
  }
  const Pose X = kinematics::forward_kinematics(robot, ws, psi);
  const TrackingError e = tracking_error(X_des, X, false);
  r.pos_error = e.p_e.norm();
  r.ori_error = e.zeta;
  return r;
}

VecX deg(std::initializer_list<double> v) {
  VecX psi(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v) psi[i++] = x * kDeg;
  return psi;
}

// The case that stalled at 0.85 mm: a pure translation of the tip (orientation kept) from
// [60, 0, 60, 90, 60, 0] deg. The target is reachable (the robot is redundant in no direction
// here: 6 coordinates, 6 task rows), so Algorithm 2 must bring the error within eps_p.
TEST(TeleopLoop, PureTranslationReachesEpsP) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  kinematics::Workspace ws(robot);
  const VecX psi0 = deg({60, 0, 60, 90, 60, 0});
  const Pose X0 = kinematics::forward_kinematics(robot, ws, psi0);
  for (const Vec3& dp : {Vec3(0.005, 0, 0), Vec3(0, 0.005, 0), Vec3(0, 0, -0.005), Vec3(0.003, -0.003, 0.002)}) {
    Pose X_des = X0;
    X_des.p += dp;
    const LoopResult r = run_loop(robot, psi0, X_des, 4.0);
    ASSERT_TRUE(r.finite);
    EXPECT_LE(r.pos_error, 0.5e-3) << dp.transpose();
    EXPECT_LE(r.ori_error, 1.0 * kDeg) << dp.transpose();
  }
}

// Reachable targets: tip poses of nearby configurations, position and orientation together.
TEST(TeleopLoop, ReachablePosesAreReachedWithinEpsPAndEpsO) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  kinematics::Workspace ws(robot);
  const VecX psi0 = deg({60, 0, 60, 90, 60, 0});
  for (const VecX& psi1 : {deg({55, 10, 65, 80, 57, -8}), deg({66, -6, 52, 100, 64, 12}), deg({50, 5, 70, 95, 50, 0})}) {
    const Pose X_des = kinematics::forward_kinematics(robot, ws, psi1);
    const LoopResult r = run_loop(robot, psi0, X_des, 5.0);
    ASSERT_TRUE(r.finite);
    EXPECT_LE(r.pos_error, 0.5e-3) << psi1.transpose();
    EXPECT_LE(r.ori_error, 1.0 * kDeg) << psi1.transpose();
  }
}

// Through straight: segment 2 starts straight (theta = theta_0, delta undefined) and the target
// lies on a bent configuration; segment 1 passes its straight limit on the way to the other
// side. No NaN, and no actuator faster than the configured limit.
TEST(TeleopLoop, ThroughStraightConfigurationsNoNaNAndNoJointSpeedSpike) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  kinematics::Workspace ws(robot);
  const RateLimits limits;
  struct Case {
    VecX from, to;
  };
  for (const Case& c : {Case{deg({60, 0, 90, 0, 60, 0}), deg({60, 0, 80, 120, 60, 0})},
                        Case{deg({85, 0, 60, 0, 60, 0}), deg({82, 180, 60, 0, 60, 0})},
                        Case{deg({90, 0, 90, 0, 90, 0}), deg({80, 30, 85, 200, 80, -40})},
                        Case{deg({80, 20, 60, 0, 60, 0}), deg({90, 0, 60, 0, 60, 0})}}) {
    const Pose X_des = kinematics::forward_kinematics(robot, ws, c.to);
    const LoopResult r = run_loop(robot, c.from, X_des, 4.0);
    ASSERT_TRUE(r.finite) << c.to.transpose();
    EXPECT_LE(r.pos_error, 0.5e-3) << c.to.transpose();
    EXPECT_LE(r.ori_error, 1.0 * kDeg) << c.to.transpose();
    // A discrete step may exceed the linearised bound by the curvature of q(Psi) only.
    EXPECT_LE(r.max_joint_speed, limits.q_dot_max * 1.01) << c.to.transpose();
    // delta does not wind up while a segment is held at straight (crossing on successive ticks):
    // it never leaves the half-turn or the largest |delta| of the two end configurations.
    double delta_bound = M_PI;
    for (int j = 1; j < 6; j += 2) {
      delta_bound = std::max({delta_bound, std::abs(c.from[j]), std::abs(c.to[j])});
    }
    EXPECT_LE(r.max_abs_delta, delta_bound + 1e-9) << c.to.transpose();
  }
}

// A task that holds a segment at straight makes it cross on every tick (theta_0 - a with a rate
// that overshoots by a again): the shape and q stay put and delta must not wind up.
TEST(ResolvedRates, CrossingStraightOnEveryTickKeepsDeltaBoundedAndQContinuous) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  kinematics::Workspace ws(robot);
  VecX psi = deg({60, 30, 60, 0, 60, 0});
  psi[0] = model::kTheta0 - 1e-4;
  VecX psi_dot = VecX::Zero(6), psi_next(6);
  psi_dot[0] = 0.2;  // 2e-4 rad per 1 ms tick: across straight by 1e-4 every time
  const VecX q0 = kinematics::inverse_position(robot, ws, psi);
  int crossings = 0;
  for (int k = 0; k < 5000; ++k) {
    const MatX Jq = kinematics::joint_jacobian(robot, ws, psi);
    integrate_rates(robot, psi, psi_dot, Jq, 1e-3, robot.psi_min(), robot.psi_max(), RateLimits{}, psi_next);
    if (std::abs(psi_next[1] - psi[1]) > 1.0) ++crossings;
    psi = psi_next;
    ASSERT_LE(std::abs(psi[1]), M_PI + 1e-12) << k;
    ASSERT_LE(std::abs(psi[0] - model::kTheta0), 2e-4 + 1e-12) << k;
  }
  EXPECT_GT(crossings, 1000);
  EXPECT_LT((kinematics::inverse_position(robot, ws, psi) - q0).cwiseAbs().maxCoeff(), 1e-6);
}

}  // namespace
}  // namespace tendril::control
