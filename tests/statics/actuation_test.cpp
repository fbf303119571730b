// Actuation forces (virtual work), their rate, compensation and configuration-space stiffness.

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "statics_test_util.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::test {
namespace {

using statics::StaticsWorkspace;

constexpr int kConfigs = 1000;

TEST(ActuationForces, VirtualWorkHoldsOnEveryPreset) {
  // J_joint^T tau + J_task^T w = grad U (II.39, V.30) on every row the actuators balance: all
  // but those of passive segments, which their environment holds. The actuated rows have full
  // rank, so every wrench is in the balanced directions.
  for (const model::Robot& robot : statics_robots()) {
    StaticsWorkspace sws(robot);
    std::mt19937_64 rng(41);
    int tested = 0;
    double worst = 0.0;
    for (int c = 0; c < kConfigs; ++c) {
      const VecX psi = random_psi(robot, rng, c);
      const Vec6 w = random_wrench(rng);
      const VecX tau = statics::actuation_forces(robot, sws, psi, w);
      if (sws.used_fallback) continue;
      ++tested;
      VecX lhs = sws.kin.J_joint.transpose() * tau + sws.kin.J_task.transpose() * w;
      VecX rhs = sws.grad_U;
      for (int s : robot.segment_stages()) {
        if (!robot.stage(s).segment.passive) continue;
        lhs.segment<2>(robot.stage(s).psi_offset).setZero();
        rhs.segment<2>(robot.stage(s).psi_offset).setZero();
      }
      const double scale = rhs.norm() + (sws.kin.J_task.transpose() * w).norm();
      worst = std::max(worst, (lhs - rhs).norm() / std::max(scale, 1e-300));
    }
    EXPECT_EQ(tested, kConfigs) << robot.name();
    EXPECT_LE(worst, 1e-9) << robot.name();
  }
}

TEST(ActuationForces, MinimumNormCarriesNoInternalLoad) {
  // With 3 backbones per 2 DoF the forces are fixed up to the null space of J_joint^T (all of
  // a segment's backbones pushed alike); the minimum-norm tau is orthogonal to it.
  const model::Robot robot = model::builtin_robot("bajo3seg");
  StaticsWorkspace sws(robot);
  std::mt19937_64 rng(43);
  for (int c = 0; c < 200; ++c) {
    // Bent configurations: at Theta = 0 tau is the continuous limit instead (ContinuousThroughStraight).
    const VecX psi = random_psi(robot, rng, 2 + (c % 6));
    const VecX tau = statics::actuation_forces(robot, sws, psi, random_wrench(rng));
    Eigen::JacobiSVD<MatX> svd(sws.kin.J_joint.transpose(), Eigen::ComputeFullV);
    const int r = static_cast<int>(svd.rank());
    const MatX null = svd.matrixV().rightCols(robot.num_q() - r);
    EXPECT_LE((null.transpose() * tau).norm(), 1e-9 * tau.norm());
  }
}

TEST(ActuationForces, ContinuousThroughStraight) {
  // Forces at Theta = 0 equal the limit from Theta = +-1e-7 (the delta row is divided by Theta).
  const model::Robot robot = model::builtin_robot("probe1seg");
  StaticsWorkspace sws(robot);
  Vec6 w;
  w << 0.1, -0.05, 0.02, 0.0, 0.0, 0.0;
  VecX psi(3);
  psi << 0.01, model::kTheta0, 0.7;
  const VecX tau0 = statics::actuation_forces(robot, sws, psi, w);
  EXPECT_TRUE(tau0.allFinite());
  psi[1] = model::kTheta0 - 1e-7;
  const VecX tau1 = statics::actuation_forces(robot, sws, psi, w);
  EXPECT_LE((tau1 - tau0).norm(), 1e-5 * tau0.norm());
  statics::actuation_force_jacobian(robot, sws, psi);
  EXPECT_TRUE(sws.J_tau_psi.allFinite());
  statics::configuration_stiffness(robot, sws, psi, w);
  EXPECT_TRUE(sws.K_psi.allFinite());
}

TEST(ActuationForces, CoupledPairGivesOneNetForce) {
  // IREP: two actuators per segment drive opposing pairs; virtual work holds with the net force.
  const model::Robot robot = model::builtin_robot("irep");
  EXPECT_EQ(robot.num_q(), robot.num_psi());
  StaticsWorkspace sws(robot);
  std::mt19937_64 rng(47);
  const VecX psi = random_psi(robot, rng, 3);
  const VecX tau = statics::actuation_forces(robot, sws, psi, Vec6::Zero());
  EXPECT_FALSE(sws.used_fallback);
  EXPECT_LE((sws.kin.J_joint.transpose() * tau - sws.grad_U).norm(), 1e-9 * sws.grad_U.norm());
}

TEST(ActuationForceJacobian, MatchesCentralDifferencesOnEveryPreset) {
  for (const model::Robot& robot : statics_robots()) {
    StaticsWorkspace sws(robot);
    std::mt19937_64 rng(53);
    double worst = 0.0;
    for (int c = 0; c < 300; ++c) {
      const VecX psi = random_psi(robot, rng, c);
      const MatX J = statics::actuation_force_jacobian(robot, sws, psi);
      MatX fd(robot.num_q(), robot.num_psi());
      const double h = 1e-6;
      for (int j = 0; j < robot.num_psi(); ++j) {
        VecX p = psi, m = psi;
        p[j] += h;
        m[j] -= h;
        const VecX tp = statics::actuation_forces(robot, sws, p, Vec6::Zero());
        const VecX tm = statics::actuation_forces(robot, sws, m, Vec6::Zero());
        fd.col(j) = (tp - tm) / (2.0 * h);
      }
      worst = std::max(worst, relative_error(J, fd, 1e-6));
    }
    EXPECT_LE(worst, 1e-6) << robot.name();
  }
}

TEST(Compensation, RateJacobianMatchesCentralDifferences) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  StaticsWorkspace sws(robot);
  statics::CompensationOptions opt;
  opt.eta = 1.2;
  std::mt19937_64 rng(59);
  const VecX none(0);
  for (int c = 0; c < 200; ++c) {
    const VecX psi = random_psi(robot, rng, c);
    const MatX J = statics::compensation_jacobian(robot, sws, psi, opt);
    MatX fd(robot.num_q(), robot.num_psi());
    const double h = 1e-6;
    for (int j = 0; j < robot.num_psi(); ++j) {
      VecX p = psi, m = psi;
      p[j] += h;
      m[j] -= h;
      const VecX ep = statics::compensation(robot, sws, p, Vec6::Zero(), none, opt);
      const VecX em = statics::compensation(robot, sws, m, Vec6::Zero(), none, opt);
      fd.col(j) = (ep - em) / (2.0 * h);
    }
    EXPECT_LE(relative_error(J, fd, 1e-12), 1e-6);
  }
}

