// Body contact (§4.4 item 6): a rigid sphere met by segment 2 of bajo3seg while it bends;
// Coulomb stick and slip at a contact pushed tangentially.

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/sim/statics.hpp"
#include "test_robots.hpp"

namespace tendril::sim {
namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct SweepResult {
  double first_theta = 0.0;
  double first_sigma = -1.0;
  int first_stage = -1;
  double worst_penetration = 0.0;
  double proximal_motion = 0.0;
  double sigma0 = 0.0;
  double L2 = 0.0;
  bool all_converged = true;
};

double kEnd = 65.0;  // last commanded theta2 [deg]
SweepResult sweep(const StaticsOptions& options) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const int seg2 = robot.stage_index("seg2");
  kinematics::Workspace ws(robot);
  StaticsSolver solver(robot, options);
  const double L2 = robot.stage(seg2).segment.length;
  const double sigma0 = 0.6 * L2;
  const double theta_touch = 70.0 * kDeg;
  // Sphere tangent to the CC shape at theta2 = 70 deg, sigma0, on the side segment 2 bends to.
  VecX psi = robot.psi_home();
  psi[robot.psi_index("seg2.theta")] = theta_touch;
  kinematics::forward_kinematics(robot, ws, psi);
  const Pose X_c = kinematics::stage_base_frame(robot, ws, seg2) *
                   kinematics::segment_frame_at(L2, theta_touch, 0.0, sigma0);
  const double rho = robot.stage(seg2).segment.pitch_radius + robot.stage(seg2).segment.secondary.od;
  const double Rs = 0.005;
  std::vector<Obstacle> obstacles(1);
  obstacles[0].kind = ObstacleKind::kSphere;
  obstacles[0].radius = Rs;
  obstacles[0].center = X_c.p + (rho + Rs) * X_c.R.col(0);
  StaticsInput in = solver.make_input();
  in.obstacles = &obstacles;
  SweepResult out;
  out.sigma0 = sigma0;
  out.L2 = L2;
  std::vector<Vec3> at_contact;
  double contact_sigma = 0.0;
  for (double th = 90.0; th >= kEnd - 1e-9; th -= 0.5) {
    psi[robot.psi_index("seg2.theta")] = th * kDeg;
    in.q = kinematics::inverse_position(robot, ws, psi);
    const StaticsResult& r = solver.solve(in);
    out.all_converged = out.all_converged && r.converged;
    // Along the whole centreline, between the nodes too.
    out.worst_penetration = std::max(out.worst_penetration, solver.penetration(obstacles[0]));
    for (const ContactResult& c : r.contacts) {
      out.worst_penetration = std::max(out.worst_penetration, -c.gap);
    }
    if (!r.contacts.empty() && out.first_sigma < 0.0) {
      out.first_theta = th;
      out.first_sigma = r.contacts[0].sigma;
      out.first_stage = r.contacts[0].stage;
      contact_sigma = r.contacts[0].sigma;
      for (size_t j = 0; j < r.nodes.size(); ++j) {
        if (r.node_stage[j] == seg2 &&
            r.node_s[j] - robot.stage(0).segment.length <= contact_sigma) {
          at_contact.push_back(r.nodes[j].p);
        }
      }
    } else if (out.first_sigma >= 0.0) {
      int k = 0;
      for (size_t j = 0; j < r.nodes.size(); ++j) {
        if (r.node_stage[j] == seg2 &&
            r.node_s[j] - robot.stage(0).segment.length <= contact_sigma) {
          out.proximal_motion = std::max(out.proximal_motion, (r.nodes[j].p - at_contact[static_cast<size_t>(k++)]).norm());
        }
      }
    }
  }
  return out;
}

TEST(PlantContact, SphereOnSegmentTwoFoundAtTheRightArcLengthWithoutPenetration) {
  // Bending continues 5 deg past the touch (70 -> 65 deg); docs/plant.md lists longer sweeps.
  kEnd = 65.0;
  const SweepResult s = sweep(StaticsOptions::ideal());
  EXPECT_TRUE(s.all_converged);
  ASSERT_GE(s.first_sigma, 0.0) << "no contact found";
  EXPECT_EQ(s.first_stage, 1);
  EXPECT_NEAR(s.first_theta, 70.0, 1.0);
  EXPECT_NEAR(s.first_sigma, s.sigma0, 0.03 * s.L2);
  EXPECT_LE(s.worst_penetration, 1e-6);
  // Stiff backbones: the part proximal to the contact stays where it was at contact.
  EXPECT_LT(s.proximal_motion, 0.02 * s.first_sigma);
  RecordProperty("proximal_motion_m", std::to_string(s.proximal_motion));
}

