#pragma once
// The simulated robot: joint servos (1 kHz PD with velocity and acceleration limits,
// encoders), the quasi-static mechanics of sim/statics.hpp, an environment, an EM tracker,
// load cells and a tip force/torque sensor, on a simulated clock. Implements the hal robot
// interface, so the control stack drives it exactly as it drives a real actuation unit:
//
//   Plant plant(robot, PlantOptions{}, seed);
//   for (int k = 0; k < n; ++k) {
//     plant.read(t, dt);                    // sensors -> state interfaces
//     ... controllers ...
//     plant.set_position_commands(q_cmd);   // validated setpoints
//     plant.write(t, dt);                   // setpoints -> servos
//     plant.step(dt);                       // advance the simulated clock
//   }

#include <cstdint>
#include <string>
#include <vector>

#include "tendril/hal/robot_interface.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sim/environment.hpp"
#include "tendril/sim/sensors.hpp"
#include "tendril/sim/statics.hpp"

namespace tendril::sim {

struct ServoOptions {
  double rate = 1000.0;             ///< servo loop [Hz]
  double bandwidth = 8.0;           ///< natural frequency of the PD loop [Hz]
  double damping = 1.0;             ///< damping ratio
  double max_velocity = 0.02;       ///< [m/s] (actuator units)
  double max_acceleration = 1.0;    ///< [m/s^2]
  double encoder_resolution = 1e-7; ///< [m]
  bool is_valid(std::string* why) const;
};

struct PlantOptions {
  StaticsOptions statics;
  ServoOptions servo;
  TrackerOptions tracker;
  LoadCellOptions load_cell;
  bool tracker_on_base = true;      ///< a sensor on the base disk ("tracker.base")
  bool tracker_on_segments = true;  ///< one on each segment end disk ("tracker.<segment>")
  bool tip_force_torque = true;     ///< "tip_ft": ground-truth external tip wrench
  /// The environment; an obstacle with `present = false` is absent until
  /// Plant::set_obstacle_present() makes it appear.
  std::vector<Obstacle> obstacles;
  /// [s] An obstacle that appears where the body is does not start penetrated: it starts
  /// retracted by the body's penetration depth and moves in linearly over this time.
  double obstacle_approach_time = 0.05;
  Vec6 tip_wrench_W = Vec6::Zero();
  bool is_valid(std::string* why) const;
};

/// What advances with time (copyable): clock, servo states, solver memory.
struct PlantState {
  double time = 0.0;
  VecX motor_position;  ///< actuator positions (m)
  VecX motor_velocity;
  StaticsState statics;
};

class Plant : public hal::RobotInterface {
 public:
  /// Throws InputError for invalid options. Every random source derives from `seed`.
  Plant(const model::Robot& robot, const PlantOptions& options, std::uint64_t seed);

  void read(double time, double period) override;
  void write(double time, double period) override;
  /// Advances the simulated clock by dt, in servo periods: servos, mechanics, sensors.
  void step(double dt);

  double time() const { return state_.time; }
  const PlantState& state_copy() const { return state_; }
  /// The equilibrium of the last step (ground truth).
  const StaticsResult& equilibrium() const { return solver_.result(); }
  const StaticsSolver& solver() const { return solver_; }
  /// True pose of tracker sensor k (ground truth).
  const Pose& true_tracker_pose(int k) const { return true_pose_[static_cast<size_t>(k)]; }
  void set_tip_wrench(const Vec6& F_W);
  /// Obstacle k of PlantOptions::obstacles appears (moved in over obstacle_approach_time from
  /// the body's current penetration, so the start is free of penetration) or disappears
  /// (its contacts are released at the next step). Throws InputError for a bad index.
  void set_obstacle_present(int k, bool present);
  bool obstacle_present(int k) const;
  /// The obstacles with their scheduling state (present, retract).
  const std::vector<Obstacle>& obstacles() const { return options_.obstacles; }
  const model::Robot& robot() const { return *robot_; }

 private:
  void solve_mechanics();
  void sample_sensors();

  const model::Robot* robot_;
  PlantOptions options_;
  StaticsSolver solver_;
  StaticsInput input_;
  PlantState state_;
  VecX q_setpoint_, effort_setpoint_, encoder_, load_;
  std::vector<hal::CommandMode> mode_;
  std::vector<EmTracker> trackers_;
  std::vector<int> tracker_stage_;  // -1: base
  std::vector<Pose> true_pose_;
  std::vector<LoadCell> load_cells_;
  double period_ = 1e-3;
  std::vector<double> approach_rate_;  // per obstacle: retract decrease per tick [m]
};

}  // namespace tendril::sim
