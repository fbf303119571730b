// Robot: index tables (coordinates, backbones, actuators) and the structural checks.
#include "tendril/model/robot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::model {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Length change of a backbone in the segments it crosses for bends Theta_k, delta_k
/// (indexed by stage): sum_k r cos(delta_k + phi) Theta_k (V.24 sign: positive = longer).
double backbone_length_change(const Backbone& b, const std::vector<double>& Theta,
                              const std::vector<double>& delta) {
  double dl = 0.0;
  for (int s : b.through) {
    dl += b.radius * std::cos(delta[static_cast<size_t>(s)] + b.angle) *
          Theta[static_cast<size_t>(s)];
  }
  return dl;
}

RobotDescription one_segment(int backbones) {
  RobotDescription d;
  d.name = "r";
  d.source = "test";
  Stage st;
  st.type = StageType::kSegment;
  st.name = "s";
  st.segment.length = 0.02;
  st.segment.pitch_radius = 0.002;
  st.segment.disks = 5;
  st.segment.primary.od = 0.0005;
  st.segment.secondary.od = 0.0004;
  for (int i = 0; i < backbones; ++i)
    st.segment.backbone_angles.push_back(2.0 * kPi * i / backbones);
  d.stages.push_back(st);
  return d;
}

/// The InputError message of constructing a Robot, or "" if it is accepted.
std::string robot_error(RobotDescription d) {
  try {
    Robot robot(std::move(d));
  } catch (const InputError& e) { return e.what(); }
  return "";
}

void expect_error(const RobotDescription& d, const std::string& fragment) {
  const std::string msg = robot_error(d);
  ASSERT_FALSE(msg.empty()) << "accepted; expected: " << fragment;
  EXPECT_NE(msg.find(fragment), std::string::npos) << "expected: " << fragment << "\n got: " << msg;
}

TEST(RobotBackbones, DistalBackbonesPassThroughEveryProximalSegment) {
  const Robot robot = builtin_robot("bajo3seg");
  ASSERT_EQ(robot.backbones().size(), 9u);
  for (const Backbone& b : robot.backbones()) {
    std::vector<int> expected;
    for (int s = 0; s <= b.stage; ++s) expected.push_back(s);
    EXPECT_EQ(b.through, expected) << "backbone of stage " << b.stage;
    EXPECT_EQ(b.radius, 0.003);
    EXPECT_EQ(b.sign, 1.0);
  }
  for (int i = 6; i < 9; ++i) {
    EXPECT_EQ(robot.backbones()[static_cast<size_t>(i)].through, (std::vector<int>{0, 1, 2}));
  }
  // One actuator per backbone, in order, each driving its backbone with +q.
  ASSERT_EQ(robot.num_q(), 9);
  for (int a = 0; a < 9; ++a) {
    EXPECT_EQ(robot.actuators()[static_cast<size_t>(a)].backbones, std::vector<int>{a});
    EXPECT_EQ(robot.backbones()[static_cast<size_t>(a)].actuator, a);
  }
}

TEST(RobotBackbones, BackbonesPassThroughAPassiveStem) {
  const Robot robot = builtin_robot("transnasal");
  // Stages: stem (0), insertion (1), seg1 (2), seg2 (3).
  for (const Backbone& b : robot.backbones()) {
    if (b.stage == 2) {
      EXPECT_EQ(b.through, (std::vector<int>{0, 2}));
    } else {
      EXPECT_EQ(b.through, (std::vector<int>{0, 2, 3}));
    }
  }
  EXPECT_EQ(robot.backbones().size(), 6u);
  EXPECT_EQ(robot.segment_stages(), (std::vector<int>{0, 2, 3}));
}

