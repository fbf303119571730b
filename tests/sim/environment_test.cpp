// Soft environments of the plant: force laws, stiffness map, block and diamond-phantom geometry
// (gap, normal, continuity across edges) and the probe sphere pressing on a soft block.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "tendril/kinematics/chain.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/sim/environment.hpp"
#include "tendril/sim/statics.hpp"

namespace tendril::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

Obstacle soft_block(double k) {
  Obstacle o;
  o.kind = ObstacleKind::kBlock;
  o.size = Vec3(0.04, 0.03, 0.02);
  o.stiffness = k;
  return o;
}

Obstacle diamond_phantom() {
  Obstacle o = soft_block(500.0);
  o.kind = ObstacleKind::kDiamondBlock;
  o.diamond_diagonals = Vec2(0.03, 0.02);
  o.diamond_height = 0.005;
  o.diamond_top = 0.4;
  return o;
}

TEST(SoftEnvironment, LinearForceGrowsWithIndentationAlongTheTopNormal) {
  const std::vector<Obstacle> obs = {soft_block(300.0)};
  const double r = 0.005;
  for (double d : {0.0, 0.2e-3, 0.5e-3, 1.0e-3, 2.0e-3}) {
    double gap = 0.0;
    const Vec3 F = sphere_contact_force(obs, Vec3(0.003, -0.002, r - d), r, 1e4, &gap);
    EXPECT_NEAR(gap, -d, 1e-15);
    EXPECT_NEAR(F.z(), 300.0 * d, 1e-12) << d;
    EXPECT_NEAR(F.head<2>().norm(), 0.0, 1e-15);
  }
  // Lifted off: no force.
  double gap = 0.0;
  EXPECT_EQ(sphere_contact_force(obs, Vec3(0.0, 0.0, r + 1e-4), r, 1e4, &gap).norm(), 0.0);
  EXPECT_NEAR(gap, 1e-4, 1e-15);
}

TEST(SoftEnvironment, HuntCrossleyIsSecantStiffnessAtOneMillimetreAndStiffensWithDepth) {
  Obstacle o = soft_block(200.0);
  o.law = ContactLaw::kHuntCrossley;
  o.exponent = 1.5;
  std::string why;
  ASSERT_TRUE(o.is_valid(&why)) << why;
  EXPECT_NEAR(contact_force_law(o, 200.0, -1e-3), 0.2, 1e-12);
  EXPECT_NEAR(contact_force_law(o, 200.0, -4e-3), 0.2 * 8.0, 1e-12);
  EXPECT_NEAR(contact_force_law(o, 200.0, -0.25e-3), 0.2 / 8.0, 1e-12);
  // Continued to positive gaps with the opposite sign (an active set drops such contacts).
  EXPECT_NEAR(contact_force_law(o, 200.0, 1e-3), -0.2, 1e-12);
  o.exponent = 0.9;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("exponent"), std::string::npos);
}

TEST(SoftEnvironment, EmbeddedTubeStiffensTheSurfaceAlongItsAxis) {
  Obstacle o = soft_block(150.0);
  o.inclusion_stiffness = 300.0;
  o.inclusion_point_T = Vec3(0.004, 0.0, -0.003);
  o.inclusion_axis_T = Vec3::UnitY();
  o.inclusion_width = 0.003;
  std::string why;
  ASSERT_TRUE(o.is_valid(&why)) << why;
  // On the axis (anywhere along it), one width off, far off.
  EXPECT_NEAR(obstacle_stiffness(o, Vec3(0.004, 0.01, 0.0)), 300.0, 1e-9);
  EXPECT_NEAR(obstacle_stiffness(o, Vec3(0.007, -0.01, 0.0)), 150.0 + 150.0 * std::exp(-0.5), 1e-9);
  EXPECT_NEAR(obstacle_stiffness(o, Vec3(-0.015, 0.0, 0.0)), 150.0, 1e-3);
  // The map follows the block frame.
  o.X_WT.R = math::rot_z(0.5 * M_PI);
  o.X_WT.p = Vec3(0.1, 0.0, 0.0);
  const Vec3 on_axis = o.X_WT.transform(Vec3(0.004, 0.008, 0.0));
  EXPECT_NEAR(obstacle_stiffness(o, on_axis), 300.0, 1e-9);
  o.inclusion_axis_T = Vec3(0.0, 0.6, 0.8);
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("parallel to the top face"), std::string::npos);
  Obstacle rigid = soft_block(0.0);
  rigid.inclusion_stiffness = 300.0;
  EXPECT_FALSE(rigid.is_valid(&why));
  EXPECT_NE(why.find("soft block"), std::string::npos);
}

