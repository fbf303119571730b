// The tip force's lever beyond constant curvature (statics::loaded_task_columns and
// WrenchEstimateOptions::shape_iterations; docs/statics.md "Tip load beyond constant curvature"):
// the arc's J_task at zero load, the columns against finite differences of the loaded tip, and
// the estimate against the Cosserat plant (sim, test only: src/statics does not use it).

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "statics_test_util.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/from_pose.hpp"
#include "tendril/model/error.hpp"
#include "tendril/sim/plant.hpp"
#include "tendril/statics/wrench.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::test {
namespace {

constexpr double kDeg = kPi / 180.0;

// The segment columns of J_task (the estimator's J~ before scaling).
MatX segment_columns(const model::Robot& robot, statics::StaticsWorkspace& sws, const VecX& psi) {
  kinematics::forward_kinematics(robot, sws.kin, psi);
  kinematics::task_jacobian(robot, sws.kin);
  int s = 0;
  for (const statics::SegmentEnergyModel& seg : sws.segments) s += seg.passive ? 0 : 2;
  MatX J(6, s);
  int c = 0;
  for (const statics::SegmentEnergyModel& seg : sws.segments) {
    if (seg.passive) continue;
    J.col(c++) = sws.kin.J_task.col(seg.theta_index);
    J.col(c++) = sws.kin.J_task.col(seg.theta_index + 1);
  }
  return J;
}

TEST(LoadedShape, ZeroLoadGivesTheArcsTaskJacobian) {
  for (const model::Robot& robot : statics_robots()) {
    statics::StaticsWorkspace sws(robot);
    std::mt19937_64 rng(7);
    for (int i = 0; i < 100; ++i) {
      const VecX psi = random_psi(robot, rng, i);
      const MatX J = segment_columns(robot, sws, psi);
      const MatX A = statics::loaded_task_columns(robot, sws, psi, Vec6::Zero(), 3, 16);
      EXPECT_LT(relative_error(A, J, 1e-9), 2e-6) << robot.name() << " config " << i;
      EXPECT_LT((sws.shape_tip.p - sws.kin.tip.p).norm(), 1e-12) << robot.name();
    }
  }
}

TEST(LoadedShape, ColumnsAreTheTipTwistOfAUniformCurvatureChange) {
  // On the loaded shape, column theta is d(tip)/d(eps) when every cell's curvature changes by
  // eps du/dtheta: checked against central differences of the tip, integrating the cells anew
  // here (the SE(3) exponential of each constant-curvature cell, 64 sub-steps per cell).
  const model::Robot robot = model::builtin_robot("probe1seg");
  statics::StaticsWorkspace sws(robot);
  VecX psi = robot.psi_home();
  psi[1] = 40.0 * kDeg;
  psi[2] = 0.3;
  Vec6 w = Vec6::Zero();
  w.head<3>() = Vec3(-0.1, 0.08, 0.03);  // 13 g, the loads
  const int cells = 8;
  const MatX A = statics::loaded_task_columns(robot, sws, psi, w, 4, cells);
  const statics::LoadedSegmentShape sh = sws.shape[0];
  const Pose base = sws.shape[0].node[0];
  const Pose after = sws.kin.X_local[2];  // the probe offset
  auto tip = [&](const Vec3& du, double eps) {
    Pose X = base;
    const double h = robot.stage(1).segment.length / cells / 64.0;
    for (int c = 0; c < cells; ++c) {
      const Vec3 u = sh.u[static_cast<size_t>(c)] + eps * du;
      for (int k = 0; k < 64; ++k) {
        // Rodrigues rotation and the arc's displacement for constant u over h.
        const Vec3 r = u * h;
        const double phi = r.norm();
        Mat3 K;
        K << 0.0, -r.z(), r.y(), r.z(), 0.0, -r.x(), -r.y(), r.x(), 0.0;
        const double a = std::sin(phi) / phi, b = (1.0 - std::cos(phi)) / (phi * phi),
                     cc = (phi - std::sin(phi)) / (phi * phi * phi);
        Pose step;
        step.R = Mat3::Identity() + a * K + b * K * K;
        step.p = h * (Vec3::UnitZ() + b * K.col(2) + cc * (K * K).col(2));
        X = X * step;
      }
    }
    return X * after;
  };
  const double eps = 1e-4;
  for (int j = 0; j < 2; ++j) {
    const Vec3 du = j == 0 ? sh.du_theta : sh.du_delta;
    const Pose Xp = tip(du, eps), Xm = tip(du, -eps);
    const Vec3 v = (Xp.p - Xm.p) / (2.0 * eps);
    const Vec3 om = angular_rate(Xp.R, Xm.R, tip(du, 0.0).R, eps);
    EXPECT_LT((A.col(j).head<3>() - v).norm(), 1e-6 * v.norm()) << "column " << j;
    EXPECT_LT((A.col(j).tail<3>() - om).norm(), 1e-6 * om.norm()) << "column " << j;
  }
  // The load bends the shape: the columns differ from the arc's by more than the tolerance.
  EXPECT_GT(relative_error(A, segment_columns(robot, sws, psi), 1e-9), 1e-3);
  // The fixed point converges geometrically: each pass moves the columns by less than a quarter
  // of the previous pass, and the fourth by less than 1 % of what the load did.
  const MatX A3 = statics::loaded_task_columns(robot, sws, psi, w, 3, cells);
  const MatX A5 = statics::loaded_task_columns(robot, sws, psi, w, 5, cells);
  const double load = relative_error(A, segment_columns(robot, sws, psi), 1e-9);
  EXPECT_LT(relative_error(A5, A, 1e-9), 0.25 * relative_error(A, A3, 1e-9));
  EXPECT_LT(relative_error(A5, A, 1e-9), 0.01 * load);
}

TEST(LoadedShape, BadInputIsRejectedAndTheEstimateAllocatesNothing) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  statics::StaticsWorkspace sws(robot);
  const VecX psi = robot.psi_home();
  EXPECT_THROW(statics::loaded_task_columns(robot, sws, psi, Vec6::Zero(), 3, 1), InputError);
  EXPECT_THROW(statics::loaded_task_columns(robot, sws, psi, Vec6::Zero(), 3, statics::kMaxShapeCells + 1), InputError);
  EXPECT_THROW(statics::loaded_task_columns(robot, sws, psi, Vec6::Zero(), -1, 8), InputError);
  EXPECT_THROW(statics::loaded_task_columns(robot, sws, VecX::Zero(2), Vec6::Zero(), 3, 8), InputError);
  Vec6 bad = Vec6::Zero();
  bad[0] = std::nan("");
  EXPECT_THROW(statics::loaded_task_columns(robot, sws, psi, bad, 3, 8), InputError);
  statics::WrenchEstimateOptions o;
  o.shape_iterations = -1;
  EXPECT_FALSE(o.is_valid(nullptr));
  o.shape_iterations = 2;
  o.shape_cells = 1;
  EXPECT_FALSE(o.is_valid(nullptr));
  o.shape_cells = 8;
  VecX p = psi;
  p[1] = 50.0 * kDeg;
  const VecX tau = statics::actuation_forces(robot, sws, p, (Vec6() << -0.1, 0, 0, 0, 0, 0).finished());
  statics::ContactPrior prior;
  prior.active = true;
  statics::estimate_wrench(robot, sws, p, tau, VecX(), prior, o);
  testing::AllocationScope scope;
  statics::estimate_wrench(robot, sws, p, tau, VecX(), prior, o);
  EXPECT_EQ(scope.count(), 0u);
}

