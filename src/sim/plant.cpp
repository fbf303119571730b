#include "tendril/sim/plant.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "tendril/model/error.hpp"

namespace tendril::sim {

bool ServoOptions::is_valid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(rate > 0.0 && std::isfinite(rate))) return fail("servo.rate: must be positive");
  if (!(bandwidth > 0.0 && bandwidth < rate / 4.0)) return fail("servo.bandwidth: must be in (0, rate/4)");
  if (!(damping > 0.0)) return fail("servo.damping: must be positive");
  if (!(max_velocity > 0.0)) return fail("servo.max_velocity: must be positive");
  if (!(max_acceleration > 0.0)) return fail("servo.max_acceleration: must be positive");
  if (!(encoder_resolution >= 0.0)) return fail("servo.encoder_resolution: must be >= 0");
  return true;
}

bool PlantOptions::is_valid(std::string* why) const {
  if (!statics.is_valid(why) || !servo.is_valid(why) || !tracker.is_valid(why) || !load_cell.is_valid(why)) {
    return false;
  }
  for (const Obstacle& o : obstacles) {
    if (!o.is_valid(why)) return false;
  }
  if (!(obstacle_approach_time >= 0.0) || !std::isfinite(obstacle_approach_time)) {
    if (why) *why = "obstacle_approach_time: must be >= 0";
    return false;
  }
  if (!tip_wrench_W.allFinite()) {
    if (why) *why = "tip_wrench_W: must be finite";
    return false;
  }
  return true;
}

Plant::Plant(const model::Robot& robot, const PlantOptions& options, std::uint64_t seed)
    : robot_(&robot), options_(options), solver_(robot, options.statics) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("plant options: " + why);
  const int m = robot.num_q();
  declare_joints(robot.q_names());
  input_ = solver_.make_input();
  input_.obstacles = &options_.obstacles;
  input_.tip_wrench_W = options_.tip_wrench_W;
  state_.motor_position = VecX::Zero(m);
  state_.motor_velocity = VecX::Zero(m);
  q_setpoint_ = VecX::Zero(m);
  effort_setpoint_ = VecX::Zero(m);
  encoder_ = VecX::Zero(m);
  load_ = VecX::Zero(m);
  mode_.assign(static_cast<size_t>(m), hal::CommandMode::kPosition);
  period_ = 1.0 / options_.servo.rate;
  std::uint64_t k = 0;
  auto add_tracker = [&](const std::string& name, int stage) {
    declare_tracker(name, options_.tracker.five_dof);
    trackers_.emplace_back(options_.tracker, derive_seed(seed, k++));
    tracker_stage_.push_back(stage);
    true_pose_.emplace_back();
  };
  if (options_.tracker_on_base) add_tracker("tracker.base", -1);
  if (options_.tracker_on_segments) {
    for (int s : robot.segment_stages()) add_tracker("tracker." + robot.stage(s).name, s);
  }
  for (int a = 0; a < m; ++a) load_cells_.emplace_back(options_.load_cell, derive_seed(seed, 1000 + static_cast<std::uint64_t>(a)));
  if (options_.tip_force_torque) declare_force_torque("tip_ft");
  approach_rate_.assign(options_.obstacles.size(), 0.0);
  for (Obstacle& o : options_.obstacles) o.retract = 0.0;
  solve_mechanics();
  sample_sensors();
}

void Plant::set_tip_wrench(const Vec6& F_W) {
  if (!F_W.allFinite()) throw InputError("plant: tip wrench: must be finite");
  input_.tip_wrench_W = F_W;
}

void Plant::set_obstacle_present(int k, bool present) {
  if (k < 0 || k >= static_cast<int>(options_.obstacles.size())) {
    throw InputError("plant: obstacle " + std::to_string(k) + ": no such obstacle (the plant has " +
                     std::to_string(options_.obstacles.size()) + ")");
  }
  Obstacle& o = options_.obstacles[static_cast<size_t>(k)];
  if (o.present == present) return;
  o.present = present;
  o.retract = 0.0;
  solver_.invalidate_records();
  approach_rate_[static_cast<size_t>(k)] = 0.0;
  if (!present) return;
  // Start outside the body (its penetration by the current shape plus the contact
  // tolerance), then move in at a constant rate.
  const double depth = solver_.penetration(o);
  if (depth > 0.0) {
    o.retract = depth + options_.statics.contact_tolerance;
    const double ticks = std::max(1.0, std::round(options_.obstacle_approach_time / period_));
    approach_rate_[static_cast<size_t>(k)] = o.retract / ticks;
  }
}

bool Plant::obstacle_present(int k) const {
  if (k < 0 || k >= static_cast<int>(options_.obstacles.size())) {
    throw InputError("plant: obstacle " + std::to_string(k) + ": no such obstacle");
  }
  return options_.obstacles[static_cast<size_t>(k)].present;
}