TEST(SoftEnvironment, BlockGapIsTheSignedDistanceToTheBox) {
  Obstacle o = soft_block(100.0);
  o.X_WT.R = math::rot_y(-0.5 * M_PI);  // top face normal along -x
  o.X_WT.p = Vec3(0.018, 0.0, 0.02);
  Vec3 n;
  EXPECT_NEAR(obstacle_gap(o, Vec3(0.010, 0.001, 0.021), 0.0, n), 0.008, 1e-12);
  EXPECT_NEAR((n - Vec3(-1.0, 0.0, 0.0)).norm(), 0.0, 1e-12);
  // Beyond a top edge (block spans +-20 mm along its x = world z): distance to the edge.
  const Vec3 p = o.X_WT.transform(Vec3(0.023, 0.0, 0.004));
  EXPECT_NEAR(obstacle_gap(o, p, 0.001, n), 0.005 - 0.001, 1e-12);
  EXPECT_NEAR((n - o.X_WT.R * Vec3(0.6, 0.0, 0.8)).norm(), 0.0, 1e-12);
  // Inside: the nearest face.
  EXPECT_NEAR(obstacle_gap(o, o.X_WT.transform(Vec3(0.0, 0.0, -0.002)), 0.0, n), -0.002, 1e-12);
}

TEST(SoftEnvironment, DiamondNormalIsTheSlantedFaceNormalAboveItsMiddle) {
  const Obstacle o = diamond_phantom();
  // Face 0 spans base (a,0,0), (0,b,0) and top (sa,0,h), (0,sb,h).
  const double a = 0.015, b = 0.01, s = 0.4, h = 0.005;
  const Vec3 n_face = Vec3(b * h, a * h, (1.0 - s) * a * b).normalized();
  const Vec3 mid = 0.25 * (Vec3(a, 0, 0) + Vec3(0, b, 0) + Vec3(s * a, 0, h) + Vec3(0, s * b, h));
  for (double lift : {0.0005, 0.003, -0.0003}) {
    Vec3 n;
    const double g = obstacle_gap(o, mid + lift * n_face, 0.0, n);
    EXPECT_NEAR(g, lift, 1e-12);
    EXPECT_NEAR((n - n_face).norm(), 0.0, 1e-12);
  }
  // On top of the plateau: +z, height h.
  Vec3 n;
  EXPECT_NEAR(obstacle_gap(o, Vec3(0.001, 0.001, h + 0.002), 0.0, n), 0.002, 1e-12);
  EXPECT_NEAR((n - Vec3::UnitZ()).norm(), 0.0, 1e-12);
  // Beside the diamond on the block's top face: the flat face.
  EXPECT_NEAR(obstacle_gap(o, Vec3(0.018, 0.012, 0.001), 0.0, n), 0.001, 1e-12);
}

TEST(SoftEnvironment, ProbeGapAndNormalAreContinuousAcrossTheDiamondEdges) {
  // A 5 mm probe centre swept along lines across the phantom at the height where it touches:
  // the gap changes by no more than the step (it is a distance) and, on the convex edges and
  // vertices, the normal turns smoothly.
  const Obstacle o = diamond_phantom();
  const double r = 0.005, step = 2e-5;
  std::mt19937_64 rng(81);
  std::uniform_real_distribution<double> uni(-0.012, 0.012);
  for (int line = 0; line < 12; ++line) {
    const double v = uni(rng);
    Vec3 n_prev = Vec3::Zero();
    double g_prev = 0.0;
    double max_turn = 0.0;
    for (int k = 0; k <= 1500; ++k) {
      const double u = -0.015 + k * step;
      const Vec3 p(u, v, r + 0.004);  // above the plateau only for |u|, |v| small
      Vec3 n;
      const double g = obstacle_gap(o, p, r, n);
      if (k > 0) {
        EXPECT_LE(std::abs(g - g_prev), step * (1.0 + 1e-9)) << "line " << line << " u " << u;
        if (g < 0.003) max_turn = std::max(max_turn, std::acos(std::clamp(n.dot(n_prev), -1.0, 1.0)));
      }
      g_prev = g;
      n_prev = n;
    }
    // With the probe above the convex part of the phantom, the normal of a distance field
    // turns by about step / distance per step: never a jump.
    EXPECT_LT(max_turn, 0.02) << "line " << line;
  }
}

