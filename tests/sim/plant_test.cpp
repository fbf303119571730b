// The plant behind the hal interface: read -> update -> write cycle, servo lag, safe
// rejection of bad commands, determinism, no allocation per tick.

#include "tendril/sim/plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::sim {
namespace {

TEST(Plant, DeclaresRos2ControlStyleInterfaces) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  Plant plant(robot, PlantOptions{}, 1);
  EXPECT_EQ(plant.num_joints(), 9);
  EXPECT_GE(plant.state().find("seg1.b1/position"), 0);
  EXPECT_GE(plant.state().find("seg1.b1/effort"), 0);
  EXPECT_GE(plant.command().find("seg3.b3/position"), 0);
  EXPECT_GE(plant.command().find("seg3.b3/effort"), 0);
  EXPECT_GE(plant.state().find("tracker.seg2/position.x"), 0);
  EXPECT_GE(plant.state().find("tracker.base/orientation.w"), 0);
  EXPECT_GE(plant.state().find("tip_ft/force.x"), 0);
  EXPECT_EQ(plant.trackers().size(), 4u);  // base and the three end disks
}

TEST(Plant, ServoFollowsASetpointWithLagAndTheTipMoves) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  Plant plant(robot, PlantOptions{}, 1);
  VecX q = VecX::Zero(9);
  q[0] = -0.002;
  q[1] = q[2] = 0.001;
  plant.set_position_commands(q);
  plant.write(0.0, 1e-3);
  VecX pos(9);
  plant.step(1e-3);
  plant.read(plant.time(), 1e-3);
  plant.joint_positions(pos);
  EXPECT_LT(std::abs(pos[0]), 1e-4);  // one tick later the servo has barely moved
  for (int k = 0; k < 1000; ++k) plant.step(1e-3);
  plant.read(plant.time(), 1e-3);
  plant.joint_positions(pos);
  EXPECT_NEAR(pos[0], q[0], 2e-7);  // settled to the encoder resolution
  EXPECT_TRUE(plant.equilibrium().converged);
  EXPECT_GT(plant.equilibrium().tip.p.x(), 0.01);  // segment 1 bent toward +x
  VecX load(9);
  plant.joint_efforts(load);
  EXPECT_GT(load[0], 1.0);  // the pulled backbone's load cell reads a tension
}

TEST(Plant, RejectedCommandKeepsTheLastSafeSetpoints) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  Plant plant(robot, PlantOptions{}, 1);
  VecX q = VecX::Constant(9, 0.0005);
  plant.set_position_commands(q);
  VecX bad = q;
  bad[4] = std::nan("");
  EXPECT_THROW(plant.set_position_commands(bad), InputError);
  EXPECT_THROW(plant.set_position_commands(VecX::Zero(8)), InputError);
  VecX held(9);
  plant.position_commands(held);
  EXPECT_EQ(held, q);
  plant.set_position_limits(VecX::Constant(9, -0.001), VecX::Constant(9, 0.001));
  bad = q;
  bad[0] = 0.002;
  EXPECT_THROW(plant.set_position_commands(bad), InputError);
  plant.position_commands(held);
  EXPECT_EQ(held, q);
}

TEST(Plant, SameSeedSameCommandsGiveIdenticalMeasurements) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  auto run = [&](std::uint64_t seed) {
    Plant plant(robot, PlantOptions{}, seed);
    std::vector<double> log;
    VecX q = VecX::Zero(9), pos(9), load(9);
    for (int k = 0; k < 200; ++k) {
      q[3] = 0.002 * std::sin(0.01 * k);
      plant.read(plant.time(), 1e-3);
      plant.set_position_commands(q);
      plant.write(plant.time(), 1e-3);
      plant.step(1e-3);
      plant.joint_positions(pos);
      plant.joint_efforts(load);
      for (int i = 0; i < 9; ++i) log.push_back(load[i]);
      for (int i = 0; i < plant.state().size(); ++i) log.push_back(plant.state().value(i));
    }
    return log;
  };
  const std::vector<double> a = run(3), b = run(3), c = run(4);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)), 0);
  EXPECT_NE(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)), 0);
}

TEST(Plant, ATickAllocatesNothing) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  Plant plant(robot, PlantOptions{}, 1);
  VecX q = VecX::Zero(9);
  for (int k = 0; k < 20; ++k) plant.step(1e-3);
  q[0] = -0.001;
  testing::AllocationScope scope;
  for (int k = 0; k < 50; ++k) {
    plant.read(plant.time(), 1e-3);
    plant.set_position_commands(q);
    plant.write(plant.time(), 1e-3);
    plant.step(1e-3);
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(Plant, ForceModeZeroEffortLetsABackboneSlide) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  Plant plant(robot, PlantOptions{}, 1);
  for (int j = 0; j < plant.num_joints(); ++j) {
    if (robot.actuators()[static_cast<size_t>(j)].kind == model::ActuatorKind::kBackbone) {
      plant.set_mode(j, hal::CommandMode::kEffort);
    }
  }
  plant.write(0.0, 1e-3);
  Vec6 F = Vec6::Zero();
  F[0] = 0.02;
  plant.set_tip_wrench(F);
  plant.step(1e-3);
  EXPECT_TRUE(plant.equilibrium().converged);
  EXPECT_GT(plant.equilibrium().tip.p.x(), 0.0);  // the free rod bends under the tip force
  EXPECT_LT(plant.equilibrium().backbone_tension.cwiseAbs().maxCoeff(), 1e-9);
}

