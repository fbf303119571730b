#include "tendril/sensing/smd.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "sensing_test_util.hpp"
#include "tendril/model/error.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::sensing {
namespace {

// Max of mu over the enabled samples of segment k within [t0, t1] (sample instants).
struct Range {
  double max = 0.0, min = 1e9;
  int n = 0;
};

Range mu_range(const SyntheticRun& run, int k, double t0, double t1, const SmdOptions& o = {}) {
  const model::Robot& robot = test::bajo3seg();
  SegmentSmd smd(robot.stage(robot.segment_stages()[static_cast<size_t>(k)]).segment.length, o);
  Range r;
  for (size_t i = 0; i < run.t.size(); ++i) {
    const SmdSample& s = smd.update(run.t[i], run.base[i][static_cast<size_t>(k)].inverse() *
                                                  run.end[i][static_cast<size_t>(k)],
                                    run.psi[i][2 * k], run.psi[i][2 * k + 1],
                                    run.psi_dot[i][2 * k], run.psi_dot[i][2 * k + 1]);
    if (!s.valid || !s.enabled || s.t < t0 || s.t > t1) continue;
    r.max = std::max(r.max, s.mu);
    r.min = std::min(r.min, s.mu);
    ++r.n;
  }
  return r;
}

TEST(ScrewMotionDeviation, IsZeroForFreeMotionOfTheModel) {
  const SyntheticRun run = test::chapter4_run({}, nullptr);
  for (int k = 0; k < 3; ++k) {
    const Range r = mu_range(run, k, 0.0, 10.0);
    EXPECT_GT(r.n, 400) << "segment " << k;  // detection is enabled over most of the motion
    EXPECT_LT(r.max, 1e-4) << "segment " << k;  // against steps of millimetres
  }
}

TEST(ScrewMotionDeviation, GrowsAfterAContactOnlyOnTheTouchedSegment) {
  for (int k = 0; k < 3; ++k) {
    const double L = test::bajo3seg().stage(test::bajo3seg().segment_stages()[static_cast<size_t>(k)]).segment.length;
    const SyntheticContact c{k, 2.5, 3.0 / 7.0 * L};
    const SyntheticRun run = test::chapter4_run({&c, 1}, nullptr);
    const double lag = SmdOptions{}.filter.lag_s();
    const Range before = mu_range(run, k, 0.0, 2.5 - lag);
    const Range after = mu_range(run, k, 2.5 + lag, 4.5);
    EXPECT_LT(before.max, 1e-4) << "segment " << k;
    EXPECT_GT(after.min, 2e-3) << "segment " << k;  // a jump of millimetres (Fig. IV.2)
    for (int j = 0; j < 3; ++j) {
      if (j != k) {
        EXPECT_LT(mu_range(run, j, 0.0, 10.0).max, 1e-4) << k << " " << j;
      }
    }
  }
}

TEST(ScrewMotionDeviation, AdaptiveThresholdRisesAsTheSpeedFalls) {
  // The propagated jitter scales as 1/|w|: slow motion must raise epsilon, not false alarms.
  const SyntheticRun run = test::chapter4_run({}, nullptr);
  SegmentSmd smd(0.05, SmdOptions{});
  double eps_slow = 0.0, eps_fast = 1e9, w_slow = 1e9, w_fast = 0.0;
  for (size_t i = 0; i < run.t.size(); ++i) {
    const SmdSample& s = smd.update(run.t[i], run.base[i][0].inverse() * run.end[i][0], run.psi[i][0],
                                    run.psi[i][1], run.psi_dot[i][0], run.psi_dot[i][1]);
    if (!s.enabled) continue;
    if (s.omega < w_slow) { w_slow = s.omega; eps_slow = s.epsilon; }
    if (s.omega > w_fast) { w_fast = s.omega; eps_fast = s.epsilon; }
  }
  ASSERT_GT(w_fast, 4.0 * w_slow);
  EXPECT_GT(eps_slow, 2.0 * eps_fast);
}

TEST(ScrewMotionDeviation, GateDefaultsToTheIV15BoundOfTheFilter) {
  SmdOptions o;
  const double eps_s = o.tracker.jitter_angle * std::sqrt(2.0 / 3.0);
  EXPECT_NEAR(o.zeta_used(), o.zeta_alpha * eps_s * o.filter.rate_hz * o.filter.slope_gain(), 1e-15);
  o.zeta = 0.1;
  EXPECT_EQ(o.zeta_used(), 0.1);
}

// First window-centre instant the gate is open for segment 0 when the end disk is read
// `lag` samples late (lag < 0: never moves, the first reading held).
double first_enabled(const SyntheticRun& run, int lag, double gate_wait_s) {
  SmdOptions o;
  o.gate_wait_s = gate_wait_s;
  SegmentSmd smd(test::bajo3seg().stage(test::bajo3seg().segment_stages()[0]).segment.length, o);
  for (size_t i = 0; i < run.t.size(); ++i) {
    const size_t j = lag < 0 ? 0 : (i >= static_cast<size_t>(lag) ? i - static_cast<size_t>(lag) : 0);
    const SmdSample& s = smd.update(run.t[i], run.base[j][0].inverse() * run.end[j][0], run.psi[i][0],
                                    run.psi[i][1], run.psi_dot[i][0], run.psi_dot[i][1]);
    if (s.valid && s.enabled) return s.t;
  }
  return -1.0;
}

TEST(ScrewMotionDeviation, TheGateWaitsForTheMeasuredMotionAtMostGateWaitS) {
  const SyntheticRun run = test::chapter4_run({}, nullptr);
  const double dt = 1.0 / 125.0;
  const double model_only = first_enabled(run, 0, 0.0);  // IV.15: the model's |w| alone
  ASSERT_GT(model_only, 0.0);
  // A segment that follows its command: the measured |w| passes zeta with the model's.
  EXPECT_NEAR(first_enabled(run, 0, 0.25), model_only, 2.0 * dt);
  // One that lags it by 0.16 s: the gate opens later, when the measured motion has begun.
  const double lagging = first_enabled(run, 20, 0.25);
  EXPECT_GT(lagging, model_only + 0.05);
  EXPECT_LE(lagging, model_only + 0.25 + 0.5 * dt);
  // One that does not move at all is tested from the first sample after the wait.
  for (const double wait : {0.1, 0.25}) {
    EXPECT_NEAR(first_enabled(run, -1, wait), model_only + std::ceil(wait / dt) * dt, 1e-6) << wait;
  }
}

TEST(ScrewMotionDeviation, UpdateDoesNotAllocate) {
  SyntheticTracker tracker{SyntheticTrackerOptions{}};
  const SyntheticRun run = test::chapter4_run({}, &tracker);
  SegmentSmd smd(0.049, SmdOptions{});
  std::vector<Pose> X;
  for (size_t i = 0; i < run.t.size(); ++i) X.push_back(run.base[i][1].inverse() * run.end[i][1]);
  testing::AllocationScope scope;
  for (size_t i = 0; i < run.t.size(); ++i) {
    smd.update(run.t[i], X[i], run.psi[i][2], run.psi[i][3], run.psi_dot[i][2], run.psi_dot[i][3]);
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(ScrewMotionDeviation, CusumSumsTheNormalisedDeviationAndRearmClearsIt) {
  // A segment held still while the command moves: mu_b / epsilon is large once the filter
  // window holds the held samples; S grows by min(ratio, 4) - k per enabled sample.
  const SyntheticRun run = test::chapter4_run({}, nullptr);
  SmdOptions o;
  o.window_q = 1000;  // IV.17 out of the way
  SegmentSmd smd(0.05, o);
  const Pose X_held = run.base[300][0].inverse() * run.end[300][0];
  double S = 0.0;
  bool detected = false;
  size_t at = 0;
  for (size_t i = 0; i < run.t.size() && !detected; ++i) {
    const Pose X = i < 300 ? Pose(run.base[i][0].inverse() * run.end[i][0]) : X_held;
    const SmdSample& s = smd.update(run.t[i], X, run.psi[i][0], run.psi[i][1], run.psi_dot[i][0], run.psi_dot[i][1]);
    if (s.valid && s.enabled && s.epsilon > 0.0) {
      S = std::max(0.0, S + std::min(s.mu_b / s.epsilon, 4.0) - o.cusum_drift);
      EXPECT_NEAR(s.cusum, S, 1e-9) << i;
    }
    detected = s.detected_now;
    at = i;
  }
  ASSERT_TRUE(detected);
  EXPECT_GE(S, o.cusum_limit);
  EXPECT_GT(at, 300u);
  EXPECT_LT(run.t[at] - run.t[300], 0.6);  // the lag of the filter and a few samples
  smd.rearm();
  EXPECT_EQ(smd.state().cusum, 0.0);
  EXPECT_FALSE(smd.state().detected);
}

TEST(ScrewMotionDeviation, DetectionRollsTheBaselineBackToTheDeviationsOnset) {
  // A slow contact: the end disk's reading drifts from the free motion by up to 4 mm over
  // 0.5 s, so the deviation rises through the band between cusum_drift * epsilon and epsilon
  // where b still adapts, until the detection. With baseline_rollback (default) b returns at
  // the detection to its value before the sample where S last left 0, and stays there through
  // the hold; without it b keeps the ramp's part. Before the detection both are the same.
  const SyntheticRun run = test::chapter4_run({}, nullptr);
  SmdOptions on_options, off_options;
  off_options.baseline_rollback = false;
  SegmentSmd on(0.05, on_options), off(0.05, off_options);
  auto reading = [&](size_t i) {
    Pose X = run.base[i][0].inverse() * run.end[i][0];
    if (i > 300) X.p += std::min(1.0, static_cast<double>(i - 300) / 60.0) * Vec3(0.004, 0.0, 0.0);
    return X;
  };
  std::map<long, Vec3> b_before;  // history sample number -> b before that sample's update
  bool detected = false;
  size_t at = 0;
  for (size_t i = 0; i < run.t.size() && !detected; ++i) {
    const Pose X = reading(i);
    b_before[on.state().samples] = on.state().baseline;
    const SmdSample& s = on.update(run.t[i], X, run.psi[i][0], run.psi[i][1], run.psi_dot[i][0], run.psi_dot[i][1]);
    off.update(run.t[i], X, run.psi[i][0], run.psi[i][1], run.psi_dot[i][0], run.psi_dot[i][1]);
    detected = s.detected_now;
    at = i;
    if (!detected) {
      EXPECT_LT((on.state().baseline - off.state().baseline).norm(), 1e-15) << i;
    }
  }
  ASSERT_TRUE(detected);
  ASSERT_TRUE(off.state().detected);
  EXPECT_GT(at, 300u);
  const long onset = on.state().cusum_start_index;
  ASSERT_TRUE(b_before.count(onset));
  EXPECT_LT((on.state().baseline - b_before[onset]).norm(), 1e-15);
  EXPECT_GT((off.state().baseline - on.state().baseline).norm(), 1e-6);  // the ramp's leak [m]
  const Vec3 b = on.state().baseline;
  for (size_t i = at + 1; i < at + 50 && i < run.t.size(); ++i) {  // frozen while latched
    on.update(run.t[i], reading(i), run.psi[i][0], run.psi[i][1], run.psi_dot[i][0], run.psi_dot[i][1]);
  }
  EXPECT_EQ(on.state().baseline, b);
  EXPECT_TRUE(on.state().detected);
}

// A contact that shifts the sensed ISA of segment 0 by d_mm along the base frame's z from
// sample 300 on, without a jump of the pose: from there the measured motion is the free one
// about an axis moved by d (X0 (D M D^-1), M the free motion since X0), as a contact moves the
// ISA where the constrained Jacobian takes over. The first sample an SMD with the given
// baseline_cusum_weight detects it (-1: never), and whether b held while S > 0.
struct IsaStep {
  long detected_at = -1;
  bool b_held_while_rising = true;
};

IsaStep isa_step(const SyntheticRun& run, double weight, double d_mm) {
  SmdOptions o;
  o.baseline_cusum_weight = weight;
  SegmentSmd smd(0.05, o);
  const size_t i0 = 300;
  const Pose X0 = run.base[i0][0].inverse() * run.end[i0][0];
  Pose D;
  D.p = Vec3(0.0, 0.0, d_mm * 1e-3);
  IsaStep out;
  Vec3 b_onset = Vec3::Zero();
  for (size_t i = 0; i < run.t.size(); ++i) {
    Pose X = run.base[i][0].inverse() * run.end[i][0];
    if (i > i0) X = X0 * (D * (X0.inverse() * X) * D.inverse());
    const double S_before = smd.state().cusum;
    if (S_before == 0.0) b_onset = smd.state().baseline;
    const SmdSample& s = smd.update(run.t[i], X, run.psi[i][0], run.psi[i][1], run.psi_dot[i][0], run.psi_dot[i][1]);
    if (s.detected_now) {
      out.detected_at = static_cast<long>(i);
      break;
    }
    if (S_before > 0.0 && s.cusum > 0.0 && (smd.state().baseline - b_onset).norm() > 0.0) {
      out.b_held_while_rising = false;
    }
  }
  return out;
}

TEST(ScrewMotionDeviation, ADeviationUnderEpsilonIsNotAbsorbedWhileTheCusumRises) {
  // A 7.5 mm shift of the ISA rises through the filter's ramp to 1.2-1.3 epsilon; b, adapting on
  // every sample below epsilon, takes in enough of it on the way that the CUSUM never reaches
  // its limit and IV.17's window never lasts Q samples (the plant's slowly loaded segment-1
  // contacts of the dual trials, docs/collision-experiments.md). With baseline_cusum_weight
  // < 1 the samples that keep S > 0 adapt b less, and S adds them up.
  const SyntheticRun run = test::chapter4_run({}, nullptr);
  const IsaStep absorbed = isa_step(run, 1.0, 7.5);
  const IsaStep reduced = isa_step(run, SmdOptions{}.baseline_cusum_weight, 7.5);
  const IsaStep frozen = isa_step(run, 0.0, 7.5);
  EXPECT_EQ(absorbed.detected_at, -1);
  EXPECT_GT(reduced.detected_at, 300);
  EXPECT_LT(reduced.detected_at, 300 + 125);  // within a second
  EXPECT_GT(frozen.detected_at, 300);
  EXPECT_LE(frozen.detected_at, reduced.detected_at);
  EXPECT_TRUE(frozen.b_held_while_rising);    // weight 0: b holds while S > 0
  EXPECT_FALSE(reduced.b_held_while_rising);  // a reduced weight still adapts it
  EXPECT_FALSE(absorbed.b_held_while_rising);
  // A larger shift is found by either rule within a sample or two.
  const IsaStep large = isa_step(run, 1.0, 12.0), large_reduced = isa_step(run, 0.35, 12.0);
  ASSERT_GT(large.detected_at, 300);
  EXPECT_LE(std::abs(large.detected_at - large_reduced.detected_at), 2);
}

TEST(SmdOptions, RejectsBadValuesNamingTheField) {
  std::string why;
  SmdOptions o;
  EXPECT_TRUE(o.is_valid(&why));
  o.zeta_alpha = 0.5;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("zeta_alpha"), std::string::npos);
  o = SmdOptions{};
  o.window_q = 0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("window_q"), std::string::npos);
  EXPECT_THROW(SegmentSmd(0.05, o), InputError);
  EXPECT_THROW(SegmentSmd(-1.0, SmdOptions{}), InputError);
  o = SmdOptions{};
  o.cusum_drift = 1.0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("cusum_drift"), std::string::npos);
  o = SmdOptions{};
  o.cusum_limit = -1.0;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("cusum_limit"), std::string::npos);
  o = SmdOptions{};
  o.gate_wait_s = std::nan("");
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("gate_wait_s"), std::string::npos);
  for (const double w : {-0.1, 1.5, std::nan("")}) {
    o = SmdOptions{};
    o.baseline_cusum_weight = w;
    EXPECT_FALSE(o.is_valid(&why)) << w;
    EXPECT_NE(why.find("baseline_cusum_weight"), std::string::npos) << w;
  }
}

}  // namespace
}  // namespace tendril::sensing
