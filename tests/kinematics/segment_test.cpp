#include "tendril/kinematics/segment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kinematics_test_util.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::kinematics {
namespace {

using test::kPi;

TEST(ArcCoefficients, SeriesAndClosedFormAgreeAtTheSwitch) {
  // Either side of |b| = 0.05 the two branches must describe the same functions.
  for (double b : {0.0499999999, 0.0500000001, -0.0499999999, -0.0500000001}) {
    const ArcCoefficients a = arc_coefficients(b);
    EXPECT_NEAR(a.f0, std::sin(b) / b, 1e-15);
    EXPECT_NEAR(a.f1, (1.0 - std::cos(b)) / b, 1e-14);
    EXPECT_NEAR(a.df0, (b * std::cos(b) - std::sin(b)) / (b * b), 1e-12);
    EXPECT_NEAR(a.df1, (b * std::sin(b) - 1.0 + std::cos(b)) / (b * b), 1e-12);
  }
}

TEST(ArcCoefficients, DerivativesMatchFiniteDifferencesEverywhere) {
  for (double b : {0.0, 1e-9, 1e-4, 0.01, 0.049, 0.051, 0.3, 1.0, 1.5, 2.5}) {
    const double h = 1e-6;
    const ArcCoefficients a = arc_coefficients(b);
    const ArcCoefficients ap = arc_coefficients(b + h), am = arc_coefficients(b - h);
    EXPECT_NEAR(a.df0, (ap.f0 - am.f0) / (2 * h), 1e-9) << b;
    EXPECT_NEAR(a.df1, (ap.f1 - am.f1) / (2 * h), 1e-9) << b;
  }
}

TEST(SegmentPose, StraightSegmentIsATranslationAlongZ) {
  const Pose X = segment_pose(0.05, model::kTheta0, 1.234);
  EXPECT_TRUE(X.R.isApprox(Mat3::Identity(), 1e-15));
  EXPECT_TRUE(X.p.isApprox(Vec3(0, 0, 0.05), 1e-15));
}

TEST(SegmentPose, MatchesPrintedII2AwayFromStraight) {
  // II.2 as printed, valid for theta != theta_0, and II.3 as a product of rotations.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double L = 0.02 + 0.05 * u(rng), theta = 0.1 + 1.3 * u(rng), delta = -kPi + 2 * kPi * u(rng);
    const double d = theta - model::kTheta0;
    const Vec3 p = L / d * Vec3(std::cos(delta) * (std::sin(theta) - 1.0),
                                -std::sin(delta) * (std::sin(theta) - 1.0), -std::cos(theta));
    const Mat3 R = math::rot_z(-delta) * math::rot_y(model::kTheta0 - theta) * math::rot_z(delta);
    const Pose X = segment_pose(L, theta, delta);
    EXPECT_LT((X.p - p).norm(), 1e-15);
    EXPECT_LT((X.R - R).norm(), 1e-14);
  }
}

TEST(SegmentJacobian, MatchesFiniteDifferencesIncludingStraight) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double L = 0.049, h = 1e-6;
  for (int i = 0; i < 2000; ++i) {
    double theta = 1e-3 + (model::kTheta0 - 1e-3) * u(rng);
    if (i % 4 == 0) theta = model::kTheta0 - 1e-7 * (2 * u(rng) - 1);
    if (i % 16 == 0) theta = model::kTheta0;
    const double delta = -kPi + 2 * kPi * u(rng);
    Pose X;
    Mat62 J;
    segment_pose_jacobian(L, theta, delta, X, J);
    Mat62 J_fd;
    for (int c = 0; c < 2; ++c) {
      const double tp = c == 0 ? theta + h : theta, tm = c == 0 ? theta - h : theta;
      const double dp = c == 1 ? delta + h : delta, dm = c == 1 ? delta - h : delta;
      const Pose Xp = segment_pose(L, tp, dp), Xm = segment_pose(L, tm, dm);
      J_fd.block<3, 1>(0, c) = (Xp.p - Xm.p) / (2 * h);
      J_fd.block<3, 1>(3, c) = test::angular_rate(Xp.R, Xm.R, X.R, h);
    }
    EXPECT_LT(test::relative_error(J.topRows<3>(), J_fd.topRows<3>()), 1e-6) << theta << " " << delta;
    EXPECT_LT(test::relative_error(J.bottomRows<3>(), J_fd.bottomRows<3>()), 1e-6) << theta << " " << delta;
    EXPECT_TRUE(J.allFinite());
  }
}

TEST(SegmentJacobian, AngularPartIsII14ReadWithCosDeltaCosTheta) {
  const double theta = 0.7, delta = 0.4;
  Pose X;
  Mat62 J;
  segment_pose_jacobian(0.05, theta, delta, X, J);
  Eigen::Matrix<double, 3, 2> Jw;
  Jw << -std::sin(delta), std::cos(delta) * std::cos(theta), -std::cos(delta),
      -std::sin(delta) * std::cos(theta), 0.0, std::sin(theta) - 1.0;
  EXPECT_LT((J.bottomRows<3>() - Jw).norm(), 1e-15);
}

TEST(SegmentFrameAt, EndOfArcIsTheEndDiskAndCurvatureIsConstant) {
  const double L = 0.045, theta = 0.9, delta = -0.6;
  const Pose X_end = segment_pose(L, theta, delta);
  const Pose X_s = segment_frame_at(L, theta, delta, L);
  EXPECT_LT((X_end.p - X_s.p).norm(), 1e-16);
  EXPECT_LT((X_end.R - X_s.R).norm(), 1e-15);
  // R' = R [u]x with the same u at two arc lengths.
  const double h = 1e-6;
  const Vec3 u = segment_curvature(L, theta, delta);
  for (double s : {0.01, 0.03}) {
    const Pose Xp = segment_frame_at(L, theta, delta, s + h), Xm = segment_frame_at(L, theta, delta, s - h);
    const Pose X = segment_frame_at(L, theta, delta, s);
    const Mat3 Rdot = (Xp.R - Xm.R) / (2 * h);
    EXPECT_LT((X.R.transpose() * Rdot - math::skew(u)).norm(), 1e-7);
    EXPECT_LT(((Xp.p - Xm.p) / (2 * h) - X.R.col(2)).norm(), 1e-8);  // p' = R e3
  }
}

TEST(BackboneLengthChange, InsideOfTheBendShortens) {
  // Bending toward delta = 0 points at [1, 0, 0]: a backbone at phi = 0 is on the inside.
  EXPECT_LT(backbone_length_change(0.003, 0.0, 1.0, 0.0), 0.0);
  EXPECT_GT(backbone_length_change(0.003, kPi, 1.0, 0.0), 0.0);
  EXPECT_NEAR(backbone_length_change(0.003, kPi / 2, 1.0, 0.0), 0.0, 1e-18);
}

}  // namespace
}  // namespace tendril::kinematics
