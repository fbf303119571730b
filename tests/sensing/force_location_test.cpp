#include "tendril/sensing/force_location.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>
#include <string>

#include "sensing_test_util.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/workspace.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::sensing {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

VecX bent_psi() {
  VecX psi(6);
  psi << 60 * kDeg, 20 * kDeg, 55 * kDeg, -30 * kDeg, 50 * kDeg, 40 * kDeg;
  return psi;
}

double length(int k) {
  const model::Robot& r = test::bajo3seg();
  return r.stage(r.segment_stages()[static_cast<size_t>(k)]).segment.length;
}

// rho = 0 up to t_c, then the change d from t_c + 0.1 s, at 200 Hz, for 1 s.
void feed_step(ForceLocator& loc, const VecX& psi, const VecX& d, double t_c) {
  const VecX zero = VecX::Zero(psi.size());
  for (int i = 0; i <= 200; ++i) {
    const double t = i * 0.005;
    loc.update(t, psi, t < t_c + 0.1 ? zero : d);
  }
}

Vec3 point_W(const VecX& psi, int k, double sigma) {
  const model::Robot& r = test::bajo3seg();
  kinematics::Workspace ws(r);
  kinematics::forward_kinematics(r, ws, psi);
  const int stage = r.segment_stages()[static_cast<size_t>(k)];
  const model::Stage& st = r.stage(stage);
  const Pose X = kinematics::stage_base_frame(r, ws, stage) *
                 kinematics::segment_frame_at(st.segment.length, psi[st.psi_offset], psi[st.psi_offset + 1], sigma);
  return X.p;
}

TEST(ForceLocator, TheModelChangeIsTheLockedStiffnessResponseToThePointForce) {
  // (1) against its parts computed here independently: J_c by central differences of the
  // chain's point at sigma, dPsi = K_psi^-1 J_c^T F, d rho = J^T K_a J dPsi.
  const model::Robot& r = test::bajo3seg();
  const VecX psi = bent_psi();
  ForceLocator loc(r, {});
  const Vec3 F(0.3, -0.2, 0.1);
  for (int k = 1; k < 3; ++k) {
    const double sigma = 0.6 * length(k);
    MatX Jc(3, 6);
    for (int c = 0; c < 6; ++c) {
      VecX a = psi, b = psi;
      a[c] += 1e-6;
      b[c] -= 1e-6;
      Jc.col(c) = (point_W(a, k, sigma) - point_W(b, k, sigma)) / 2e-6;
    }
    statics::StaticsWorkspace sws(r);
    const MatX K = statics::configuration_stiffness(r, sws, psi, Vec6::Zero());
    kinematics::Workspace ws(r);
    const MatX J = kinematics::joint_jacobian(r, ws, psi);
    const VecX dpsi = K.ldlt().solve(Jc.transpose() * F);
    const VecX expected = J.transpose() * sws.K_a.asDiagonal() * J * dpsi;
    const VecX got = loc.predicted_change(k, sigma, F, psi);
    EXPECT_LT((got - expected).norm(), 1e-6 * expected.norm()) << "segment " << k + 1;
    // With rigid lines (G = I) the change would be J_c^T F: the lines' compliance matters.
    EXPECT_GT((Jc.transpose() * F - expected).norm(), 0.05 * expected.norm()) << "segment " << k + 1;
  }
}

TEST(ForceLocator, FindsTheArcLengthOfAModelledContactOnSegments2And3) {
  const model::Robot& r = test::bajo3seg();
  const VecX psi = bent_psi();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 1; k < 3; ++k) {
    for (double frac : {0.2, 0.45, 0.7, 0.95}) {
      ForceLocator loc(r, {});
      const double sigma = frac * length(k);
      const Vec3 F(0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng));
      const VecX d = loc.predicted_change(k, sigma, F, psi);
      feed_step(loc, psi, d, 0.4);
      ForceContactEstimate e;
      ASSERT_TRUE(loc.estimate(k, 0.4, e)) << "segment " << k + 1 << " at " << frac;
      EXPECT_NEAR(e.sigma, sigma, 1e-4) << "segment " << k + 1 << " at " << frac;
      EXPECT_GT(e.explained, 0.999);
      EXPECT_EQ(e.segment, k);
      // Read where the change first reaches change_level (a mean over average_s that takes in
      // the step), or at the latest sample when it never does: a part of d, and of F.
      const double part = e.change / d.norm();
      EXPECT_LE(part, 1.0 + 1e-12);
      EXPECT_GE(e.change, (1.0 - 1e-9) * std::min(d.norm(), loc.options().change_level));
      EXPECT_LT((e.force - part * F).norm(), 1e-3 * part * F.norm());
    }
  }
}

