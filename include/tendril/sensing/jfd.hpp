#pragma once
// Joint force deviation (JFD, Bajo 2013, IV.1-IV.5): a collision detector from load cells.
//
// Without contact the statics hold J_q_psi^T tau = grad U (IV.1). With the model actuation
// forces tau_model (the statics layer's tau, which satisfies J^T tau_model = grad U) the
// deviation of segment k is
//   chi_k = | [J_joint^T (tau_model - tau_r)]_k |                                (IV.2)
// over the segment's Psi coordinates (theta_k, delta_k); J_joint is the full joint Jacobian,
// so the backbones of distal segments that cross segment k count too. tau_r is the robot-side
// force of the lines.
//
// Two models of what separates the load cells tau_lc from tau_r in free motion:
//  - kFraction (the reference's IV.3-IV.5): tau_r = tau_lc, friction a fraction eps_tau of
//    the measured load, threshold xi_k = xi_floor + alpha * eps_tau * | [J_joint^T tau_lc]_k |.
//  - kCapstan (default): the line friction of the robot model (ActuationLine::mu and
//    wrap_angle, plus the disk holes: the backbone's bend, the sum of |Theta_j| of the segments
//    it crosses), kappa_a = mu (phi_wrap + sum |Theta_j|), changes sign with the direction of
//    the line's motion (plant-model.md section 3, capstan): while the actuator drives line a
//    (the power tau_a qdot_a > 0) |tau_lc,a| = e^{kappa_a} |tau_r,a|, while the robot drives it
//    back e^{-kappa_a}. The direction is a play state z_a in [-1, 1] that follows the line's
//    commanded displacement (qdot = J_joint psi_dot) through the band it takes to reverse the
//    friction: the backlash plus the line stretch 2 sinh(kappa) |tau| / k_line. The robot side
//    is estimated as tau_r,a = tau_lc,a e^{-z_a sgn(tau_a) kappa_a}, and the threshold bounds
//    what the estimate does not know, line by line,
//      u_a = |tau_lc,a| (eps_res + (1 - |z_a|)(e^{kappa_a} - 1)) + 3 sigma_lc,
//      xi_k = xi_floor + alpha * | sum_a |J_a,k| u_a |      (componentwise, per coordinate)
//    eps_res the remaining relative error of the robot side (model error of tau_model, of
//    kappa), sigma_lc the load-cell noise. A line whose direction is unknown (z = 0: at the
//    start, during a reversal) widens the threshold by its whole friction band.
// Either way chi_k must stay above xi_k for Q consecutive samples.

#include <string>
#include <vector>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::sensing {

enum class JfdModel {
  kFraction,  ///< IV.3-IV.5: friction a fraction of the load, tau_r = tau_lc
  kCapstan,   ///< the lines' capstan friction with the direction of motion (needs psi, psi_dot)
};

/// "fraction", "capstan".
const char* jfd_model_name(JfdModel m);

struct JfdOptions {
  JfdModel model = JfdModel::kCapstan;
  double xi_floor = 1.0e-3;      ///< [N m] generalised-force floor (sensor noise, model error)
  double friction_fraction = 0.1;  ///< eps_tau of IV.3 (kFraction)
  double alpha = 1.5;            ///< margin on the bound (docs/sensing.md: the free-motion chi / xi)
  int window_q = 12;             ///< consecutive samples above xi
  double residual_fraction = 0.02;  ///< eps_res: relative error of the robot side (kCapstan)
  double load_cell_noise = 0.01;    ///< sigma_lc: load-cell noise RMS [N] (kCapstan)
  bool is_valid(std::string* why) const;
};

struct JfdSegment {
  double chi = 0.0;        ///< IV.2 [N m]
  double xi = 0.0;         ///< threshold [N m]
  bool above = false;
  int counter = 0;
  bool detected = false;   ///< latched until rearm
  double detect_time = 0.0;
  double window_start = 0.0;
};

/// Plain data: one JfdSegment per continuum segment; the lines' play states (kCapstan).
struct JfdState {
  std::vector<JfdSegment> segments;
  std::vector<double> direction;  ///< z_a in [-1, 1] per actuator (kCapstan)
  double t_prev = 0.0;
  bool started = false;
};

class JfdDetector {
 public:
  using Options = JfdOptions;
  using State = JfdState;

  /// Throws InputError when options are invalid.
  JfdDetector(const model::Robot& robot, const Options& options);

  /// One load-cell sample at t [s]: the commanded psi and psi_dot (n), J_joint (m x n,
  /// kinematics::joint_jacobian at psi), measured tau_lc (m) and model tau_model (m) [N], push
  /// positive as the statics layer. Returns true when a segment detected a collision at this
  /// sample. No allocation.
  bool update(double t, const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& psi_dot,
              const Eigen::Ref<const MatX>& J_joint, const Eigen::Ref<const VecX>& tau_lc,
              const Eigen::Ref<const VecX>& tau_model);

  /// The same without the command's configuration: always the kFraction bound (IV.3-IV.5).
  bool update(double t, const Eigen::Ref<const MatX>& J_joint,
              const Eigen::Ref<const VecX>& tau_lc, const Eigen::Ref<const VecX>& tau_model);

  void rearm(int segment);
  void reset();
  const Options& options() const { return options_; }
  const State& state() const { return state_; }
  void set_state(const State& s);
  /// The robot-side forces of the last update (kCapstan: tau_lc with the capstan removed).
  const VecX& robot_side() const { return tau_r_; }
  /// rho = J_joint^T (tau_model - tau_r) of the last update (n): IV.2 before the norm, every
  /// coordinate (force_location.hpp reads where a contact is from its change).
  const VecX& residual() const { return rho_; }

 private:
  bool test(double t);

  Options options_;
  std::vector<int> psi_offset_;  // per segment
  struct Line {
    double mu = 0.0, wrap = 0.0, k_line = 0.0, backlash = 0.0;
    std::vector<int> theta_index;  // Psi index of theta of every segment the line crosses
  };
  std::vector<Line> lines_;  // per actuator
  State state_;
  VecX diff_, rho_, load_, tau_r_, u_, qdot_;
};

}  // namespace tendril::sensing
