#pragma once
// The robot interface between the control stack and a robot (real actuation unit or plant),
// shaped like ros2_control: named state interfaces ("seg1.b1/position", "seg1.b1/effort",
// "tracker.seg1/position.x", "tip_ft/force.x") and command interfaces ("seg1.b1/position",
// "seg1.b1/effort"), exchanged in a read -> update -> write cycle.
//
//   robot.read(t, dt);                         // robot -> state interfaces
//   ... controllers read robot.state(), compute ...
//   robot.set_position_commands(q_setpoint);   // validated: InputError, last safe kept
//   robot.write(t, dt);                        // command interfaces -> robot
//
// Every buffer is sized when the interfaces are declared; the cycle allocates nothing.

#include <string>
#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::hal {

/// Named scalar interfaces with preallocated values (a ros2_control StateInterface /
/// CommandInterface list).
class InterfaceTable {
 public:
  /// Declares an interface; returns its index. Setup only (allocates). Throws InputError on
  /// a duplicate name.
  int add(const std::string& name, double initial = 0.0);
  /// Index of an interface; throws InputError naming it if there is none.
  int index(const std::string& name) const;
  /// Index of an interface, or -1.
  int find(const std::string& name) const;
  int size() const { return static_cast<int>(names_.size()); }
  const std::string& name(int i) const { return names_[static_cast<size_t>(i)]; }
  const std::vector<std::string>& names() const { return names_; }
  double value(int i) const { return values_[i]; }
  void set(int i, double v) { values_[i] = v; }
  const VecX& values() const { return values_; }

 private:
  std::vector<std::string> names_;
  VecX values_;
};

/// How an actuator is commanded: a position setpoint or an effort (force-mode line force).
enum class CommandMode { kPosition, kEffort };

/// Indices of the state interfaces of one 6-DoF (or 5-DoF) tracker sensor.
struct TrackerInterfaces {
  std::string name;       ///< e.g. "tracker.seg1"
  int position = -1;      ///< first of position.x, .y, .z [m], world frame
  int orientation = -1;   ///< first of orientation.x, .y, .z, .w (unit quaternion)
  int valid = -1;         ///< 1 when the last sample is valid, 0 on a dropout
  int stamp = -1;         ///< time the sample was taken [s]
  bool five_dof = false;  ///< roll about the sensor z axis is not observable (reported 0)
};

/// Abstract robot: a real actuation unit and the simulated plant implement read() and write().
class RobotInterface {
 public:
  virtual ~RobotInterface() = default;

  /// Copies the robot's latest measurements into the state interfaces.
  virtual void read(double time, double period) = 0;
  /// Sends the command interfaces (and modes) to the robot.
  virtual void write(double time, double period) = 0;

  const InterfaceTable& state() const { return state_; }
  const InterfaceTable& command() const { return command_; }

  /// Actuator (joint) names in q order, e.g. "seg1.b1", "insertion".
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  int num_joints() const { return static_cast<int>(joint_names_.size()); }

  /// Sets every position setpoint (m values, SI). Throws InputError naming the interface on a
  /// wrong size, a non-finite value or a value outside the joint's limits; then nothing
  /// changes, the last safe setpoints stay.
  void set_position_commands(const Eigen::Ref<const VecX>& q);
  /// Sets every effort setpoint (m values [N]); same validation as above.
  void set_effort_commands(const Eigen::Ref<const VecX>& effort);
  /// Sets one command interface by index; same validation.
  void set_command(int command_index, double value);
  /// Chooses position or effort mode for one joint. Throws InputError for a bad index.
  void set_mode(int joint, CommandMode mode);
  CommandMode mode(int joint) const { return modes_[static_cast<size_t>(joint)]; }

  /// Position and effort setpoints as currently held (m).
  void position_commands(Eigen::Ref<VecX> out) const;
  void effort_commands(Eigen::Ref<VecX> out) const;
  /// Measured joint positions, velocities and efforts (m each) from the state interfaces.
  void joint_positions(Eigen::Ref<VecX> out) const;
  void joint_velocities(Eigen::Ref<VecX> out) const;
  void joint_efforts(Eigen::Ref<VecX> out) const;

  const std::vector<TrackerInterfaces>& trackers() const { return trackers_; }
  /// Pose of tracker k as last read (world frame); returns its valid flag.
  bool tracker_pose(int k, Pose& X_WS) const;
  /// Index of the first of "<ft>/force.x .. torque.z" (6 values), or -1 without F/T sensor.
  int ft_index() const { return ft_; }

  /// Limits applied to position setpoints (m each); default unbounded.
  void set_position_limits(const Eigen::Ref<const VecX>& lower, const Eigen::Ref<const VecX>& upper);
  /// Largest effort magnitude accepted [N]; default unbounded.
  void set_effort_limit(double max_abs);

 protected:
  /// Declares "<joint>/position|velocity|effort" states and "<joint>/position|effort"
  /// commands for every joint. Setup only.
  void declare_joints(const std::vector<std::string>& names);
  /// Declares the interfaces of a tracker sensor; returns its index in trackers().
  int declare_tracker(const std::string& name, bool five_dof);
  /// Declares "<name>/force.x..z" and "<name>/torque.x..z" states.
  void declare_force_torque(const std::string& name);

  InterfaceTable& mutable_state() { return state_; }
  int joint_state_index(int joint) const { return joint_state_[static_cast<size_t>(joint)]; }
  int joint_command_index(int joint) const { return joint_command_[static_cast<size_t>(joint)]; }
  void set_tracker_state(int k, const Pose& X_WS, bool valid, double stamp);

 private:
  void check_command(int command_index, double value) const;

  InterfaceTable state_, command_;
  std::vector<std::string> joint_names_;
  std::vector<int> joint_state_, joint_command_;  // first index per joint
  std::vector<CommandMode> modes_;
  std::vector<TrackerInterfaces> trackers_;
  VecX lower_, upper_;
  double effort_limit_ = 0.0;  // 0: unbounded
  int ft_ = -1;
};

}  // namespace tendril::hal
