#pragma once
// Telemanipulation: desired slave pose from a master (Algorithm 1, III.13-III.14), tracking
// errors (III.15-III.17) and the desired twist with error-based speed profiles (Algorithm 2,
// III.18-III.22).

#include <string>

#include "tendril/math/types.hpp"

namespace tendril::control {

/// One sample of a 6-DoF master device in its base frame {mb}.
struct MasterSample {
  Pose X_mb_stylus;     ///< stylus pose in the master base frame
  bool clutch = false;  ///< foot pedal: true while telemanipulation is engaged
};

enum class RotationFrame { kTool, kBase };

struct MasterMappingOptions {
  double scale = 1.0;                 ///< nu: slave motion per master motion (III.13)
  Mat3 R_0mb = Mat3::Identity();      ///< master base {mb} in robot base {0}
  Mat3 R_t = Mat3::Identity();        ///< robot tool frame in stylus frame: aligns the two z axes
  RotationFrame rotation_frame = RotationFrame::kTool;
  bool fixed_orientation = false;     ///< keep the slave orientation of the engage instant

  bool is_valid(std::string* why) const;
};

/// Algorithm 1 with re-registration on clutch: while the clutch is released the desired pose
/// follows the slave; each engage saves the master and slave poses so nothing jumps.
class MasterMapping {
 public:
  struct State {
    bool engaged = false;
    Pose X_mb_master_init;
    Pose X_0_slave_init;
    Pose X_0_desired;
  };

  explicit MasterMapping(MasterMappingOptions options = {});

  /// Advances with a master sample and the current slave tip pose X_0T; returns the desired
  /// slave pose in {0}:
  ///   p_des = p_slave,init + nu R_0mb (p_master - p_master,init)                 (III.13)
  ///   R_des = R_slave,init R_t^T (R_master,init^T R_master) R_t         tool frame (III.14)
  ///   R_des = R_0mb (R_master R_master,init^T) R_0mb^T R_slave,init     base frame (III.14)
  /// (Algorithm 1 prints R_master,des = R_master,init^T - R_master,curr; the relative rotation
  /// is meant, expressed in the stylus frame for tool-frame rotation and mapped through R_0mb in
  /// the base frame.)
  const Pose& update(const MasterSample& master, const Pose& X_0_slave);

  const State& state() const { return state_; }
  void set_state(const State& s) { state_ = s; }
  const MasterMappingOptions& options() const { return options_; }

 private:
  MasterMappingOptions options_;
  State state_;
};

/// Speed profile parameters of Algorithm 2 (Table VI.1 / VI.2 defaults, SI units).
struct TwistProfileOptions {
  double v_max = 0.015;        ///< [m/s]
  double v_min = 0.0005;       ///< [m/s]
  double eps_p = 0.0005;       ///< [m] position error considered reached
  double lambda_p = 3.0;       ///< beyond lambda_p eps_p move at v_max
  double omega_max = 0.5235987755982988;  ///< 30 deg/s
  double omega_min = 0.017453292519943295; ///< 1 deg/s
  double eps_o = 0.017453292519943295;    ///< 1 deg
  double lambda_o = 3.0;
  bool five_dof = false;       ///< ignore roll about the tool z axis (III.17)

  bool is_valid(std::string* why) const;
};

struct TrackingError {
  Vec3 p_e = Vec3::Zero();  ///< p_des - p_curr in {0} (III.15) [m]
  double zeta = 0.0;        ///< orientation error angle [rad] (III.16/III.17, exact form)
  Vec3 axis = Vec3::Zero(); ///< unit rotation axis r_hat in {0} (III.20); 0 when zeta = 0
};

/// Tracking error between the desired and current tip poses (III.15-III.17, III.20). The
/// printed III.16 takes acos of the trace; the angle of R_c^T R_d is acos((tr - 1)/2), which
/// is used here (through the logarithm, accurate near 0 and pi).
TrackingError tracking_error(const Pose& X_des, const Pose& X_curr, bool five_dof);

/// Speed for an error e with the ramp of III.21/III.22: 0 at or below eps, from v_min at eps
/// rising linearly to v_max at lambda eps, v_max beyond.
double profile_speed(double error, double eps, double lambda, double v_min, double v_max);

/// Desired twist [v; w] in {0} (III.18, Algorithm 2). Position and orientation parts stop
/// independently once within eps_p / eps_o.
Vec6 desired_twist(const TrackingError& e, const TwistProfileOptions& o);

}  // namespace tendril::control
