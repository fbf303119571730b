// Elastic energy, gradient and Hessian against central finite differences on every preset.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "statics_test_util.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/energy.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::test {
namespace {

using statics::StaticsWorkspace;

constexpr int kConfigs = 1000;
constexpr double kStep = 1e-6;
// Generalised forces below this [N m] are compared absolutely (near straight they vanish).
constexpr double kForceFloor = 1e-9;

TEST(ElasticEnergy, GradientMatchesCentralDifferencesOnEveryPresetNearStraightIncluded) {
  for (const model::Robot& robot : statics_robots()) {
    StaticsWorkspace sws(robot);
    std::mt19937_64 rng(31);
    double worst = 0.0;
    for (int c = 0; c < kConfigs; ++c) {
      const VecX psi = random_psi(robot, rng, c);
      const VecX grad = statics::energy_gradient_hessian(robot, sws, psi);
      VecX fd(robot.num_psi());
      for (int j = 0; j < robot.num_psi(); ++j) {
        VecX p = psi, m = psi;
        p[j] += kStep;
        m[j] -= kStep;
        fd[j] = (statics::elastic_energy(robot, sws, p) - statics::elastic_energy(robot, sws, m)) /
                (2.0 * kStep);
      }
      worst = std::max(worst, relative_error_vec(grad, fd, kForceFloor));
    }
    EXPECT_LE(worst, 1e-6) << robot.name();
  }
}

TEST(ElasticEnergy, HessianMatchesCentralDifferencesOfGradientOnEveryPreset) {
  for (const model::Robot& robot : statics_robots()) {
    StaticsWorkspace sws(robot);
    std::mt19937_64 rng(37);
    double worst = 0.0;
    for (int c = 0; c < kConfigs; ++c) {
      const VecX psi = random_psi(robot, rng, c);
      statics::energy_gradient_hessian(robot, sws, psi);
      const MatX H = sws.hessian_U;
      MatX fd(robot.num_psi(), robot.num_psi());
      for (int j = 0; j < robot.num_psi(); ++j) {
        VecX p = psi, m = psi;
        p[j] += kStep;
        m[j] -= kStep;
        const VecX gp = statics::energy_gradient_hessian(robot, sws, p);
        const VecX gm = statics::energy_gradient_hessian(robot, sws, m);
        fd.col(j) = (gp - gm) / (2.0 * kStep);
      }
      worst = std::max(worst, relative_error(H, fd, kForceFloor));
      EXPECT_LE((H - H.transpose()).norm(), 1e-15 * std::max(1.0, H.norm())) << robot.name();
    }
    EXPECT_LE(worst, 1e-6) << robot.name();
  }
}

TEST(ElasticEnergy, ZeroWithZeroGradientWhenStraight) {
  for (const model::Robot& robot : statics_robots()) {
    StaticsWorkspace sws(robot);
    VecX psi = robot.psi_home();
    for (int s : robot.segment_stages()) psi[robot.stage(s).psi_offset] = model::kTheta0;
    statics::energy_gradient_hessian(robot, sws, psi);
    EXPECT_EQ(sws.energy, 0.0) << robot.name();
    EXPECT_EQ(sws.grad_U.norm(), 0.0) << robot.name();
  }
}

TEST(ElasticEnergy, StraightBendingStiffnessIsSumOfBackboneEIOverLength) {
  // A straight segment bent slightly is a bundle of beams of length L: dM/dTheta = sum EI / L.
  const model::Robot robot = model::builtin_robot("bajo3seg");
  StaticsWorkspace sws(robot);
  statics::energy_gradient_hessian(robot, sws, robot.psi_home());
  for (size_t k = 0; k < robot.segment_stages().size(); ++k) {
    const int s = robot.segment_stages()[k];
    double EI = robot.stage(s).segment.primary.E * robot.stage(s).segment.primary.second_moment();
    for (const model::Backbone& bb : robot.backbones()) {
      for (int t : bb.through) {
        if (t == s && bb.local_index >= 0) {
          const model::Tube& tube = robot.stage(bb.stage).segment.secondary;
          EI += tube.E * tube.second_moment();
        }
      }
    }
    const int it = robot.stage(s).psi_offset;
    EXPECT_NEAR(sws.hessian_U(it, it), EI / robot.stage(s).segment.length, 1e-12 * EI)
        << robot.stage(s).name;
    EXPECT_EQ(sws.hessian_U(it + 1, it + 1), 0.0);  // bending plane free when straight
  }
  // Segment 1 carries its own 3 backbones and the 6 passing through to segments 2 and 3.
  EXPECT_EQ(sws.segments[0].backbones.size(), 9u);
  EXPECT_EQ(sws.segments[2].backbones.size(), 3u);
}

TEST(ElasticEnergy, NonSegmentCoordinatesCarryNoEnergy) {
  const model::Robot robot = synthetic_robot();
  StaticsWorkspace sws(robot);
  std::mt19937_64 rng(5);
  const VecX psi = random_psi(robot, rng, 3);
  statics::energy_gradient_hessian(robot, sws, psi);
  for (const model::Stage& st : robot.stages()) {
    if (st.type == model::StageType::kSegment) continue;
    for (int c = 0; c < st.psi_count; ++c) {
      EXPECT_EQ(sws.grad_U[st.psi_offset + c], 0.0) << st.name;
      EXPECT_EQ(sws.hessian_U.row(st.psi_offset + c).norm(), 0.0) << st.name;
    }
  }
}

TEST(ElasticEnergy, GradientAndHessianAllocateNothing) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  StaticsWorkspace sws(robot);
  std::mt19937_64 rng(7);
  const VecX psi = random_psi(robot, rng, 2);
  testing::AllocationScope scope;
  statics::energy_gradient_hessian(robot, sws, psi);
  EXPECT_EQ(scope.count(), 0u);
}

TEST(ElasticEnergy, RejectsBendBeyondBackboneLength) {
  // A bend so large that a backbone's length in the segment would vanish is outside the model.
  model::RobotDescription d;
  d.name = "stubby";
  model::Stage s;
  s.type = model::StageType::kSegment;
  s.name = "seg1";
  s.segment.length = 0.004;
  s.segment.pitch_radius = 0.003;
  s.segment.backbone_angles = {0.0, 2.0 * kPi / 3.0, 4.0 * kPi / 3.0};
  s.segment.primary = {0.0005, 0.0, 6.5e10, 2.44e10};
  s.segment.secondary = {0.0005, 0.0, 6.5e10, 2.44e10};
  s.segment.theta_min = -3.0;
  d.stages.push_back(s);
  const model::Robot robot(std::move(d));
  StaticsWorkspace sws(robot);
  VecX psi(2);
  psi << model::kTheta0 - 3.0, 0.0;  // Theta = -3: l = L - 3 r < 0 for the backbone at phi = 0
  EXPECT_THROW(statics::elastic_energy(robot, sws, psi), InputError);
}

}  // namespace
}  // namespace tendril::test