TEST(RobotBackbones, IrepCouplingAndWristLineReproduceVI11ToVI18) {
  const Robot robot = builtin_robot("irep");
  // Stages: parallel (0), seg1 (1), seg2 (2), wrist (3), gripper (4).
  const double r = robot.stage(1).segment.pitch_radius;
  const double r_w = robot.stage(3).wrist.radius;
  ASSERT_EQ(robot.num_q(), 7);
  // Opposing backbones share an actuator: the first with +q, the opposite one with -q.
  const Actuator& a4 = robot.actuators()[2];
  ASSERT_EQ(a4.backbones.size(), 2u);
  EXPECT_EQ(robot.backbones()[static_cast<size_t>(a4.backbones[0])].sign, 1.0);
  EXPECT_EQ(robot.backbones()[static_cast<size_t>(a4.backbones[1])].sign, -1.0);
  const Actuator& wrist = robot.actuators()[6];
  EXPECT_EQ(wrist.kind, ActuatorKind::kWrist);
  ASSERT_EQ(wrist.backbones.size(), 1u);
  EXPECT_EQ(robot.backbones()[static_cast<size_t>(wrist.backbones[0])].through,
            (std::vector<int>{1, 2}));

  std::mt19937_64 rng(20131213);
  std::uniform_real_distribution<double> theta(0.0, kPi / 2.0), delta(-kPi, kPi),
      gamma(-kPi / 3.0, kPi / 3.0);
  for (int trial = 0; trial < 1000; ++trial) {
    std::vector<double> Theta(5, 0.0), dlt(5, 0.0);
    Theta[1] = theta(rng) - kTheta0;
    Theta[2] = theta(rng) - kTheta0;
    dlt[1] = delta(rng);
    dlt[2] = delta(rng);
    const double g = gamma(rng);
    std::vector<double> q;
    for (int a = 2; a < 6; ++a) {
      const Actuator& act = robot.actuators()[static_cast<size_t>(a)];
      // Every backbone of the group moves by sign * q.
      const Backbone& first = robot.backbones()[static_cast<size_t>(act.backbones[0])];
      const Backbone& second = robot.backbones()[static_cast<size_t>(act.backbones[1])];
      const double q_first = first.sign * backbone_length_change(first, Theta, dlt);
      EXPECT_NEAR(second.sign * backbone_length_change(second, Theta, dlt), q_first, 1e-15);
      q.push_back(q_first);
    }
    const double c1 = std::cos(dlt[1]), s1 = std::sin(dlt[1]), c2 = std::cos(dlt[2]),
                 s2 = std::sin(dlt[2]);
    EXPECT_NEAR(q[0], r * Theta[1] * c1, 1e-15);                     // VI.11
    EXPECT_NEAR(q[1], -r * Theta[1] * s1, 1e-15);                    // VI.12
    EXPECT_NEAR(q[2], r * (Theta[1] * c1 + Theta[2] * c2), 1e-15);   // VI.13
    EXPECT_NEAR(q[3], -r * (Theta[1] * s1 + Theta[2] * s2), 1e-15);  // VI.14
    // The wrist drive line: its length change in the segments is the (q4 - q5) term of VI.15
    // for each segment, i.e. the integral of the rows J_w1, J_w2 of VI.16-VI.18 (times r).
    const Backbone& line = robot.backbones()[static_cast<size_t>(wrist.backbones[0])];
    const double q8 = r_w * g + backbone_length_change(line, Theta, dlt);
    EXPECT_NEAR(q8, r * (Theta[1] * (c1 + s1) + Theta[2] * (c2 + s2)) + r_w * g, 1e-15);
  }
}

TEST(RobotIndex, CoordinatesAreSlicesInChainOrder) {
  const Robot robot = builtin_robot("irep");
  int psi = 0, q = 0;
  for (const Stage& st : robot.stages()) {
    EXPECT_EQ(st.psi_offset, psi) << st.name;
    EXPECT_EQ(st.q_offset, q) << st.name;
    psi += st.psi_count;
    q += st.q_count;
  }
  EXPECT_EQ(psi, robot.num_psi());
  EXPECT_EQ(q, robot.num_q());
  EXPECT_EQ(robot.psi_index("seg2.delta"), 5);
  EXPECT_THROW(robot.psi_index("seg3.theta"), InputError);
  // Home: straight segments, everything else at 0 clamped into its limits.
  EXPECT_EQ(robot.psi_home()[2], kTheta0);
  EXPECT_EQ(robot.psi_home()[0], 0.0);
  EXPECT_EQ(robot.psi_min()[0], -0.005);
  EXPECT_EQ(robot.psi_max()[0], 0.015);
}

