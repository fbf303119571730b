#include "tendril/kinematics/chain.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "kinematics_test_util.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::kinematics {
namespace {

using model::Robot;
using model::Stage;
using model::StageType;

// Central finite differences of the tip pose and of q(Psi) in every coordinate.
void finite_difference_jacobians(const Robot& robot, const VecX& psi, Mat6X& J_task_fd, MatX& J_joint_fd) {
  Workspace ws(robot);
  const double h = 1e-6;
  J_task_fd.resize(6, robot.num_psi());
  J_joint_fd.resize(robot.num_q(), robot.num_psi());
  const Mat3 R = forward_kinematics(robot, ws, psi).R;
  for (int j = 0; j < robot.num_psi(); ++j) {
    VecX pp = psi, pm = psi;
    pp[j] += h;
    pm[j] -= h;
    const Pose Xp = forward_kinematics(robot, ws, pp);
    const VecX qp = inverse_position(robot, ws, pp);
    const Pose Xm = forward_kinematics(robot, ws, pm);
    const VecX qm = inverse_position(robot, ws, pm);
    J_task_fd.block<3, 1>(0, j) = (Xp.p - Xm.p) / (2 * h);
    J_task_fd.block<3, 1>(3, j) = test::angular_rate(Xp.R, Xm.R, R, h);
    J_joint_fd.col(j) = (qp - qm) / (2 * h);
  }
}

void expect_jacobians_match(const Robot& robot, int samples, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Workspace ws(robot);
  Mat6X J_task_fd;
  MatX J_joint_fd;
  for (int i = 0; i < samples; ++i) {
    const VecX psi = test::random_psi(robot, rng, i);
    forward_kinematics(robot, ws, psi);
    const Mat6X J = task_jacobian(robot, ws);
    const MatX Jq = joint_jacobian(robot, ws, psi);
    finite_difference_jacobians(robot, psi, J_task_fd, J_joint_fd);
    ASSERT_TRUE(J.allFinite());
    EXPECT_LT(test::relative_error(J.topRows<3>(), J_task_fd.topRows<3>()), 1e-6)
        << robot.name() << " sample " << i << " psi " << psi.transpose();
    EXPECT_LT(test::relative_error(J.bottomRows<3>(), J_task_fd.bottomRows<3>()), 1e-6)
        << robot.name() << " sample " << i << " psi " << psi.transpose();
    EXPECT_LT(test::relative_error(Jq, J_joint_fd), 1e-6) << robot.name() << " sample " << i;
  }
}

TEST(ChainJacobian, TaskAndJointJacobiansMatchFiniteDifferencesOnEveryStageType) {
  expect_jacobians_match(test::synthetic_robot(), 1000, 42);
}

// A point carried by a stage's base frame: its Jacobian against central differences of the
// point through the chain, on every stage of the synthetic robot (all stage types).
TEST(ChainJacobian, BasePointJacobianMatchesFiniteDifferences) {
  const Robot robot = test::synthetic_robot();
  std::mt19937_64 rng(7);
  Workspace ws(robot);
  const Vec3 offset(0.004, -0.002, 0.003);  // the point in the base frame
  auto point = [&](const VecX& psi, int stage) {
    forward_kinematics(robot, ws, psi);
    const Pose& X = stage_base_frame(robot, ws, stage);
    return Vec3(X.transform(offset));
  };
  MatX J(3, robot.num_psi());
  for (int sample = 0; sample < 20; ++sample) {
    const VecX psi = test::random_psi(robot, rng, sample);
    for (int stage = 0; stage < robot.num_stages(); ++stage) {
      MatX J_fd = MatX::Zero(3, robot.num_psi());
      for (int c = 0; c < robot.num_psi(); ++c) {
        VecX a = psi, b = psi;
        a[c] += 1e-7;
        b[c] -= 1e-7;
        J_fd.col(c) = (point(a, stage) - point(b, stage)) / 2e-7;
      }
      const Vec3 p = point(psi, stage);
      base_point_jacobian(robot, ws, stage, p, J);
      EXPECT_LT((J - J_fd).norm(), 1e-6 * std::max(1.0, J_fd.norm())) << "stage " << stage << " sample " << sample;
    }
  }
  EXPECT_THROW(base_point_jacobian(robot, ws, robot.num_stages(), Vec3::Zero(), J), InputError);
  MatX wrong(3, robot.num_psi() + 1);
  EXPECT_THROW(base_point_jacobian(robot, ws, 0, Vec3::Zero(), wrong), InputError);
}

// Integrates p' = R e3, R' = R [u]x with RK4 along each segment (u of the constant-curvature
// arc), applies the rigid stages explicitly, and accumulates each backbone's path length from
// the integrated frames. Independent of the closed forms of segment.cpp except for u.
struct Integrated {
  Pose tip;
  std::vector<double> backbone_length_change;
};

Integrated integrate_chain(const Robot& robot, const VecX& psi, int steps) {
  Integrated out;
  out.backbone_length_change.assign(robot.backbones().size(), 0.0);
  Pose X = robot.X_WB();
  for (int i = 0; i < robot.num_stages(); ++i) {
    const Stage& st = robot.stage(i);
    const double* x = psi.data() + st.psi_offset;
    switch (st.type) {
      case StageType::kInsertion: X.p += X.R * (st.insertion.axis * x[0]); break;
      case StageType::kPlanar: X.p += X.R * Vec3(x[0], 0.0, x[1]); break;
      case StageType::kWristRoll: X.R = X.R * math::rot_z(x[0]); break;
      case StageType::kToolOffset: X = X * st.tool.X; break;
      case StageType::kSegment: {
        const double L = st.segment.length, h = L / steps;
        const Vec3 u = segment_curvature(L, x[0], x[1]);
        const Mat3 U = math::skew(u);
        // Simpson weights over the integrand |R (e3 + u x r_b)| of each crossing backbone.
        auto add_speeds = [&](const Mat3& R, double w) {
          for (size_t b = 0; b < robot.backbones().size(); ++b) {
            const model::Backbone& bb = robot.backbones()[b];
            if (std::find(bb.through.begin(), bb.through.end(), i) == bb.through.end()) continue;
            const Vec3 r(bb.radius * std::cos(bb.angle), bb.radius * std::sin(bb.angle), 0.0);
            out.backbone_length_change[b] += w * h / 3.0 * (R * (Vec3::UnitZ() + u.cross(r))).norm();
          }
        };
        for (size_t b = 0; b < robot.backbones().size(); ++b) {
          const auto& th = robot.backbones()[b].through;
          if (std::find(th.begin(), th.end(), i) != th.end()) out.backbone_length_change[b] -= L;
        }
        for (int k = 0; k < steps; ++k) {
          add_speeds(X.R, k == 0 ? 1.0 : (k % 2 ? 4.0 : 2.0));
          auto f = [&](const Mat3& R) { return Mat3(R * U); };
          const Mat3 k1 = f(X.R), k2 = f(X.R + 0.5 * h * k1), k3 = f(X.R + 0.5 * h * k2), k4 = f(X.R + h * k3);
          const Vec3 p1 = X.R.col(2), p2 = (X.R + 0.5 * h * k1).col(2), p3 = (X.R + 0.5 * h * k2).col(2),
                     p4 = (X.R + h * k3).col(2);
          X.p += h / 6.0 * (p1 + 2 * p2 + 2 * p3 + p4);
          X.R += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
        }
        add_speeds(X.R, 1.0);
        break;
      }
    }
  }
  out.tip = X;
  return out;
}

void expect_matches_integration(const Robot& robot, int samples, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  Workspace ws(robot);
  for (int i = 0; i < samples; ++i) {
    const VecX psi = test::random_psi(robot, rng, i);
    const Pose X = forward_kinematics(robot, ws, psi);
    const VecX& q = inverse_position(robot, ws, psi);
    const Integrated ref = integrate_chain(robot, psi, 400);  // even step count for Simpson
    EXPECT_LT((X.p - ref.tip.p).norm(), 1e-9) << robot.name() << " " << psi.transpose();
    EXPECT_LT((X.R - ref.tip.R).norm(), 1e-9) << robot.name();
    for (size_t b = 0; b < robot.backbones().size(); ++b) {
      const model::Backbone& bb = robot.backbones()[b];
      double expected = bb.sign * ref.backbone_length_change[b];
      const model::Actuator& a = robot.actuators()[static_cast<size_t>(bb.actuator)];
      if (a.kind == model::ActuatorKind::kWrist) {
        expected += robot.stage(a.stage).wrist.radius * psi[robot.stage(a.stage).psi_offset];
      }
      EXPECT_NEAR(q[bb.actuator], expected, 1e-9) << robot.name() << " backbone " << b;
    }
  }
}

TEST(ChainForwardKinematics, MatchesNumericalIntegrationOfTheBackboneCurve) {
  expect_matches_integration(test::synthetic_robot(), 200, 5);
}

TEST(ChainForwardKinematics, FramesComposeInChainOrder) {
  const Robot robot = test::synthetic_robot();
  Workspace ws(robot);
  std::mt19937_64 rng(3);
  const VecX psi = test::random_psi(robot, rng, 3);
  forward_kinematics(robot, ws, psi);
  Pose X = robot.X_WB();
  for (int i = 0; i < robot.num_stages(); ++i) {
    X = X * ws.X_local[static_cast<size_t>(i)];
    EXPECT_LT((X.p - ws.X_0[static_cast<size_t>(i)].p).norm(), 1e-15);
  }
  EXPECT_LT((X.p - ws.tip.p).norm(), 1e-15);
}

TEST(ChainInputs, RejectsWrongLengthAndNonFinitePsi) {
  const Robot robot = test::synthetic_robot();
  EXPECT_THROW(check_psi(robot, VecX::Zero(3)), InputError);
  VecX psi = robot.psi_home();
  psi[2] = std::nan("");
  try {
    check_psi(robot, psi);
    FAIL() << "NaN accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(robot.psi_names()[2]), std::string::npos) << e.what();
  }
}

TEST(ChainInputs, WorkspaceOfAnotherRobotIsRejected) {
  const Robot a = test::synthetic_robot(), b = test::synthetic_robot();
  Workspace ws(a);
  EXPECT_THROW(forward_kinematics(b, ws, b.psi_home()), std::logic_error);
}

TEST(ChainAllocations, TipAndJacobiansAllocateNothing) {
  const Robot robot = test::synthetic_robot();
  Workspace ws(robot);
  std::mt19937_64 rng(9);
  const VecX psi = test::random_psi(robot, rng, 2);
  testing::AllocationScope scope;
  for (int i = 0; i < 10; ++i) {
    forward_kinematics(robot, ws, psi);
    task_jacobian(robot, ws);
    joint_jacobian(robot, ws, psi);
    inverse_position(robot, ws, psi);
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(ChainJointSpace, CoupledOpposingBackbonesShareOneActuator) {
  const Robot robot = test::synthetic_robot();
  int coupled = 0;
  for (const model::Actuator& a : robot.actuators()) {
    if (a.backbones.size() == 2 && a.kind == model::ActuatorKind::kBackbone) ++coupled;
  }
  EXPECT_EQ(coupled, 2);                      // seg2: [1,3] and [2,4]
  EXPECT_EQ(robot.num_q(), 2 + 1 + 3 + 2 + 1);  // planar, insertion, seg1, seg2, wrist
}

}  // namespace
}  // namespace tendril::kinematics

namespace tendril::kinematics {
namespace {

TEST(ChainJacobian, EveryPresetMatchesFiniteDifferencesOver1000Configurations) {
  const std::vector<std::string> names = model::builtin_robot_names();
  ASSERT_GE(names.size(), 5u);
  std::uint64_t seed = 1000;
  for (const std::string& name : names) expect_jacobians_match(model::builtin_robot(name), 1000, seed++);
}

TEST(ChainForwardKinematics, EveryPresetMatchesNumericalIntegration) {
  std::uint64_t seed = 2000;
  for (const std::string& name : model::builtin_robot_names()) {
    expect_matches_integration(model::builtin_robot(name), 100, seed++);
  }
}

TEST(ChainAllocations, Bajo3segTipAndJacobiansAllocateNothing) {
  const Robot robot = model::builtin_robot("bajo3seg");
  Workspace ws(robot);
  VecX psi(robot.num_psi());
  psi << 1.2566, 0.0, 1.2566, 0.1, 1.2566, 0.7854;
  testing::AllocationScope scope;
  forward_kinematics(robot, ws, psi);
  task_jacobian(robot, ws);
  joint_jacobian(robot, ws, psi);
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace tendril::kinematics
