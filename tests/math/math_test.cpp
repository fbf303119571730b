#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "tendril/math/minimize.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/math/trajectory.hpp"

namespace tendril::math {
namespace {

TEST(So3, ExpAndLogAreInversesIncludingNearZeroAndPi) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> n(0.0, 1.0);
  for (double angle : {0.0, 1e-12, 1e-7, 1e-3, 0.5, 2.0, M_PI - 1e-3, M_PI - 1e-7}) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 axis = Vec3(n(rng), n(rng), n(rng)).normalized();
      const Mat3 R = exp_so3(axis * angle);
      EXPECT_LT((R.transpose() * R - Mat3::Identity()).norm(), 1e-14);
      const Vec3 w = log_so3(R);
      EXPECT_LT((exp_so3(w) - R).norm(), 1e-9) << angle;
      EXPECT_NEAR(rotation_angle(R), angle, 1e-9);
    }
  }
}

TEST(So3, ElementaryRotationsMatchRodrigues) {
  EXPECT_LT((rot_x(0.3) - exp_so3(Vec3(0.3, 0, 0))).norm(), 1e-15);
  EXPECT_LT((rot_y(0.3) - exp_so3(Vec3(0, 0.3, 0))).norm(), 1e-15);
  EXPECT_LT((rot_z(0.3) - exp_so3(Vec3(0, 0, 0.3))).norm(), 1e-15);
  EXPECT_LT((skew(Vec3(1, 2, 3)) * Vec3(4, 5, 6) - Vec3(1, 2, 3).cross(Vec3(4, 5, 6))).norm(), 1e-15);
}

TEST(So3, OrthonormalizeReturnsTheNearestRotation) {
  const Mat3 R = rot_z(0.4) * rot_x(-0.2);
  const Mat3 noisy = R + 1e-6 * Mat3::Ones();
  const Mat3 P = orthonormalize(noisy);
  EXPECT_LT((P.transpose() * P - Mat3::Identity()).norm(), 1e-14);
  EXPECT_LT((P - R).norm(), 1e-5);
}

TEST(Quintic, RestToRestWithTheRightEndpointsAndVelocity) {
  VecX x0(2), x1(2), x(2), xd(2);
  x0 << 1.0, -1.0;
  x1 << 2.0, 3.0;
  math::quintic(x0, x1, 0.5, 2.0, 0.5, x, xd);
  EXPECT_LT((x - x0).norm(), 1e-15);
  EXPECT_LT(xd.norm(), 1e-15);
  math::quintic(x0, x1, 0.5, 2.0, 2.5, x, xd);
  EXPECT_LT((x - x1).norm(), 1e-15);
  EXPECT_LT(xd.norm(), 1e-15);
  math::quintic(x0, x1, 0.5, 2.0, 1.5, x, xd);
  EXPECT_LT((x - 0.5 * (x0 + x1)).norm(), 1e-15);
  // Velocity is the derivative of position.
  VecX xp(2), xm(2), dummy(2);
  math::quintic(x0, x1, 0.5, 2.0, 1.2 + 1e-6, xp, dummy);
  math::quintic(x0, x1, 0.5, 2.0, 1.2 - 1e-6, xm, dummy);
  math::quintic(x0, x1, 0.5, 2.0, 1.2, x, xd);
  EXPECT_LT((xd - (xp - xm) / 2e-6).norm(), 1e-8);
}

}  // namespace
}  // namespace tendril::math

namespace {

TEST(GoldenSection, FindsTheMinimumOfAUnimodalFunctionAndCountsItsEvaluations) {
  int calls = 0;
  auto f = [&calls](double x) {
    ++calls;
    return (x - 0.3) * (x - 0.3) + 2.0;
  };
  double x = 0.0;
  const double fx = tendril::math::golden_section_minimize(f, -1.0, 2.0, 40, x);
  EXPECT_NEAR(x, 0.3, 1e-7);
  EXPECT_NEAR(fx, 2.0, 1e-12);
  EXPECT_EQ(calls, 42);
  // The bracket shrinks by the golden ratio per step: 3 * 0.618^40 ~ 1.3e-8 after 40.
  double x10 = 0.0;
  tendril::math::golden_section_minimize(f, -1.0, 2.0, 10, x10);
  EXPECT_LT(std::abs(x10 - 0.3), 3.0 * std::pow(tendril::math::kGoldenRatioConjugate, 10));
  // A minimum at an end of the bracket is approached from inside.
  double xe = 0.0;
  tendril::math::golden_section_minimize([](double v) { return v; }, 0.0, 1.0, 30, xe);
  EXPECT_LT(xe, 1e-5);
  EXPECT_GT(xe, 0.0);
}

}  // namespace