// The Cosserat plant (sim, frictionless rigid lines) under a 15 g tip force at the probe,
// estimated from its robot-side tensions with the arc's lever and with the loaded shape's. In
// the plane of the bend (x) the end disk's pose gives the integral of the curvature the model
// needs (the backbones stretch under the load); out of it (y) the pose mixes in the twist, and
// the line lengths of the command give it.
TEST(LoadedShape, LeverOfTheLoadedShapeReducesTheErrorAgainstTheCosseratPlant) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  kinematics::Workspace ws(robot);
  statics::StaticsWorkspace sws(robot);
  const Mat3& R = robot.X_WB().R;
  for (const double th : {40.0, 60.0}) {
    for (int ax = 0; ax < 2; ++ax) {
      sim::PlantOptions po;
      po.statics = sim::StaticsOptions::ideal();
      sim::Plant plant(robot, po, 1);
      VecX psi = robot.psi_home();
      psi[0] = 0.01;
      psi[1] = th * kDeg;
      plant.set_position_commands(kinematics::inverse_position(robot, ws, psi));
      Vec3 f = Vec3::Zero();
      f[ax] = -0.147;
      for (int it = 0; it < 6; ++it) {  // the force at the probe: its moment about the end disk
        const sim::StaticsResult& eq = plant.equilibrium();
        Vec6 F = Vec6::Zero();
        if (it > 0) {
          F.head<3>() = R * f;
          F.tail<3>() = (eq.tip.p - eq.X_stage[1].p).cross(R * f);
        }
        plant.set_tip_wrench(F);
        for (int k = 0; k < 20; ++k) {
          plant.write(k * 1e-3, 1e-3);
          plant.step(1e-3);
        }
      }
      const sim::StaticsResult& eq = plant.equilibrium();
      ASSERT_TRUE(eq.converged);
      VecX pe = psi;
      if (ax == 0) pe[1] = kinematics::configuration_from_poses(eq.X_stage[0], eq.X_stage[1]).theta;
      VecX tau = VecX::Zero(robot.num_q());
      for (int a = 0; a < 3; ++a) tau[1 + a] = -eq.backbone_tension[a];
      statics::ContactPrior prior;
      prior.active = true;
      prior.n_n = ax == 0 ? Vec3::UnitX() : Vec3::UnitY();
      prior.n_t = ax == 0 ? Vec3::UnitY() : Vec3::UnitX();
      statics::WrenchEstimateOptions o;
      const double arc = (statics::estimate_wrench(robot, sws, pe, tau, VecX(), prior, o).w.head<3>() - f).norm();
      o.shape_iterations = 3;
      const double loaded = (statics::estimate_wrench(robot, sws, pe, tau, VecX(), prior, o).w.head<3>() - f).norm();
      EXPECT_LT(loaded, 0.6 * arc) << "theta " << th << " axis " << ax << ": arc " << arc / 9.80665e-3
                                   << " g, loaded " << loaded / 9.80665e-3 << " g";
      RecordProperty("error_g_theta" + std::to_string(static_cast<int>(th)) + (ax ? "_y" : "_x") + "_arc",
                     std::to_string(arc / 9.80665e-3));
      RecordProperty("error_g_theta" + std::to_string(static_cast<int>(th)) + (ax ? "_y" : "_x") + "_loaded",
                     std::to_string(loaded / 9.80665e-3));
    }
  }
}

}  // namespace
}  // namespace tendril::test
