#include "tendril/hal/robot_interface.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "tendril/model/error.hpp"

namespace tendril::hal {

int InterfaceTable::add(const std::string& name, double initial) {
  if (find(name) >= 0) throw InputError("hal: interface '" + name + "' is declared twice");
  names_.push_back(name);
  values_.conservativeResize(static_cast<Eigen::Index>(names_.size()));
  values_[values_.size() - 1] = initial;
  return static_cast<int>(names_.size()) - 1;
}

int InterfaceTable::find(const std::string& name) const {
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int InterfaceTable::index(const std::string& name) const {
  const int i = find(name);
  if (i < 0) throw InputError("hal: no interface named '" + name + "'");
  return i;
}

void RobotInterface::declare_joints(const std::vector<std::string>& names) {
  for (const std::string& n : names) {
    joint_names_.push_back(n);
    joint_state_.push_back(state_.add(n + "/position"));
    state_.add(n + "/velocity");
    state_.add(n + "/effort");
    joint_command_.push_back(command_.add(n + "/position"));
    command_.add(n + "/effort");
    modes_.push_back(CommandMode::kPosition);
  }
  const auto m = static_cast<Eigen::Index>(joint_names_.size());
  lower_ = VecX::Constant(m, -std::numeric_limits<double>::infinity());
  upper_ = VecX::Constant(m, std::numeric_limits<double>::infinity());
}

int RobotInterface::declare_tracker(const std::string& name, bool five_dof) {
  TrackerInterfaces t;
  t.name = name;
  t.five_dof = five_dof;
  t.position = state_.add(name + "/position.x");
  state_.add(name + "/position.y");
  state_.add(name + "/position.z");
  t.orientation = state_.add(name + "/orientation.x");
  state_.add(name + "/orientation.y");
  state_.add(name + "/orientation.z");
  state_.add(name + "/orientation.w", 1.0);
  t.valid = state_.add(name + "/valid");
  t.stamp = state_.add(name + "/stamp");
  trackers_.push_back(t);
  return static_cast<int>(trackers_.size()) - 1;
}

void RobotInterface::declare_force_torque(const std::string& name) {
  ft_ = state_.add(name + "/force.x");
  state_.add(name + "/force.y");
  state_.add(name + "/force.z");
  state_.add(name + "/torque.x");
  state_.add(name + "/torque.y");
  state_.add(name + "/torque.z");
}

void RobotInterface::set_tracker_state(int k, const Pose& X_WS, bool valid, double stamp) {
  const TrackerInterfaces& t = trackers_[static_cast<size_t>(k)];
  for (int i = 0; i < 3; ++i) state_.set(t.position + i, X_WS.p[i]);
  const Eigen::Quaterniond qt(X_WS.R);
  state_.set(t.orientation + 0, qt.x());
  state_.set(t.orientation + 1, qt.y());
  state_.set(t.orientation + 2, qt.z());
  state_.set(t.orientation + 3, qt.w());
  state_.set(t.valid, valid ? 1.0 : 0.0);
  state_.set(t.stamp, stamp);
}

bool RobotInterface::tracker_pose(int k, Pose& X_WS) const {
  const TrackerInterfaces& t = trackers_[static_cast<size_t>(k)];
  X_WS.p = Vec3(state_.value(t.position), state_.value(t.position + 1), state_.value(t.position + 2));
  Eigen::Quaterniond qt(state_.value(t.orientation + 3), state_.value(t.orientation),
                        state_.value(t.orientation + 1), state_.value(t.orientation + 2));
  X_WS.R = qt.normalized().toRotationMatrix();
  return state_.value(t.valid) > 0.5;
}

void RobotInterface::check_command(int c, double value) const {
  if (c < 0 || c >= command_.size()) {
    throw InputError("hal: command index " + std::to_string(c) + " out of range [0, " +
                     std::to_string(command_.size()) + ")");
  }
  const std::string& n = command_.name(c);
  if (!std::isfinite(value)) throw InputError("hal: " + n + ": setpoint is not a finite number");
  const int joint = c / 2;
  if (c % 2 == 0) {
    if (value < lower_[joint] || value > upper_[joint]) {
      throw InputError("hal: " + n + ": setpoint " + std::to_string(value) + " outside [" +
                       std::to_string(lower_[joint]) + ", " + std::to_string(upper_[joint]) + "]");
    }
  } else if (effort_limit_ > 0.0 && std::abs(value) > effort_limit_) {
    throw InputError("hal: " + n + ": effort " + std::to_string(value) + " exceeds the limit " +
                     std::to_string(effort_limit_));
  }
}

void RobotInterface::set_position_commands(const Eigen::Ref<const VecX>& q) {
  if (q.size() != num_joints()) {
    throw InputError("hal: position commands: expected " + std::to_string(num_joints()) +
                     " values, got " + std::to_string(q.size()));
  }
  for (int j = 0; j < num_joints(); ++j) check_command(joint_command_[static_cast<size_t>(j)], q[j]);
  for (int j = 0; j < num_joints(); ++j) command_.set(joint_command_[static_cast<size_t>(j)], q[j]);
}

void RobotInterface::set_effort_commands(const Eigen::Ref<const VecX>& f) {
  if (f.size() != num_joints()) {
    throw InputError("hal: effort commands: expected " + std::to_string(num_joints()) +
                     " values, got " + std::to_string(f.size()));
  }
  for (int j = 0; j < num_joints(); ++j) check_command(joint_command_[static_cast<size_t>(j)] + 1, f[j]);
  for (int j = 0; j < num_joints(); ++j) command_.set(joint_command_[static_cast<size_t>(j)] + 1, f[j]);
}

void RobotInterface::set_command(int c, double value) {
  check_command(c, value);
  command_.set(c, value);
}

void RobotInterface::set_mode(int joint, CommandMode mode) {
  if (joint < 0 || joint >= num_joints()) {
    throw InputError("hal: joint index " + std::to_string(joint) + " out of range [0, " +
                     std::to_string(num_joints()) + ")");
  }
  modes_[static_cast<size_t>(joint)] = mode;
}

void RobotInterface::position_commands(Eigen::Ref<VecX> out) const {
  for (int j = 0; j < num_joints(); ++j) out[j] = command_.value(joint_command_[static_cast<size_t>(j)]);
}

void RobotInterface::effort_commands(Eigen::Ref<VecX> out) const {
  for (int j = 0; j < num_joints(); ++j) {
    out[j] = command_.value(joint_command_[static_cast<size_t>(j)] + 1);
  }
}

void RobotInterface::joint_positions(Eigen::Ref<VecX> out) const {
  for (int j = 0; j < num_joints(); ++j) out[j] = state_.value(joint_state_[static_cast<size_t>(j)]);
}

void RobotInterface::joint_velocities(Eigen::Ref<VecX> out) const {
  for (int j = 0; j < num_joints(); ++j) out[j] = state_.value(joint_state_[static_cast<size_t>(j)] + 1);
}

void RobotInterface::joint_efforts(Eigen::Ref<VecX> out) const {
  for (int j = 0; j < num_joints(); ++j) out[j] = state_.value(joint_state_[static_cast<size_t>(j)] + 2);
}

void RobotInterface::set_position_limits(const Eigen::Ref<const VecX>& lower,
                                         const Eigen::Ref<const VecX>& upper) {
  if (lower.size() != num_joints() || upper.size() != num_joints()) {
    throw InputError("hal: position limits: expected " + std::to_string(num_joints()) + " values");
  }
  for (int j = 0; j < num_joints(); ++j) {
    if (!(lower[j] <= upper[j])) {
      throw InputError("hal: position limits of " + joint_names_[static_cast<size_t>(j)] +
                       ": lower must not exceed upper");
    }
  }
  lower_ = lower;
  upper_ = upper;
}

void RobotInterface::set_effort_limit(double max_abs) {
  if (!(max_abs >= 0.0) || !std::isfinite(max_abs)) {
    throw InputError("hal: effort limit: must be a finite number >= 0");
  }
  effort_limit_ = max_abs;
}

}  // namespace tendril::hal