// An obstacle that appears where the body is starts retracted by the penetration and moves in
// over obstacle_approach_time: no node ever penetrates its current surface, and at the end it
// stands at its place with the body pushed aside. When it disappears the body springs back.
TEST(Plant, ObstacleAppearsWithoutPenetrationAndDisappearsReleasingTheBody) {
  // A sphere 1 mm into segment 2 at a node (mid-length) and midway between two nodes; the
  // penetration is measured along the whole centreline, between the nodes too.
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const model::SegmentParams& s2 = robot.stage(1).segment;
  const double rho = s2.pitch_radius + s2.secondary.od;
  const double h = s2.length / StaticsOptions{}.steps_per_segment;
  for (const double offset : {0.0, 0.5 * h}) {
    SCOPED_TRACE(offset == 0.0 ? "at a node" : "between two nodes");
    const double z = robot.stage(0).segment.length + 0.5 * s2.length + offset;
    PlantOptions opt;
    opt.tracker_on_base = opt.tracker_on_segments = false;
    Obstacle ball;
    ball.kind = ObstacleKind::kSphere;
    ball.radius = 0.005;
    ball.center = robot.X_WB().transform(Vec3(rho + 0.005 - 0.001, 0.0, z));  // 1 mm into the body
    ball.present = false;
    opt.obstacles = {ball};
    opt.obstacle_approach_time = 0.05;
    Plant plant(robot, opt, 3);
    plant.step(0.01);
    ASSERT_TRUE(plant.equilibrium().contacts.empty());
    const Vec3 tip_free = plant.equilibrium().tip.p;
    const double depth0 = plant.solver().penetration(plant.obstacles()[0]);
    EXPECT_NEAR(depth0, 0.001, 2e-5);

    plant.set_obstacle_present(0, true);
    EXPECT_TRUE(plant.obstacle_present(0));
    EXPECT_GT(plant.obstacles()[0].retract, depth0);
    double worst = 0.0;  // deepest penetration of the obstacle as it stands at each tick
    for (int k = 0; k < 100; ++k) {
      plant.step(1e-3);
      ASSERT_TRUE(plant.equilibrium().converged) << "tick " << k;
      const Obstacle& o = plant.obstacles()[0];
      // penetration() takes the obstacle where it ends up; its current surface is `retract` out.
      worst = std::max(worst, plant.solver().penetration(o) - o.retract);
    }
    EXPECT_LE(worst, 1e-6);
    EXPECT_EQ(plant.obstacles()[0].retract, 0.0);
    ASSERT_EQ(plant.equilibrium().contacts.size(), 1u);
    EXPECT_LE(plant.solver().penetration(plant.obstacles()[0]), 1e-6);
    EXPECT_GT((plant.equilibrium().tip.p - tip_free).norm(), 5e-4);  // pushed aside

    plant.set_obstacle_present(0, false);
    plant.step(1e-3);
    EXPECT_TRUE(plant.equilibrium().converged);
    EXPECT_TRUE(plant.equilibrium().contacts.empty());
    EXPECT_LT((plant.equilibrium().tip.p - tip_free).norm(), 1e-6);
    EXPECT_THROW(plant.set_obstacle_present(1, true), InputError);
  }
}

// A soft block that appears over the probe sphere starts retracted by the probe's penetration
// too: the probe force then grows over obstacle_approach_time instead of jumping.
TEST(Plant, ObstacleAppearingOverTheProbeMovesInWithoutAForceJump) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  PlantOptions opt;
  opt.tracker_on_base = opt.tracker_on_segments = false;
  opt.statics.probe_radius = 0.005;
  opt.obstacle_approach_time = 0.05;
  Vec3 tip_free;
  {
    Plant free(robot, opt, 3);
    free.step(0.01);
    tip_free = free.equilibrium().tip.p;
  }
  Obstacle block;  // soft, top face (normal -x) 1.5 mm inside the probe sphere
  block.kind = ObstacleKind::kBlock;
  block.size = Vec3(0.04, 0.03, 0.02);
  block.stiffness = 300.0;
  block.X_WT.R = Eigen::AngleAxisd(-0.5 * M_PI, Vec3::UnitY()).toRotationMatrix();
  block.X_WT.p = Vec3(tip_free.x() + 0.005 - 0.0015, tip_free.y(), tip_free.z());
  block.present = false;
  opt.obstacles = {block};
  Plant plant(robot, opt, 3);
  plant.step(0.01);
  ASSERT_EQ(plant.equilibrium().probe_force_W.norm(), 0.0);
  EXPECT_NEAR(plant.solver().penetration(plant.obstacles()[0]), 0.0015, 1e-6);
  plant.set_obstacle_present(0, true);
  EXPECT_GT(plant.obstacles()[0].retract, 0.0015);
  double largest_step = 0.0;
  Vec3 F_prev = Vec3::Zero();
  for (int k = 0; k < 100; ++k) {
    plant.step(1e-3);
    ASSERT_TRUE(plant.equilibrium().converged) << "tick " << k;
    const Vec3 F = plant.equilibrium().probe_force_W;
    largest_step = std::max(largest_step, (F - F_prev).norm());
    F_prev = F;
  }
  EXPECT_EQ(plant.obstacles()[0].retract, 0.0);
  EXPECT_GT(F_prev.norm(), 0.05);  // it presses at the end (the robot gives way by part of 1.5 mm)
  // 50 steps of 1.5 mm / 50 at 300 N/m: at most 9 mN per tick (the robot gives way too).
  EXPECT_LT(largest_step, 300.0 * 0.0015 / 50.0 * 1.2);
}

}  // namespace
}  // namespace tendril::sim