// A straight one-segment robot with free (zero-force) backbones pressed sideways into a rigid
// sphere at mid-length, then pushed at the tip along the sphere's surface (y). Stuck, the
// contact point holds and the friction force grows with the push; it slips once that force
// would exceed mu times the normal force, and then carries exactly mu lambda.
struct FrictionCase {
  model::Robot robot = testing::one_segment_robot();
  std::vector<Obstacle> obstacles = std::vector<Obstacle>(1);
  StaticsSolver solver{robot, StaticsOptions{}};
  StaticsInput in = solver.make_input();
  StaticsState pressed;  // equilibrium in contact, no tangential push
  Vec3 p0 = Vec3::Zero();

  explicit FrictionCase(double mu) {
    const model::SegmentParams& sp = robot.stage(0).segment;
    const double rho = sp.pitch_radius + sp.secondary.od;
    obstacles[0].kind = ObstacleKind::kSphere;
    obstacles[0].radius = 0.005;
    obstacles[0].center = Vec3(rho + 0.005 - 0.0003, 0.0, 0.5 * sp.length);  // 0.3 mm in
    obstacles[0].mu = mu;
    for (auto& m : in.mode) m = ActuatorMode::kForce;
    in.obstacles = &obstacles;
    solver.solve_cold(in);
    solver.solve(in);  // the contact found without friction is now stuck at its anchor
    pressed = solver.state();
    p0 = solver.result().contacts.at(0).p_W;
  }
  const StaticsResult& push(double fy) {
    solver.set_state(pressed);
    in.tip_wrench_W[1] = fy;
    return solver.solve(in);
  }
};

TEST(PlantContact, TangentiallyPushedContactSticksBelowMuTimesNormalForceAndSlipsAbove) {
  const double mu = 0.3;
  FrictionCase c(mu);
  const StaticsResult& r0 = c.solver.result();
  ASSERT_TRUE(r0.converged);
  ASSERT_EQ(r0.contacts.size(), 1u);
  EXPECT_EQ(r0.contacts[0].friction, kContactStick);
  const double lambda0 = r0.contacts[0].normal_force;
  EXPECT_GT(lambda0, 0.01);
  EXPECT_LT(r0.contacts[0].friction_W.norm(), 1e-9);

  // Stuck: the contact point stays, the friction force grows linearly with the push.
  const double probe = 0.1 * mu * lambda0;
  const StaticsResult& r1 = c.push(probe);
  ASSERT_TRUE(r1.converged);
  ASSERT_EQ(r1.contacts.size(), 1u);
  EXPECT_EQ(r1.contacts[0].friction, kContactStick);
  EXPECT_LT((r1.contacts[0].p_W - c.p0).norm(), 1e-9);
  const double ratio = r1.contacts[0].friction_W.norm() / probe;  // friction per unit push
  EXPECT_GT(ratio, 0.5);
  EXPECT_LT(r1.contacts[0].friction_W.y(), 0.0);  // opposes the push
  // The push at which the stuck force reaches mu lambda.
  const double f_slip = mu * r1.contacts[0].normal_force / ratio;

  const StaticsResult& below = c.push(0.9 * f_slip);
  ASSERT_TRUE(below.converged);
  ASSERT_EQ(below.contacts.size(), 1u);
  EXPECT_EQ(below.contacts[0].friction, kContactStick);
  EXPECT_LE(below.contacts[0].friction_W.norm(), mu * below.contacts[0].normal_force);
  EXPECT_LT((below.contacts[0].p_W - c.p0).norm(), 1e-9);

  const StaticsResult& above = c.push(1.1 * f_slip);
  ASSERT_TRUE(above.converged);
  ASSERT_EQ(above.contacts.size(), 1u);
  EXPECT_EQ(above.contacts[0].friction, kContactSlip);
  EXPECT_NEAR(above.contacts[0].friction_W.norm(), mu * above.contacts[0].normal_force,
              1e-9 + 1e-9 * above.contacts[0].normal_force);
  EXPECT_GT(above.contacts[0].p_W.y() - c.p0.y(), 1e-6);  // slid along the push
  EXPECT_LE(above.residual, 1e-9);
}

TEST(PlantContact, FrictionlessContactSlidesUnderAnyTangentialPush) {
  FrictionCase c(0.0);
  const StaticsResult& r = c.push(0.002);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.contacts.size(), 1u);
  EXPECT_EQ(r.contacts[0].friction, kContactFrictionless);
  EXPECT_LT(r.contacts[0].friction_W.norm(), 1e-12);
  EXPECT_GT(r.contacts[0].p_W.y() - c.p0.y(), 1e-6);
}

