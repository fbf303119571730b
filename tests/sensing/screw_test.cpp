#include "tendril/sensing/screw.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "tendril/kinematics/constrained.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::sensing {
namespace {

constexpr double kPi = 3.14159265358979323846;

Vec3 random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Vec3(g(rng), g(rng), g(rng)).normalized();
}

TEST(ScrewAxis, RecoversTheAxisPointAndPitchOfAKnownScrewMotion) {
  // A body screwing about the line through c with direction a at pitch h: the velocity of a
  // body point x is w x (x - c) + h w. The ISA point closest to the origin is c minus its
  // component along a.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 a = random_unit(rng);
    const Vec3 c(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
    const double h = 0.02 * u(rng), speed = 0.01 + 2.0 * std::abs(u(rng));
    const Vec3 w = speed * a;
    const Vec3 p(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));  // a body point (end-disk origin)
    const Vec3 v = w.cross(p - c) + h * w;
    const ScrewAxis s = screw_axis(p, v, w);
    ASSERT_TRUE(s.defined);
    const Vec3 r_true = c - a * a.dot(c);
    EXPECT_LT((s.r - r_true).norm(), 1e-12);
    EXPECT_NEAR(s.pitch, h, 1e-12);
    EXPECT_LT((s.axis - a).norm(), 1e-12);
    EXPECT_NEAR(s.speed, speed, 1e-12);
  }
}

TEST(ScrewAxis, LeastSquaresFormIV9EqualsTheExplicitPseudoInverseAndIV6) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 500; ++i) {
    const Vec3 p(0.05 * u(rng), 0.05 * u(rng), 0.05 * u(rng));
    const Vec3 v(0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
    const Vec3 w(u(rng), u(rng), u(rng));
    Eigen::Matrix<double, 4, 3> A;
    A.topRows<3>() = math::skew(w);
    A.row(3) = w.transpose();
    const Mat3 Lambda = Mat3::Identity() - w * w.transpose() / w.squaredNorm();
    Eigen::Matrix<double, 4, 1> b;
    b.head<3>() = math::skew(w) * p - Lambda * v;
    b(3) = 0.0;
    const Vec3 r_pinv = A.completeOrthogonalDecomposition().solve(b);
    const ScrewAxis s = screw_axis(p, v, w);
    EXPECT_LT((s.r - r_pinv).norm(), 1e-12 * (1.0 + r_pinv.norm()));
    EXPECT_LT((s.r - isa_point_closed_form(p, v, w)).norm(), 1e-12 * (1.0 + r_pinv.norm()));
  }
}

TEST(ScrewAxis, IsUndefinedWithoutRotation) {
  const ScrewAxis s = screw_axis(Vec3(0, 0, 0.05), Vec3(0.01, 0, 0), Vec3::Zero());
  EXPECT_FALSE(s.defined);
  EXPECT_EQ(s.r.norm(), 0.0);
}

TEST(SegmentModelTwist, MatchesFiniteDifferencesOfTheSegmentPose) {
  // The model twist must be the time derivative of the model pose along (theta_dot, delta_dot).
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double L = 0.049, h = 1e-6;
  for (int i = 0; i < 500; ++i) {
    const double sigma = (i % 2 == 0) ? 0.0 : L * u(rng);
    const double theta_c = 0.3 + 1.2 * u(rng), delta_c = -kPi + 2 * kPi * u(rng);
    const double theta = 0.3 + 1.2 * u(rng), delta = -kPi + 2 * kPi * u(rng);
    const double td = u(rng) - 0.5, dd = u(rng) - 0.5;
    Vec3 p, v, w;
    segment_model_twist(L, sigma, theta_c, delta_c, theta, delta, td, dd, p, v, w);
    Pose Xp, Xm;
    Mat62 J;
    kinematics::constrained_pose_jacobian(L, sigma, theta_c, delta_c, theta + h * td, delta + h * dd, Xp, J);
    kinematics::constrained_pose_jacobian(L, sigma, theta_c, delta_c, theta - h * td, delta - h * dd, Xm, J);
    const Vec3 v_fd = (Xp.p - Xm.p) / (2 * h);
    const Vec3 w_fd = math::log_so3(Xp.R * Xm.R.transpose()) / (2 * h);
    EXPECT_LT((v - v_fd).norm(), 1e-7);
    EXPECT_LT((w - w_fd).norm(), 1e-7);
  }
}

TEST(SegmentModelTwist, ConstrainedIsaLiesCloserToTheEndDiskThanTheFreeOne) {
  // Fig. IV.2: after a contact the remainder bends as a shorter segment, so the ISA moves
  // toward the end disk; the further out the contact, the closer.
  const double L = 0.05, theta = 1.0, delta = 0.3;
  double last = 1e9;
  for (int j = 0; j <= 7; ++j) {
    const double sigma = L * j / 7.0;
    Vec3 p, v, w;
    segment_model_twist(L, sigma, theta, delta, theta, delta, -0.2, 0.0, p, v, w);
    const double d = (screw_axis(p, v, w).r - p).norm();
    EXPECT_LT(d, last) << "disk " << j;
    last = d;
  }
  EXPECT_LT(last, 1e-12);  // sigma = L: the ISA passes through the end disk
}

}  // namespace
}  // namespace tendril::sensing