TEST(ForceLocator, TheUncertaintyIsCalibratedOnNoisyChanges) {
  // With n = 6 equations and 4 unknowns the residual has 2 degrees of freedom, so the error
  // over sigma_std follows Student's t with 2 dof: median |t| 0.82, P(|t| <= 3) = 0.90.
  const model::Robot& r = test::bajo3seg();
  const VecX psi = bent_psi();
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> ratio;
  int covered = 0, unlocated = 0;
  for (int trial = 0; trial < 40; ++trial) {
    ForceLocator loc(r, {});
    const int k = 1 + trial % 2;
    const double sigma = (0.3 + 0.015 * trial) * length(k);
    const VecX d0 = loc.predicted_change(k, sigma, Vec3(0.4, 0.3, -0.1), psi);
    VecX d = d0;
    for (Eigen::Index i = 0; i < d.size(); ++i) d[i] += 0.02 * d0.norm() * noise(rng);
    feed_step(loc, psi, d, 0.4);
    ForceContactEstimate e;
    if (!loc.estimate(k, 0.4, e)) {  // sigma_std over max_std_fraction L: said, not guessed
      EXPECT_GT(e.sigma_std, loc.options().max_std_fraction * length(k));
      ++unlocated;
      continue;
    }
    ASSERT_GT(e.sigma_std, 0.0);
    ratio.push_back(std::abs(e.sigma - sigma) / e.sigma_std);
    covered += ratio.back() <= 3.0;
  }
  EXPECT_LE(unlocated, 8);
  std::sort(ratio.begin(), ratio.end());
  const size_t m = ratio.size();
  const double median = 0.5 * (ratio[(m - 1) / 2] + ratio[m / 2]);
  EXPECT_GT(median, 0.4) << m << " located";
  EXPECT_LT(median, 1.6) << m << " located";
  EXPECT_GE(covered, static_cast<int>(0.8 * m)) << covered << " of " << m << " within 3 sigma_std";
  std::printf("force location, noisy changes: %d of 40 unlocated, median |error| / sigma_std %.2f, %d of %zu within 3\n",
              unlocated, median, covered, m);
}

TEST(ForceLocator, Segment1IsNotObservableAndAnEstimateNeedsTheHistory) {
  const model::Robot& r = test::bajo3seg();
  ForceLocator loc(r, {});
  EXPECT_FALSE(loc.observable(0));  // two coordinates: any sigma fits
  EXPECT_TRUE(loc.observable(1));
  EXPECT_TRUE(loc.observable(2));
  EXPECT_FALSE(loc.observable(3));
  const VecX psi = bent_psi();
  const VecX d = loc.predicted_change(1, 0.5 * length(1), Vec3(0.2, 0.1, 0.0), psi);
  feed_step(loc, psi, d, 0.4);
  ForceContactEstimate e;
  EXPECT_FALSE(loc.estimate(0, 0.4, e));
  EXPECT_FALSE(e.valid);
  EXPECT_FALSE(loc.estimate(1, 0.0, e)) << "the reference instant is before the first sample";
  EXPECT_FALSE(loc.estimate(1, 1.0, e)) << "no sample after the contact instant";
  // No change at all: nothing to locate.
  ForceLocator still(r, {});
  feed_step(still, psi, VecX::Zero(6), 0.4);
  EXPECT_FALSE(still.estimate(1, 0.4, e));
  // A change the model cannot explain (a segment-3 generalised force alone, with nothing on
  // the proximal coordinates, for a contact said to be on segment 2).
  ForceLocator odd(r, {});
  VecX bad = VecX::Zero(6);
  bad[5] = 0.01;
  feed_step(odd, psi, bad, 0.4);
  EXPECT_FALSE(odd.estimate(1, 0.4, e));
  EXPECT_LT(e.explained, 0.5);
}

