// The hal robot interface: named interfaces, validated commands that keep the last safe
// setpoints, and a read/write cycle without allocation.

#include "tendril/hal/robot_interface.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tendril/model/error.hpp"
#include "tendril/testing/alloc_counter.hpp"

namespace tendril::hal {
namespace {

// A minimal robot: echoes position setpoints into the encoders.
class EchoRobot : public RobotInterface {
 public:
  EchoRobot() {
    declare_joints({"seg1.b1", "seg1.b2", "insertion"});
    declare_tracker("tracker.seg1", false);
    declare_force_torque("tip_ft");
    held_ = VecX::Zero(3);
  }
  void read(double time, double) override {
    for (int j = 0; j < num_joints(); ++j) mutable_state().set(joint_state_index(j), held_[j]);
    Pose X;
    X.p = Vec3(1, 2, 3);
    set_tracker_state(0, X, true, time);
  }
  void write(double, double) override { position_commands(held_); }

 private:
  VecX held_;
};

TEST(RobotInterface, NamesFollowRos2ControlConventions) {
  EchoRobot r;
  EXPECT_EQ(r.state().name(r.state().index("seg1.b2/position")), "seg1.b2/position");
  EXPECT_GE(r.state().find("seg1.b1/velocity"), 0);
  EXPECT_GE(r.state().find("insertion/effort"), 0);
  EXPECT_GE(r.command().find("seg1.b1/position"), 0);
  EXPECT_GE(r.command().find("seg1.b1/effort"), 0);
  EXPECT_GE(r.state().find("tracker.seg1/orientation.w"), 0);
  EXPECT_GE(r.state().find("tip_ft/torque.z"), 0);
  EXPECT_EQ(r.state().find("seg9.b1/position"), -1);
  EXPECT_THROW(r.state().index("seg9.b1/position"), InputError);
}

TEST(RobotInterface, ReadWriteCycleMovesSetpointsToMeasurementsWithoutAllocation) {
  EchoRobot r;
  VecX q(3), out(3);
  q << 0.001, -0.002, 0.01;
  testing::AllocationScope scope;
  r.set_position_commands(q);
  r.write(0.0, 1e-3);
  r.read(0.001, 1e-3);
  r.joint_positions(out);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(out, q);
  Pose X;
  EXPECT_TRUE(r.tracker_pose(0, X));
  EXPECT_EQ(X.p, Vec3(1, 2, 3));
}

TEST(RobotInterface, BadCommandsThrowAndLeaveTheLastSafeSetpoints) {
  EchoRobot r;
  VecX q(3), held(3);
  q << 0.001, 0.002, 0.003;
  r.set_position_commands(q);
  VecX bad = q;
  bad[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(r.set_position_commands(bad), InputError);
  bad[1] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(r.set_position_commands(bad), InputError);
  EXPECT_THROW(r.set_position_commands(VecX::Zero(2)), InputError);
  EXPECT_THROW(r.set_command(99, 0.0), InputError);
  r.set_effort_limit(5.0);
  EXPECT_THROW(r.set_effort_commands(VecX::Constant(3, 6.0)), InputError);
  r.position_commands(held);
  EXPECT_EQ(held, q);
  try {
    r.set_position_commands(bad);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("seg1.b2/position"), std::string::npos);
  }
  EXPECT_THROW(r.set_mode(3, CommandMode::kEffort), InputError);
}

}  // namespace
}  // namespace tendril::hal
