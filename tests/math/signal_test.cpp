#include "tendril/math/signal.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace tendril::math {
namespace {

constexpr double kDeg = M_PI / 180.0;

TEST(SinusoidFit, RecoversAKnownLagAndAmplitudeRatioUnderNoise) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  for (double f : {0.1, 0.5, 1.3, 2.0}) {
    for (double lag_deg : {5.0, 30.0, 95.0, 170.0}) {
      std::vector<double> t, d, a;
      for (int i = 0; i < 2000; ++i) {
        const double ti = i / 125.0;  // 16 s at 125 Hz
        t.push_back(ti);
        d.push_back(1.0 + 0.17 * std::sin(2 * M_PI * f * ti));
        a.push_back(0.9 + 0.11 * std::sin(2 * M_PI * f * ti - lag_deg * kDeg) + noise(rng));
      }
      double ratio = 0.0;
      const double lag = phase_lag(t, d, a, f, 1.0, 16.0, &ratio);
      EXPECT_NEAR(lag / kDeg, lag_deg, 0.5) << f << " " << lag_deg;
      EXPECT_NEAR(ratio, 0.11 / 0.17, 0.01) << f << " " << lag_deg;
    }
  }
}

TEST(SinusoidFit, LeadIsANegativeLagAndTooShortAWindowIsNaN) {
  std::vector<double> t, d, a;
  for (int i = 0; i < 1000; ++i) {
    t.push_back(i * 0.01);
    d.push_back(std::sin(2 * M_PI * 0.5 * t.back()));
    a.push_back(std::sin(2 * M_PI * 0.5 * t.back() + 20 * kDeg));
  }
  EXPECT_NEAR(phase_lag(t, d, a, 0.5, 0.0, 10.0) / kDeg, -20.0, 1e-6);
  EXPECT_TRUE(std::isnan(phase_lag(t, d, a, 0.5, 0.0, 1.5)));  // less than one period
}

TEST(RecoveryTime, TimeUntilTheErrorStaysInTheBand) {
  std::vector<double> t, e;
  for (int i = 0; i <= 1000; ++i) {
    t.push_back(i * 0.01);
    e.push_back(t.back() < 2.0 ? 0.0 : 3.0 * std::exp(-(t.back() - 2.0) / 0.5));  // kick at 2 s
  }
  // 3 exp(-s / 0.5) <= 0.3 for s >= 0.5 ln 10 = 1.1513 s.
  EXPECT_NEAR(recovery_time(t, e, 2.0, 0.3), 0.5 * std::log(10.0), 0.011);
  EXPECT_EQ(recovery_time(t, e, 2.0, 5.0), 0.0);
  e.back() = 1.0;  // outside at the end: not recovered
  EXPECT_TRUE(std::isnan(recovery_time(t, e, 2.0, 0.3)));
}

}  // namespace
}  // namespace tendril::math