TEST(Compensation, StretchesEachLineByItsForceOverItsStiffness) {
  // epsilon_a = tau_a (e^{2 mu phi} / k_c + 1 / k_b) + e^{2 mu phi} f_s / k_c (V.40-V.42, II.41).
  const model::Robot robot = model::builtin_robot("probe1seg");
  StaticsWorkspace sws(robot);
  VecX psi(3);
  psi << 0.01, 60.0 * kPi / 180.0, 0.3;
  statics::CompensationOptions opt;
  const VecX none(0);
  const VecX eps = statics::compensation(robot, sws, psi, Vec6::Zero(), none, opt);
  const model::Stage& seg = robot.stage(robot.stage_index("seg1"));
  const model::ActuationLine& line = seg.segment.line;
  const double capstan = std::exp(2.0 * line.mu * line.wrap_angle);
  const double k_c = line.E * line.area / line.length;
  const double k_b = seg.segment.secondary.E * seg.segment.secondary.area() / seg.segment.length;
  EXPECT_GT(capstan, 1.0);
  for (int a = seg.q_offset; a < seg.q_offset + seg.q_count; ++a) {
    const double expected = sws.tau[a] * (capstan / k_c + 1.0 / k_b) + capstan * line.preload / k_c;
    EXPECT_NEAR(eps[a], expected, 1e-12 * std::abs(expected));
  }
  EXPECT_EQ(eps[robot.psi_index("insertion")], 0.0);  // the insertion stage is rigid
  // Pushed backbones are lengthened by more, pulled ones by less.
  statics::CompensationOptions no_preload;
  no_preload.with_preload = false;
  const VecX eps0 = statics::compensation(robot, sws, psi, Vec6::Zero(), none, no_preload);
  for (int a = seg.q_offset; a < seg.q_offset + seg.q_count; ++a) {
    EXPECT_EQ(eps0[a] > 0.0, sws.tau[a] > 0.0);
  }
  opt.eta = -1.0;
  EXPECT_THROW(statics::compensation(robot, sws, psi, Vec6::Zero(), none, opt), InputError);
}

// Generalised force with the backbone actuators locked: tau follows -K_a (q(Psi) - q(Psi_0)).
VecX locked_generalized_force(const model::Robot& robot, StaticsWorkspace& sws, const VecX& psi,
                              const VecX& tau0, const VecX& q0) {
  statics::energy_gradient_hessian(robot, sws, psi);
  kinematics::joint_jacobian(robot, sws.kin, psi);
  const VecX q = kinematics::inverse_position(robot, sws.kin, psi);
  const VecX tau = tau0 - sws.K_a.cwiseProduct(q - q0);
  return sws.grad_U - sws.kin.J_joint.transpose() * tau;
}

