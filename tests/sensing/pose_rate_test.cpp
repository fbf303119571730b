#include "tendril/sensing/pose_rate.hpp"

#include <gtest/gtest.h>

#include <random>

#include "tendril/math/so3.hpp"
#include "tendril/model/error.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::sensing {
namespace {

// A smooth motion: p(t) quadratic, R(t) = exp(w0 t + a t^2 / 2) R0 (not a constant twist).
Pose motion(double t, Vec3* v = nullptr, Vec3* w = nullptr) {
  const Vec3 p0(0.01, -0.02, 0.045), v0(0.004, 0.002, -0.003), a0(-0.002, 0.001, 0.0005);
  const Vec3 w0(0.2, -0.1, 0.05), al(0.05, 0.02, -0.03);
  const Vec3 phi = w0 * t + 0.5 * al * t * t;
  Pose X;
  X.p = p0 + v0 * t + 0.5 * a0 * t * t;
  X.R = math::exp_so3(phi) * math::rot_x(0.3);
  if (v != nullptr) *v = v0 + a0 * t;
  if (w != nullptr) {
    const double h = 1e-6;
    const Mat3 Rp = math::exp_so3(w0 * (t + h) + 0.5 * al * (t + h) * (t + h));
    const Mat3 Rm = math::exp_so3(w0 * (t - h) + 0.5 * al * (t - h) * (t - h));
    *w = math::log_so3(Rp * Rm.transpose()) / (2 * h);
  }
  return X;
}

TEST(PoseRateFilter, RecoversVelocitiesOfASmoothMotionAtTheWindowCentre) {
  PoseRateOptions o;
  PoseRateFilter f(o);
  const double dt = 1.0 / o.rate_hz;
  for (int i = 0; i < 400; ++i) {  // 3.2 s: the chart is re-anchored several times
    const double t = i * dt;
    const PoseRate& r = f.update(motion(t), {t, 0, 0, 0, 0});
    if (!r.valid) continue;
    const double tc = r.payload[0];
    EXPECT_NEAR(tc, t - o.lag_s(), 1e-12);
    Vec3 v, w;
    const Pose X = motion(tc, &v, &w);
    EXPECT_LT((r.v - v).norm(), 1e-9) << t;  // the slope is exact for a quadratic
    // The angular rate carries only the chart's curvature: 1e-3 of |w|.
    EXPECT_LT((r.w - w).norm(), 1e-3 * w.norm()) << t;
    // The window mean of a parabola is the centre value plus (N^2 - 1)/24 a dt^2.
    const double N = o.window;
    const Vec3 a0(-0.002, 0.001, 0.0005);
    EXPECT_LT((r.p - X.p - a0 * (N * N - 1.0) / 24.0 * dt * dt).norm(), 1e-12) << t;
  }
}

TEST(PoseRateFilter, NoiseOfTheVelocityMatchesTheSlopeGain) {
  // Pure white noise of std s per axis on a still pose: the velocity estimate must have std
  // s * slope_gain / dt, the figure the adaptive threshold uses.
  PoseRateOptions o;
  PoseRateFilter f(o);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  const double s = 1e-4;
  double sum2 = 0.0, sumw2 = 0.0;
  int n = 0;
  for (int i = 0; i < 20000; ++i) {
    Pose X;
    X.p = Vec3(g(rng), g(rng), g(rng)) * s;
    X.R = math::exp_so3(Vec3(g(rng), g(rng), g(rng)) * s);
    const PoseRate& r = f.update(X, {0, 0, 0, 0, 0});
    if (!r.valid || i % o.window != 0) continue;  // roughly independent windows
    sum2 += r.v.squaredNorm() / 3.0;
    sumw2 += r.w.squaredNorm() / 3.0;
    ++n;
  }
  const double predicted = s * o.slope_gain() * o.rate_hz;
  EXPECT_NEAR(std::sqrt(sum2 / n) / predicted, 1.0, 0.1);
  EXPECT_NEAR(std::sqrt(sumw2 / n) / predicted, 1.0, 0.1);
}

TEST(PoseRateFilter, UpdateDoesNotAllocate) {
  PoseRateFilter f(PoseRateOptions{});
  f.update(motion(0.0), {0, 0, 0, 0, 0});
  testing::AllocationScope scope;
  for (int i = 1; i < 300; ++i) f.update(motion(i / 125.0), {0, 0, 0, 0, 0});
  EXPECT_EQ(scope.count(), 0u);
}

TEST(PoseRateOptions, RejectsEvenOrOversizedWindows) {
  PoseRateOptions o;
  std::string why;
  o.window = 24;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("filter.window"), std::string::npos);
  o.window = kMaxRateWindow + 2;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_THROW(PoseRateFilter{o}, InputError);
}

}  // namespace
}  // namespace tendril::sensing