TEST(SoftEnvironment, ProbeForceIsContinuousAcrossTheConcaveSeamOfTheDiamond) {
  // The probe slides at a constant height over the block top onto the slanted face: where it
  // touches both, each presses by its own overlap, so the force turns and grows smoothly.
  const std::vector<Obstacle> obs = {diamond_phantom()};
  const double r = 0.005, step = 1e-5;
  Vec3 F_prev = Vec3::Zero();
  double worst = 0.0, largest = 0.0;
  for (int k = 0; k <= 1200; ++k) {
    const double u = 0.025 - k * step;  // from beside the diamond (a = 15 mm) inwards
    const Vec3 F = sphere_contact_force(obs, Vec3(u, 0.0, r - 0.0002), r, 1e4);
    if (k > 0) worst = std::max(worst, (F - F_prev).norm());
    largest = std::max(largest, F.norm());
    F_prev = F;
  }
  EXPECT_GT(largest, 0.5);  // it did climb onto the face
  // Stiffness 500 N/m: a step of 10 um changes an overlap by at most 10 um, 5 mN per part.
  EXPECT_LT(worst, 2.0 * 500.0 * step + 1e-12);
}

TEST(SoftEnvironment, ProbeGapOverTheDiamondIsTheObstacleGap) {
  // sphere_contact_force reports the smallest gap as obstacle_gap gives it, on the block, on
  // the slanted face, at the seam and in free space.
  std::vector<Obstacle> obs = {diamond_phantom()};
  const double r = 0.005;
  for (int pass = 0; pass < 2; ++pass) {
    for (int k = 0; k <= 60; ++k) {
      const Vec3 p(0.03 - k * 1e-3, 0.002, r + 0.004 - k * 1e-4);
      double gap = 0.0;
      sphere_contact_force(obs, p, r, 1e4, &gap);
      Vec3 n;
      EXPECT_DOUBLE_EQ(gap, obstacle_gap(obs[0], p, r, n)) << k;
    }
    obs[0].retract = 0.001;  // and with the obstacle retracted
  }
}

TEST(SoftEnvironment, InvalidDiamondsAreRejectedWithTheirReason) {
  Obstacle o = diamond_phantom();
  std::string why;
  ASSERT_TRUE(o.is_valid(&why)) << why;
  o.diamond_diagonals = Vec2(0.05, 0.02);
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("fit on the top face"), std::string::npos);
  o = diamond_phantom();
  o.diamond_top = 1.0;
  EXPECT_FALSE(o.is_valid(&why));
  o = diamond_phantom();
  o.size = Vec3(0.04, 0.0, 0.02);
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("size"), std::string::npos);
}

TEST(SoftEnvironment, ProbePressesOnASoftBlockAlongItsNormalAndBalancesTheRobot) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  kinematics::Workspace ws(robot);
  StaticsOptions opt = StaticsOptions::ideal();
  opt.probe_radius = 0.005;
  StaticsSolver solver(robot, opt);
  VecX psi = robot.psi_home();
  psi[robot.psi_index("seg1.theta")] = 60.0 * kDeg;
  psi[robot.psi_index("insertion")] = 0.02;
  StaticsInput in = solver.make_input();
  in.q = kinematics::inverse_position(robot, ws, psi);
  const StaticsResult& free = solver.solve_cold(in);
  ASSERT_TRUE(free.converged);
  const Vec3 tip_free = free.tip.p;
  // Block with its top face (normal -x) 1.5 mm inside the free probe sphere.
  const double k = 300.0;
  std::vector<Obstacle> obs = {soft_block(k)};
  obs[0].X_WT.R = math::rot_y(-0.5 * M_PI);
  obs[0].X_WT.p = Vec3(tip_free.x() + 0.005 - 0.0015, tip_free.y(), tip_free.z());
  in.obstacles = &obs;
  const StaticsResult& r = solver.solve(in);
  ASSERT_TRUE(r.converged);
  const double pen = -r.probe_gap;
  EXPECT_GT(pen, 0.0);
  EXPECT_LT(pen, 0.0015);  // the robot gave way
  EXPECT_NEAR(r.probe_force_W.x(), -k * pen, 1e-9);
  EXPECT_NEAR(r.probe_force_W.tail<2>().norm(), 0.0, 1e-9);
  // The tip moved back along -x by the rest of the indentation.
  EXPECT_NEAR(tip_free.x() - r.tip.p.x(), 0.0015 - pen, 1e-9);
  // The same load as an applied tip wrench at the end disk gives the same equilibrium.
  std::vector<Obstacle> none;
  StaticsSolver ref(robot, StaticsOptions::ideal());
  StaticsInput in2 = ref.make_input();
  in2.q = in.q;
  const int last = robot.segment_stages().back();
  const Vec3 arm = r.tip.p - r.X_stage[static_cast<size_t>(last)].p;
  in2.tip_wrench_W.head<3>() = r.probe_force_W;
  in2.tip_wrench_W.tail<3>() = arm.cross(r.probe_force_W);
  const StaticsResult& r2 = ref.solve_cold(in2);
  ASSERT_TRUE(r2.converged);
  EXPECT_LT((r2.tip.p - r.tip.p).norm(), 1e-8);
}

}  // namespace
}  // namespace tendril::sim