TEST(RobotChecks, AcceptsAValidSegment) { EXPECT_EQ(robot_error(one_segment(3)), ""); }

TEST(RobotChecks, ActiveSegmentNeedsThreeBackbones) {
  expect_error(one_segment(2), "stages[0].backbone_angles: an active segment needs at least 3");
}

TEST(RobotChecks, CoupledBackbonesMustBeOpposite) {
  RobotDescription d = one_segment(4);
  d.stages[0].segment.actuators = {{0, 1}, {2, 3}};
  expect_error(d, "stages[0].actuators[0]: coupled backbones must be diametrically opposite");
  d.stages[0].segment.actuators = {{0, 2}, {1, 3}};
  EXPECT_EQ(robot_error(d), "");
}

TEST(RobotChecks, ABackboneIsDrivenExactlyOnce) {
  RobotDescription d = one_segment(4);
  d.stages[0].segment.actuators = {{0, 2}, {1, 3}, {2}};
  expect_error(d, "backbone 3 is driven by two actuators");
  d.stages[0].segment.actuators = {{0, 2}, {1}};
  expect_error(d, "stages[0].actuators: backbone 4 has no actuator");
  d.stages[0].segment.actuators = {{0, 2}, {1, 5}};
  expect_error(d, "backbone 6 does not exist");
  d.stages[0].segment.actuators = {{0, 2}, {1, 3}, {}};
  expect_error(d, "an actuator group needs at least one backbone");
}

TEST(RobotChecks, PassiveSegmentHasNoBackbones) {
  RobotDescription d = one_segment(3);
  d.stages[0].segment.passive = true;
  expect_error(d, "a passive segment has no backbones of its own");
  d.stages[0].segment.backbone_angles.clear();
  EXPECT_EQ(robot_error(d), "");
}

TEST(RobotChecks, NoSegmentAfterAWristOrTool) {
  RobotDescription d = one_segment(3);
  Stage tool;
  tool.type = StageType::kToolOffset;
  tool.name = "tool";
  d.stages.insert(d.stages.begin(), tool);
  expect_error(d, "stages[1].type: a continuum segment cannot follow a wrist roll or tool offset");
}

TEST(RobotChecks, StageNamesAreUniqueAndNonEmpty) {
  RobotDescription d = one_segment(3);
  d.stages.push_back(d.stages[0]);
  expect_error(d, "stages[1].name: duplicate stage name 's'");
  d.stages.pop_back();
  d.stages[0].name = "";
  expect_error(d, "stages[0].name: must not be empty");
}

TEST(RobotChecks, ToolOffsetMustBeARotation) {
  RobotDescription d = one_segment(3);
  Stage tool;
  tool.type = StageType::kToolOffset;
  tool.name = "tool";
  tool.tool.X.R = Mat3::Identity();
  tool.tool.X.R(2, 2) = -1.0;
  d.stages.push_back(tool);
  expect_error(d, "stages[1].rotation: is not a rotation matrix");
}

TEST(RobotChecks, LimitsAndAxes) {
  RobotDescription d = one_segment(3);
  d.stages[0].segment.theta_min = d.stages[0].segment.theta_max;
  expect_error(d, "stages[0].theta_min: must be below theta_max");
  d = one_segment(3);
  Stage ins;
  ins.type = StageType::kInsertion;
  ins.name = "ins";
  ins.insertion.axis = Vec3::Zero();
  d.stages.push_back(ins);
  expect_error(d, "stages[1].axis: must be a non-zero vector");
  d.stages[1].insertion.axis = Vec3(0, 0, 3);
  const Robot robot(d);
  EXPECT_EQ(robot.stage(1).insertion.axis, Vec3::UnitZ());
}

TEST(RobotChecks, EachRobotHasItsOwnIdentity) {
  const Robot a(one_segment(3));
  const Robot b(one_segment(3));
  EXPECT_NE(a.id(), b.id());
}

}  // namespace
}  // namespace tendril::model
