#include "tendril/sensing/displacement.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tendril/kinematics/segment.hpp"
#include "tendril/model/error.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::sensing {
namespace {

constexpr double kL = 0.05;
constexpr double kRate = 125.0;
constexpr double kPi = 3.14159265358979323846;

DisplacementOptions options() {
  DisplacementOptions o;
  o.rate_hz = kRate;
  return o;
}

/// The model's end disk at (theta, delta) with the measured position moved by `offset`.
Pose measured(double theta, double delta, const Vec3& offset) {
  Pose X = kinematics::segment_frame_at(kL, theta, delta, kL);
  X.p += offset;
  return X;
}

TEST(DisplacementDrift, ASteadyDeviationCancelsAndABlockedPointDoesNot) {
  DisplacementDrift d(kL, options());
  const Vec3 bias(1.2e-3, -0.8e-3, 0.3e-3);  // the tracker's smooth bias and the model's error
  const double theta = 1.2, delta = 0.3;
  int first_tested = -1, detected_at = -1;
  const int blocked_from = 250;  // 2 s
  for (int i = 0; i < 500; ++i) {
    const double t = i / kRate;
    // From 2 s the end disk stays behind the commanded motion by 1 mm/s.
    const double lag = i < blocked_from ? 0.0 : (t - blocked_from / kRate) * 1e-3;
    const DisplacementSample& s = d.update(t, measured(theta, delta, bias + Vec3(lag, 0.0, 0.0)), theta, delta);
    if (s.tested && first_tested < 0) first_tested = i;
    if (i < blocked_from) {
      EXPECT_FALSE(s.above) << i;
      if (s.tested) {
        EXPECT_NEAR(s.d, 0.0, 1e-12) << "the steady deviation cancels";
      }
    }
    if (s.detected_now) detected_at = i;
  }
  // Tested once the average (31) and a whole window after it (94 + 1) are full.
  EXPECT_EQ(first_tested, 31 + 94 + 1 - 2);
  ASSERT_GT(detected_at, blocked_from);
  // d = 1 mm/s x (time since the block, the average's half-width late) crosses 0.5 mm after about
  // 0.62 s, then 12 samples more.
  const double t_detect = detected_at / kRate - blocked_from / kRate;
  EXPECT_GT(t_detect, 0.5);
  EXPECT_LT(t_detect, 0.9);
  EXPECT_TRUE(d.state().detected);
  d.rearm();
  EXPECT_FALSE(d.state().detected);
}

TEST(DisplacementDrift, RestsWhileTheModelMovesMoreThanMaxTravel) {
  DisplacementDrift d(kL, options());
  bool any_tested = false, any_above = false;
  for (int i = 0; i < 400; ++i) {
    const double t = i / kRate;
    const double theta = 1.5 - 0.3 * t;  // about 5.6 mm of end-disk travel per 0.75 s
    const DisplacementSample& s = d.update(t, measured(theta, 0.0, Vec3(2e-3 * t, 0.0, 0.0)), theta, 0.0);
    any_tested = any_tested || s.tested;
    any_above = any_above || s.above;
    if (i > 130) {
      EXPECT_GT(s.travel, options().max_travel) << i;
    }
  }
  EXPECT_FALSE(any_tested);
  EXPECT_FALSE(any_above);
}

TEST(DisplacementDrift, UpdatesAllocateNothingAndResetStartsOver) {
  DisplacementDrift d(kL, options());
  {
    testing::AllocationScope scope;
    for (int i = 0; i < 300; ++i) d.update(i / kRate, measured(1.0, 0.2, Vec3::Zero()), 1.0, 0.2);
    EXPECT_EQ(scope.count(), 0u);
  }
  EXPECT_EQ(d.state().samples, 300);
  d.reset();
  EXPECT_EQ(d.state().samples, 0);
  EXPECT_EQ(d.state().raw.size(), 31u) << "the rings keep their size";
}

TEST(DisplacementDrift, TheThresholdGrowsWithTheTrackersWhiteJitter) {
  DisplacementOptions o = options();
  o.jitter_position = 0.3e-3;
  o.jitter_angle = 0.1 * kPi / 180.0;
  // sigma_d = sqrt(2/3 (0.3^2 + (1.745e-3 x 50)^2)) mm x sqrt(2/31) = 0.0648 mm: 7.5 sigma_d is
  // under the floor.
  EXPECT_EQ(o.effective_threshold(kL), o.threshold);
  o.jitter_position = 1.4e-3;
  o.jitter_angle = 0.5 * kPi / 180.0;
  const double per_axis = std::sqrt(2.0 / 3.0 * (1.4e-3 * 1.4e-3 + std::pow(0.5 * kPi / 180.0 * kL, 2)));
  EXPECT_NEAR(o.effective_threshold(kL), 7.5 * per_axis * std::sqrt(2.0 / 31.0), 1e-15);
  EXPECT_NEAR(o.effective_threshold(kL), 2.28e-3, 0.01e-3);
  EXPECT_EQ(DisplacementDrift(kL, o).threshold(), o.effective_threshold(kL));
}

TEST(DisplacementDrift, BadOptionsNameTheField) {
  auto why = [](DisplacementOptions o) {
    try {
      DisplacementDrift d(kL, o);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  DisplacementOptions o = options();
  o.threshold = 0.0;
  EXPECT_NE(why(o).find("displacement.threshold"), std::string::npos);
  o = options();
  o.average = 0;
  EXPECT_NE(why(o).find("displacement.average"), std::string::npos);
  o = options();
  o.window_s = NAN;
  EXPECT_NE(why(o).find("displacement.window_s"), std::string::npos);
  o = options();
  o.max_travel = -1.0;
  EXPECT_NE(why(o).find("displacement.max_travel"), std::string::npos);
}

}  // namespace
}  // namespace tendril::sensing