TEST(ForceLocator, BadOptionsAndInputsAreErrorsThatNameThem) {
  const model::Robot& r = test::bajo3seg();
  auto message = [&](ForceLocationOptions o) {
    try {
      ForceLocator loc(r, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  ForceLocationOptions o;
  o.grid = 2;
  EXPECT_NE(message(o).find("force_location.grid"), std::string::npos);
  o = {};
  o.before_s = std::nan("");
  EXPECT_NE(message(o).find("force_location.before_s"), std::string::npos);
  o = {};
  o.min_explained = 1.0;
  EXPECT_NE(message(o).find("force_location.min_explained"), std::string::npos);
  o = {};
  o.identify_ratio = 0.0;
  EXPECT_NE(message(o).find("force_location.identify_ratio"), std::string::npos);
  o.identify_ratio = 1.5;
  EXPECT_NE(message(o).find("force_location.identify_ratio"), std::string::npos);
  o = {};
  o.history_s = 0.0;
  EXPECT_NE(message(o).find("force_location.history_s"), std::string::npos);
  o = {};
  o.change_level = -1.0;
  EXPECT_NE(message(o).find("force_location.change_level"), std::string::npos);
  o = {};
  o.max_std_fraction = 0.0;
  EXPECT_NE(message(o).find("force_location.max_std_fraction"), std::string::npos);
  ForceLocator loc(r, {});
  EXPECT_THROW(loc.update(0.0, VecX::Zero(5), VecX::Zero(6)), InputError);
  EXPECT_THROW(loc.predicted_change(3, 0.01, Vec3::UnitX(), bent_psi()), InputError);
  // A non-finite sample is not kept.
  VecX nan_rho = VecX::Zero(6);
  nan_rho[0] = std::nan("");
  loc.update(0.0, bent_psi(), nan_rho);
  EXPECT_EQ(loc.samples(), 0);
}

TEST(ForceLocator, StraightSegmentsAreNoSurprise) {
  // At the straight configuration delta moves nothing: K_psi is singular there, and segment 2's
  // delta row carries no force, so 3 rows are left for 4 unknowns and every sigma fits exactly.
  // The estimate must say so (no estimate), not pick a sigma with a tiny uncertainty.
  const model::Robot& r = test::bajo3seg();
  VecX psi = bent_psi();
  psi[2] = model::kTheta0;  // segment 2 straight
  for (const double scale : {1.0, 5.0 / 6.0}) {
    ForceLocator loc(r, {});
    const VecX d = scale * loc.predicted_change(1, 0.5 * length(1), Vec3(0.3, 0.2, 0.0), psi);
    ASSERT_TRUE(d.allFinite());
    feed_step(loc, psi, d, 0.4);
    ForceContactEstimate e;
    EXPECT_FALSE(loc.estimate(1, 0.4, e)) << "sigma " << e.sigma << " +- " << e.sigma_std;
    EXPECT_TRUE(std::isfinite(e.sigma) && std::isfinite(e.sigma_std));
    EXPECT_GT(e.sigma_std, loc.options().max_std_fraction * length(1));
  }
  // Segment 3 bent, with segment 2 straight: its points still move with 5 coordinates.
  ForceLocator loc(r, {});
  const double sigma = 0.5 * length(2);
  const VecX d = loc.predicted_change(2, sigma, Vec3(0.3, 0.2, 0.1), psi);
  feed_step(loc, psi, d, 0.4);
  ForceContactEstimate e;
  ASSERT_TRUE(loc.estimate(2, 0.4, e));
  EXPECT_NEAR(e.sigma, sigma, 1e-3);
}

TEST(ForceLocator, UpdatesAndEstimatesDoNotAllocate) {
  const model::Robot& r = test::bajo3seg();
  const VecX psi = bent_psi();
  ForceLocator loc(r, {});
  const VecX d = loc.predicted_change(2, 0.5 * length(2), Vec3(0.2, -0.1, 0.05), psi);
  const VecX zero = VecX::Zero(6);
  ForceContactEstimate e;
  {
    testing::AllocationScope scope;
    for (int i = 0; i <= 200; ++i) loc.update(i * 0.005, psi, i * 0.005 < 0.5 ? zero : d);
    loc.estimate(2, 0.4, e);
    EXPECT_EQ(scope.count(), 0);
  }
  EXPECT_TRUE(e.valid);
}

}  // namespace
}  // namespace tendril::sensing
