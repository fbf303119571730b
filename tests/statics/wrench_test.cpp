// Intrinsic wrench estimation (V.15-V.20) and its observability.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "statics_test_util.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/wrench.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::test {
namespace {

using statics::StaticsWorkspace;

// Configurations bent by at least 0.05 rad in every segment.
VecX bent_psi(const model::Robot& robot, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  VecX psi = random_psi(robot, rng, 2);
  for (int s : robot.segment_stages()) {
    psi[robot.stage(s).psi_offset] = 0.05 + (model::kTheta0 - 0.1) * u(rng);
  }
  return psi;
}

// Components of w in the sensed directions (scaled coordinates).
VecX sensed_components(const statics::WrenchEstimate& e, const Vec6& w) {
  Vec6 ws = w;
  ws.tail<3>() /= e.length_scale;
  return e.directions.leftCols(e.sensed_rank).transpose() * ws;
}

TEST(WrenchEstimate, RecoversTipWrenchInSensedDirectionsFromNoiseFreeForces) {
  for (const char* name : {"probe1seg", "bajo3seg", "turbt", "irep"}) {
    const model::Robot robot = model::builtin_robot(name);
    StaticsWorkspace sws(robot);
    std::mt19937_64 rng(83);
    const VecX none(0);
    double worst = 0.0;
    for (int c = 0; c < 500; ++c) {
      const VecX psi = bent_psi(robot, rng);
      const Vec6 w = random_wrench(rng);
      const VecX tau = statics::actuation_forces(robot, sws, psi, w);
      const statics::WrenchEstimate& e = statics::estimate_wrench(robot, sws, psi, tau, none, {});
      ASSERT_GT(e.sensed_rank, 0);
      const VecX truth = sensed_components(e, w);
      const VecX est = sensed_components(e, e.w);
      Vec6 ws = w;
      ws.tail<3>() /= e.length_scale;
      worst = std::max(worst, (est - truth).norm() / ws.norm());
      // Without a prior nothing outside the sensed directions is invented.
      EXPECT_EQ(e.unresolved_count, 6 - e.sensed_rank);
      EXPECT_LE((sensed_components(e, e.w) - sensed_components(e, e.w_sensed)).norm(), 1e-12);
    }
    EXPECT_LE(worst, 1e-9) << name;
  }
}

TEST(WrenchEstimate, SingleSegmentSeesTwoDirectionsAndNotTheAxialForce) {
  // probe1seg: 3 load cells, 2 segment coordinates -> 2 sensed wrench directions; a pure tip
  // force along the (nearly straight) backbone axis is not sensed (V.3, [115]).
  const model::Robot robot = model::builtin_robot("probe1seg");
  StaticsWorkspace sws(robot);
  const VecX none(0);
  for (double theta_deg : {80.0, 60.0, 40.0}) {
    VecX psi(3);
    psi << 0.01, theta_deg * kPi / 180.0, 0.0;
    const VecX tau = statics::actuation_forces(robot, sws, psi, Vec6::Zero());
    const statics::WrenchEstimate& e = statics::estimate_wrench(robot, sws, psi, tau, none, {});
    EXPECT_EQ(e.sensed_rank, 2);
    EXPECT_EQ(e.force_sensed_rank, 2);
    for (bool s : e.axis_sensed) EXPECT_FALSE(s);
    const Vec3 unsensed = e.force_directions.col(2);
    const double Theta = model::kTheta0 - psi[1];
    // The unsensed force lies in the bending plane (x-z for delta = 0), tilted from z by less
    // than the bend angle.
    EXPECT_NEAR(unsensed.y(), 0.0, 1e-9);
    EXPECT_GT(std::abs(unsensed.z()), std::cos(Theta)) << theta_deg;
  }
}

TEST(WrenchEstimate, ContactPriorResolvesThePointContactWrench) {
  // A point contact with known tangent and normal: 2 sensed directions + 4 prior constraints
  // (no force off the contact plane, no moment) determine the whole wrench.
  const model::Robot robot = model::builtin_robot("probe1seg");
  StaticsWorkspace sws(robot);
  std::mt19937_64 rng(89);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const VecX none(0);
  for (int c = 0; c < 200; ++c) {
    const VecX psi = bent_psi(robot, rng);
    statics::ContactPrior prior;
    prior.active = true;
    prior.n_n = Vec3(1.0, 0.2 * u(rng), 0.1 * u(rng)).normalized();
    prior.n_t = prior.n_n.cross(Vec3(0.0, 0.0, 1.0)).normalized();
    Vec6 w = Vec6::Zero();
    w.head<3>() = 0.3 * u(rng) * prior.n_t + 0.5 * u(rng) * prior.n_n;
    const VecX tau = statics::actuation_forces(robot, sws, psi, w);
    const statics::WrenchEstimate& e = statics::estimate_wrench(robot, sws, psi, tau, none, prior);
    EXPECT_EQ(e.unresolved_count, 0);
    for (bool d : e.axis_determined) EXPECT_TRUE(d);
    EXPECT_LE((e.w - w).norm(), 1e-9 * std::max(w.norm(), 1e-3));
  }
}

TEST(WrenchEstimate, ReportsDirectionsThePriorCannotFix) {
  // A prior that only forbids moments leaves the force direction off the sensed plane open
  // on probe1seg: it must be reported, and its component left at zero.
  const model::Robot robot = model::builtin_robot("probe1seg");
  StaticsWorkspace sws(robot);
  VecX psi(3);
  psi << 0.01, 1.0, 0.4;
  statics::ContactPrior prior;
  prior.active = true;
  // Contact plane containing the unsensed force direction: S's force block is then blind to it.
  const VecX tau0 = statics::actuation_forces(robot, sws, psi, Vec6::Zero());
  const VecX none(0);
  const statics::WrenchEstimate& e0 = statics::estimate_wrench(robot, sws, psi, tau0, none, {});
  const Vec3 blind = e0.force_directions.col(2);
  prior.n_t = blind;
  prior.n_n = blind.cross(Vec3::UnitX()).normalized();
  const statics::WrenchEstimate& e = statics::estimate_wrench(robot, sws, psi, tau0, none, prior);
  EXPECT_EQ(e.unresolved_count, 1);
  Vec6 dir = e.unresolved.col(0);
  EXPECT_NEAR(std::abs(dir.head<3>().normalized().dot(blind)), 1.0, 1e-6);
}

TEST(WrenchEstimate, LoadCellNoiseErrorMatchesLinearPropagation) {
  // With 0.05 N of independent load-cell noise the estimate in the sensed directions is
  // unbiased and its error is the noise mapped linearly (V.15 is linear in tau).
  const model::Robot robot = model::builtin_robot("probe1seg");
  StaticsWorkspace sws(robot);
  const VecX none(0);
  const double sigma = 0.05;
  std::mt19937_64 rng(97);
  std::normal_distribution<double> noise(0.0, sigma);
  for (double theta_deg : {80.0, 60.0, 40.0}) {
    VecX psi(3);
    psi << 0.01, theta_deg * kPi / 180.0, 0.0;
    Vec6 w = Vec6::Zero();
    w[0] = 0.098;  // 10 g along x (Table of Ch. V)
    const VecX tau = statics::actuation_forces(robot, sws, psi, w);
    const statics::WrenchEstimate clean = statics::estimate_wrench(robot, sws, psi, tau, none, {});
    // Linear map from tau noise to the sensed force estimate, by columns.
    MatX M(3, robot.num_q());
    for (int a = 0; a < robot.num_q(); ++a) {
      VecX t = tau;
      t[a] += 1.0;
      M.col(a) = statics::estimate_wrench(robot, sws, psi, t, none, {}).w.head<3>() - clean.w.head<3>();
    }
    const double predicted_rms = sigma * M.rightCols(3).norm();  // load cells on the 3 backbones
    double sum2 = 0.0;
    Vec3 mean = Vec3::Zero();
    const int trials = 4000;
    for (int t = 0; t < trials; ++t) {
      VecX noisy = tau;
      for (int a = 1; a < robot.num_q(); ++a) noisy[a] += noise(rng);
      const Vec3 err = statics::estimate_wrench(robot, sws, psi, noisy, none, {}).w.head<3>() -
                       clean.w.head<3>();
      sum2 += err.squaredNorm();
      mean += err;
    }
    const double rms = std::sqrt(sum2 / trials);
    mean /= trials;
    EXPECT_NEAR(rms, predicted_rms, 0.05 * predicted_rms) << theta_deg;
    EXPECT_LE(mean.norm(), 4.0 * predicted_rms / std::sqrt(trials)) << theta_deg;
    std::printf("[ figure ] probe1seg theta=%.0f deg: force error RMS %.4f N with 0.05 N load-cell noise\n",
                theta_deg, rms);
    RecordProperty("force_error_rms_theta" + std::to_string(static_cast<int>(theta_deg)), std::to_string(rms));
  }
}

TEST(WrenchEstimate, AllocatesNothing) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  StaticsWorkspace sws(robot);
  VecX psi(3);
  psi << 0.01, 1.0, 0.4;
  const VecX tau = statics::actuation_forces(robot, sws, psi, Vec6::Zero());
  const VecX none(0);
  statics::ContactPrior prior;
  prior.active = true;
  testing::AllocationScope scope;
  statics::estimate_wrench(robot, sws, psi, tau, none, prior);
  statics::estimate_wrench(robot, sws, psi, tau, none, {});
  EXPECT_EQ(scope.count(), 0u);
}

TEST(WrenchEstimate, RejectsWrongSizes) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  StaticsWorkspace sws(robot);
  VecX psi(3);
  psi << 0.01, 1.0, 0.4;
  const VecX none(0);
  EXPECT_THROW(statics::estimate_wrench(robot, sws, psi, VecX::Zero(2), none, {}), InputError);
  EXPECT_THROW(statics::estimate_wrench(robot, sws, psi, VecX::Zero(4), VecX::Zero(3), {}), InputError);
  statics::WrenchEstimateOptions bad;
  bad.rank_tolerance = 0.0;
  EXPECT_THROW(statics::estimate_wrench(robot, sws, psi, VecX::Zero(4), none, {}, bad), InputError);
}

}  // namespace
}  // namespace tendril::test