void Plant::write(double, double) {
  position_commands(q_setpoint_);
  effort_commands(effort_setpoint_);
  for (int j = 0; j < num_joints(); ++j) mode_[static_cast<size_t>(j)] = mode(j);
}

void Plant::solve_mechanics() {
  const int m = robot_->num_q();
  for (int a = 0; a < m; ++a) {
    const bool effort = mode_[static_cast<size_t>(a)] == hal::CommandMode::kEffort &&
                        robot_->actuators()[static_cast<size_t>(a)].kind == model::ActuatorKind::kBackbone;
    input_.mode[static_cast<size_t>(a)] = effort ? ActuatorMode::kForce : ActuatorMode::kPosition;
    input_.q[a] = state_.motor_position[a];
    input_.force[a] = effort_setpoint_[a];
  }
  solver_.solve(input_);
}

void Plant::step(double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw InputError("plant: step: dt must be positive");
  const int ticks = std::max(1, static_cast<int>(std::lround(dt / period_)));
  const ServoOptions& so = options_.servo;
  const double w = 2.0 * 3.14159265358979323846 * so.bandwidth;
  for (int t = 0; t < ticks; ++t) {
    const int m = robot_->num_q();
    for (int a = 0; a < m; ++a) {
      if (input_.mode[static_cast<size_t>(a)] == ActuatorMode::kForce) continue;
      double& x = state_.motor_position[a];
      double& v = state_.motor_velocity[a];
      // PD servo with acceleration and velocity limits (semi-implicit Euler at the servo rate).
      double acc = w * w * (q_setpoint_[a] - x) - 2.0 * so.damping * w * v;
      acc = std::clamp(acc, -so.max_acceleration, so.max_acceleration);
      v = std::clamp(v + acc * period_, -so.max_velocity, so.max_velocity);
      x += v * period_;
    }
    for (size_t k = 0; k < options_.obstacles.size(); ++k) {
      Obstacle& o = options_.obstacles[k];
      if (o.retract > 0.0) {
        o.retract = std::max(0.0, o.retract - approach_rate_[k]);
        solver_.invalidate_records();
      }
    }
    solve_mechanics();
    const StaticsResult& r = solver_.result();
    for (int a = 0; a < m; ++a) {
      if (input_.mode[static_cast<size_t>(a)] == ActuatorMode::kForce) {
        // A force-mode actuator is back-driven: it follows the mechanics.
        const double x_new = r.actuator_position[a];
        state_.motor_velocity[a] = (x_new - state_.motor_position[a]) / period_;
        state_.motor_position[a] = x_new;
      }
    }
    state_.time += period_;
    sample_sensors();
  }
}

void Plant::sample_sensors() {
  const StaticsResult& r = solver_.result();
  const double res = options_.servo.encoder_resolution;
  for (int a = 0; a < robot_->num_q(); ++a) {
    const double x = state_.motor_position[a];
    encoder_[a] = res > 0.0 ? std::round(x / res) * res : x;
    load_[a] = load_cells_[static_cast<size_t>(a)].measure(r.actuator_force[a]);
  }
  for (size_t k = 0; k < trackers_.size(); ++k) {
    const int s = tracker_stage_[k];
    true_pose_[k] = s < 0 ? robot_->X_WB() : r.X_stage[static_cast<size_t>(s)];
    trackers_[k].update(state_.time, true_pose_[k]);
  }
}

void Plant::read(double, double) {
  hal::InterfaceTable& st = mutable_state();
  for (int a = 0; a < num_joints(); ++a) {
    const int i = joint_state_index(a);
    st.set(i, encoder_[a]);
    st.set(i + 1, state_.motor_velocity[a]);
    st.set(i + 2, load_[a]);
  }
  for (size_t k = 0; k < trackers_.size(); ++k) {
    set_tracker_state(static_cast<int>(k), trackers_[k].last(), trackers_[k].last_valid(),
                      trackers_[k].last_stamp());
  }
  if (ft_index() >= 0) {
    // The applied tip wrench and the probe's contact force, both about the last end disk.
    const StaticsResult& eq = solver_.result();
    Vec6 F = input_.tip_wrench_W;
    if (options_.statics.probe_radius > 0.0) {
      const Vec3& p_disk = eq.X_stage[static_cast<size_t>(robot_->segment_stages().back())].p;
      F.head<3>() += eq.probe_force_W;
      F.tail<3>() += (eq.tip.p - p_disk).cross(eq.probe_force_W);
    }
    for (int i = 0; i < 6; ++i) st.set(ft_index() + i, F[i]);
  }
}

}  // namespace tendril::sim