TEST(ConfigurationStiffness, MatchesCentralDifferencesOfGeneralisedForce) {
  for (const model::Robot& robot : statics_robots()) {
    StaticsWorkspace sws(robot);
    std::mt19937_64 rng(61);
    double worst = 0.0;
    for (int c = 0; c < 300; ++c) {
      const VecX psi = random_psi(robot, rng, c);
      const Vec6 w = random_wrench(rng);
      const MatX K = statics::configuration_stiffness(robot, sws, psi, w);
      const VecX tau0 = sws.tau;
      const VecX q0 = kinematics::inverse_position(robot, sws.kin, psi);
      MatX fd(robot.num_psi(), robot.num_psi());
      const double h = 1e-6;
      for (int j = 0; j < robot.num_psi(); ++j) {
        VecX p = psi, m = psi;
        p[j] += h;
        m[j] -= h;
        fd.col(j) = (locked_generalized_force(robot, sws, p, tau0, q0) -
                     locked_generalized_force(robot, sws, m, tau0, q0)) / (2.0 * h);
      }
      worst = std::max(worst, relative_error(K, fd, 1e-9));
      EXPECT_LE((K - K.transpose()).norm(), 1e-12 * K.norm()) << robot.name();
    }
    EXPECT_LE(worst, 1e-5) << robot.name();
  }
}

TEST(ConfigurationStiffness, UnloadedSegmentsArePositiveDefinite) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  StaticsWorkspace sws(robot);
  std::mt19937_64 rng(67);
  for (int c = 0; c < 100; ++c) {
    const VecX psi = random_psi(robot, rng, 2 + (c % 6));
    statics::configuration_stiffness(robot, sws, psi, Vec6::Zero());
    for (int s : robot.segment_stages()) {
      const Mat2 K = statics::segment_stiffness(robot, sws, s);
      EXPECT_GT(K.determinant(), 0.0);
      EXPECT_GT(K(0, 0), 0.0);
    }
  }
  EXPECT_THROW(statics::segment_stiffness(robot, sws, -1), InputError);
}

TEST(JointForceDeviation, ZeroInFreeSpaceAndSeesTheContactForce) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  StaticsWorkspace sws(robot);
  std::mt19937_64 rng(71);
  for (int c = 0; c < 100; ++c) {
    const VecX psi = random_psi(robot, rng, 2 + (c % 6));
    const VecX tau_free = statics::actuation_forces(robot, sws, psi, Vec6::Zero());
    const Vec6 w = random_wrench(rng);
    const VecX tau_loaded = statics::actuation_forces(robot, sws, psi, w);
    const VecX f = sws.kin.J_task.transpose() * w;
    for (int s : robot.segment_stages()) {
      const int it = robot.stage(s).psi_offset;
      const double chi0 = statics::joint_force_deviation(robot, sws, psi, tau_free, s);
      EXPECT_LE(chi0, 1e-9 * (1.0 + tau_free.norm()));
      const double chi = statics::joint_force_deviation(robot, sws, psi, tau_loaded, s);
      EXPECT_NEAR(chi, f.segment<2>(it).norm(), 1e-9 * (1.0 + f.norm()));  // IV.2
    }
  }
}

TEST(JointForceDeviation, DetectabilityBoundIsTheResidualOfCalibratedFriction) {
  // IV.3-IV.5: true forces (1 - eps) tau_lc on a calibrated robot leave chi = eps ||J^T tau_lc||.
  const model::Robot robot = model::builtin_robot("bajo3seg");
  StaticsWorkspace sws(robot);
  std::mt19937_64 rng(73);
  for (int c = 0; c < 50; ++c) {
    const VecX psi = random_psi(robot, rng, 2 + (c % 6));
    const VecX tau_lc = statics::actuation_forces(robot, sws, psi, Vec6::Zero());
    const double eps = 0.05;
    for (int s : robot.segment_stages()) {
      const double chi = statics::joint_force_deviation(robot, sws, psi, (1.0 - eps) * tau_lc, s);
      const double bound = statics::detectability_bound(robot, sws, psi, tau_lc, eps, s);
      EXPECT_NEAR(chi, bound, 1e-9 * (1.0 + bound));
    }
  }
}

TEST(ActuationForces, GradientHessianTauAllocateNothing) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  StaticsWorkspace sws(robot);
  std::mt19937_64 rng(79);
  const VecX psi = random_psi(robot, rng, 4);
  const Vec6 w = random_wrench(rng);
  const VecX none(0);
  statics::CompensationOptions opt;
  testing::AllocationScope scope;
  statics::actuation_forces(robot, sws, psi, w);
  statics::actuation_force_jacobian(robot, sws, psi);
  statics::compensation(robot, sws, psi, w, none, opt);
  statics::compensation_jacobian(robot, sws, psi, opt);
  statics::configuration_stiffness(robot, sws, psi, w);
  EXPECT_EQ(scope.count(), 0u);
}

}  // namespace
}  // namespace tendril::test
