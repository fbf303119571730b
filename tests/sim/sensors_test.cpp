// Sensor models (§3.1, §4.4 item 8): statistics of 10^4 simulated tracker samples against the
// configured bias and jitter; determinism; timing; 5-DoF; load cells.

#include "tendril/sim/sensors.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tendril/math/so3.hpp"

namespace tendril::sim {
namespace {

constexpr int kSamples = 10000;

TEST(EmTracker, JitterOfTenThousandSamplesAtOnePoseMatchesTheConfiguredNoise) {
  TrackerOptions o;
  EmTracker tracker(o, 42);
  Pose X;
  X.p = Vec3(0.02, -0.01, 0.1);
  X.R = math::rot_axis(Vec3(1, 2, 3).normalized(), 0.7);
  Vec3 dp, dr;
  tracker.bias().evaluate(X.p, dp, dr);
  const Mat3 R_biased = math::exp_so3(dr) * X.R;
  double sp = 0.0, sr = 0.0;
  Vec3 mean = Vec3::Zero();
  for (int i = 0; i < kSamples; ++i) {
    const Pose y = tracker.measure(X);
    const Vec3 e = y.p - (X.p + dp);
    mean += e;
    sp += e.squaredNorm();
    sr += math::log_so3(R_biased.transpose() * y.R).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(sp / kSamples), o.jitter_rms_position, 0.05 * o.jitter_rms_position);
  EXPECT_NEAR(std::sqrt(sr / kSamples), o.jitter_rms_angle, 0.05 * o.jitter_rms_angle);
  EXPECT_LT((mean / kSamples).norm(), 0.05 * o.jitter_rms_position);
}

TEST(EmTracker, BiasAndTotalErrorOverTheWorkspaceMatchTheConfiguredAccuracy) {
  TrackerOptions o;
  EmTracker tracker(o, 3);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double bp = 0.0, br = 0.0, tp = 0.0, tr = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    Pose X;
    for (int a = 0; a < 3; ++a) {
      X.p[a] = o.workspace_min[a] + (o.workspace_max[a] - o.workspace_min[a]) * u01(rng);
    }
    X.R = math::exp_so3(Vec3(u01(rng), u01(rng), u01(rng)) * 2.0);
    Vec3 dp, dr;
    tracker.bias().evaluate(X.p, dp, dr);
    bp += dp.squaredNorm();
    br += dr.squaredNorm();
    const Pose y = tracker.measure(X);
    tp += (y.p - X.p).squaredNorm();
    tr += math::log_so3(X.R.transpose() * y.R).squaredNorm();
  }
  EXPECT_NEAR(std::sqrt(bp / kSamples), o.bias_rms_position(), 0.05 * o.bias_rms_position());
  EXPECT_NEAR(std::sqrt(br / kSamples), o.bias_rms_angle(), 0.05 * o.bias_rms_angle());
  EXPECT_NEAR(std::sqrt(tp / kSamples), o.total_rms_position, 0.05 * o.total_rms_position);
  EXPECT_NEAR(std::sqrt(tr / kSamples), o.total_rms_angle, 0.05 * o.total_rms_angle);
}

TEST(EmTracker, BiasIsRepeatableAndSmooth) {
  TrackerOptions o;
  EmTracker a(o, 1), b(o, 2);  // same installation, different noise seeds
  Vec3 dpa, dra, dpb, drb, dpc, drc;
  const Vec3 p(0.01, 0.02, 0.05);
  a.bias().evaluate(p, dpa, dra);
  b.bias().evaluate(p, dpb, drb);
  EXPECT_EQ(dpa, dpb);
  a.bias().evaluate(p + Vec3(1e-4, 0, 0), dpc, drc);
  // 0.1 mm away the bias changes by a small fraction of its RMS (smooth field).
  EXPECT_LT((dpc - dpa).norm(), 0.01 * o.bias_rms_position());
}

TEST(EmTracker, SameSeedGivesBitIdenticalSamples) {
  TrackerOptions o;
  o.dropout_probability = 0.1;
  EmTracker a(o, 5), b(o, 5), c(o, 6);
  Pose X;
  X.p = Vec3(0, 0, 0.1);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    a.update(i * 1e-3, X);
    b.update(i * 1e-3, X);
    c.update(i * 1e-3, X);
    EXPECT_EQ(a.last().p, b.last().p);
    EXPECT_EQ(a.last().R, b.last().R);
    EXPECT_EQ(a.last_valid(), b.last_valid());
    differs = differs || a.last().p != c.last().p;
  }
  EXPECT_TRUE(differs);
}

TEST(EmTracker, SamplesAtTheRateAfterTheLatencyWithDropouts) {
  TrackerOptions o;
  o.latency = 0.016;
  o.dropout_probability = 0.2;
  EmTracker t(o, 11);
  Pose X;
  int released = 0, invalid = 0;
  for (int i = 0; i <= 10000; ++i) {
    const double time = i * 1e-3;
    if (t.update(time, X)) {
      ++released;
      EXPECT_NEAR(time - t.last_stamp(), o.latency, 1.01e-3);
      if (!t.last_valid()) ++invalid;
    }
  }
  EXPECT_NEAR(released, 10.0 * o.rate - 2, 2);  // 125 Hz for 10 s minus the latency
  EXPECT_NEAR(static_cast<double>(invalid) / released, 0.2, 0.04);
}

TEST(EmTracker, FiveDofSensorReportsNoRoll) {
  TrackerOptions o;
  o.five_dof = true;
  o.jitter_rms_angle = 0.0;
  o.total_rms_angle = 0.0;
  EmTracker t(o, 1);
  Pose X;
  X.R = math::rot_z(0.9) * math::rot_x(0.3);
  const Pose y1 = t.measure(X);
  Pose X3;
  X3.R = X.R * math::rot_z(0.5);  // the same sensor axis, another roll
  const Pose y3 = t.measure(X3);
  EXPECT_LT((y1.R.col(2) - X.R.col(2)).norm(), 1e-12);  // axis observed
  EXPECT_LT((y1.R - y3.R).norm(), 1e-12);              // roll not
}

TEST(LoadCell, OffsetAndNoiseMatchTheOptions) {
  LoadCellOptions o;
  o.offset = 0.05;
  o.noise_rms = 0.02;
  LoadCell c(o, 8);
  double s = 0.0, s2 = 0.0;
  for (int i = 0; i < kSamples; ++i) {
    const double e = c.measure(1.0) - 1.0;
    s += e;
    s2 += e * e;
  }
  const double mean = s / kSamples;
  EXPECT_NEAR(mean, o.offset, 0.05 * o.noise_rms);
  EXPECT_NEAR(std::sqrt(s2 / kSamples - mean * mean), o.noise_rms, 0.05 * o.noise_rms);
}

}  // namespace
}  // namespace tendril::sim