// A rod across segment 1 of the straight bajo3seg, midway between two RK4 nodes, 0.3 mm into the
// body there while both nodes are clear by about 0.5 mm: the contact is found where the rod
// is (the search runs between the nodes), and the solution does not penetrate.
TEST(PlantContact, RodBetweenTwoNodesIsFoundWhereItTouches) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const StaticsOptions options;
  const model::SegmentParams& sp = robot.stage(0).segment;
  const double h = sp.length / options.steps_per_segment;
  const double rho = sp.pitch_radius + sp.secondary.od;
  const double Rr = 0.002, depth = 0.0003, s_rod = 2.5 * h;
  std::vector<Obstacle> obstacles(1);
  obstacles[0].kind = ObstacleKind::kCylinder;
  obstacles[0].radius = Rr;
  obstacles[0].axis = Vec3::UnitY();
  StaticsSolver solver(robot, options);
  StaticsInput in = solver.make_input();
  solver.solve_cold(in);  // straight, no obstacle yet
  const Vec3 p_mid = robot.X_WB().p + robot.X_WB().R * Vec3(0.0, 0.0, s_rod);
  const Vec3 x_W = robot.X_WB().R.col(0);
  obstacles[0].center = p_mid + (rho + Rr - depth) * x_W;
  Vec3 nrm;
  for (int j : {2, 3}) {
    const double g = obstacle_gap(obstacles[0], solver.result().nodes[static_cast<size_t>(j)].p, rho, nrm);
    ASSERT_GT(g, 4e-4) << "node " << j << " must be clear for this test";
  }
  EXPECT_NEAR(solver.penetration(obstacles[0]), depth, 1e-6);  // measured between the nodes

  in.obstacles = &obstacles;
  const StaticsResult& r = solver.solve(in);
  ASSERT_TRUE(r.converged);
  ASSERT_EQ(r.contacts.size(), 1u) << "the rod between the nodes was not found";
  EXPECT_EQ(r.contacts[0].stage, 0);
  EXPECT_NEAR(r.contacts[0].sigma, s_rod, 0.05 * h);
  EXPECT_GT(r.contacts[0].normal_force, 0.0);
  EXPECT_NEAR(r.contacts[0].gap, 0.0, 1e-9);
  EXPECT_LE(solver.penetration(obstacles[0]), 1e-6);
}

// A sphere beside the last cell of the straight bajo3seg, 0.3 mm into the body, moved along the
// robot past its tip and back, one warm solve per 0.25 mm. The contact slides with it to the
// tip, is held there while the sphere's closest point lies beyond the body, and follows it back
// once it is over the body again; every solve converges.
TEST(PlantContact, ContactSlidesToTheTipIsHeldThereAndComesBack) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const int seg3 = robot.stage_index("seg3");
  const model::SegmentParams& sp = robot.stage(seg3).segment;
  const double rho = sp.pitch_radius + sp.secondary.od;
  const double L = robot.stage(0).segment.length + robot.stage(1).segment.length + sp.length;
  const double Rs = 0.005;
  StaticsSolver solver(robot, StaticsOptions{});
  StaticsInput in = solver.make_input();
  std::vector<Obstacle> obstacles(1);
  obstacles[0].kind = ObstacleKind::kSphere;
  obstacles[0].radius = Rs;
  in.obstacles = &obstacles;
  const Pose& B = robot.X_WB();
  auto place = [&](double z) { obstacles[0].center = B.p + B.R * Vec3(rho + Rs - 0.0003, 0.0, z); };
  place(L - 0.008);
  solver.solve_cold(in);
  std::vector<double> zs;
  for (double z = L - 0.008; z <= L + 0.0015; z += 0.00025) zs.push_back(z);
  for (size_t i = zs.size(); i-- > 0;) zs.push_back(zs[i]);
  int held = 0, followed = 0;
  for (double z : zs) {
    place(z);
    solver.invalidate_records();  // the sphere moved in place
    const StaticsResult& r = solver.solve(in);
    ASSERT_TRUE(r.converged) << "sphere at z = L + " << (z - L) * 1e3 << " mm";
    ASSERT_EQ(r.contacts.size(), 1u) << "sphere at z = L + " << (z - L) * 1e3 << " mm";
    const ContactResult& c = r.contacts[0];
    EXPECT_EQ(c.stage, seg3);
    EXPECT_LE(c.sigma, sp.length + 1e-12);
    EXPECT_NEAR(c.gap, 0.0, 1e-9);
    EXPECT_GT(c.normal_force, 0.0);
    if (z > L + 0.0005) {  // beyond the tip: held at the tip
      EXPECT_DOUBLE_EQ(c.sigma, sp.length);
      ++held;
    } else if (z < L - 0.003) {  // over the body: at the sphere (the tip bends away a little)
      EXPECT_NEAR(c.sigma, z - (L - sp.length), 0.0005);
      ++followed;
    }
  }
  EXPECT_GE(held, 4);
  EXPECT_GE(followed, 20);
}

}  // namespace
}  // namespace tendril::sim
