#pragma once
// Joint force deviation (JFD, Bajo 2013, IV.1-IV.5): a collision detector from load cells.
//
// Without contact the statics hold J_q_psi^T tau = grad U (IV.1). With the model actuation
// forces tau_model (the statics layer's tau, which satisfies J^T tau_model = grad U) the
// deviation of segment k is
//   chi_k = | [J_joint^T (tau_model - tau_lc)]_k |                               (IV.2)
// over the segment's Psi coordinates (theta_k, delta_k); J_joint is the full joint Jacobian,
// so the backbones of distal segments that cross segment k count too. Threshold, from the
// detectability bound IV.3-IV.5 (friction is a fraction eps_tau of the measured force):
//   xi_k = xi_floor + alpha * eps_tau * | [J_joint^T tau_lc]_k |
// and, as for the SMD, chi_k must stay above xi_k for Q consecutive samples.

#include <string>
#include <vector>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::sensing {

struct JfdOptions {
  double xi_floor = 2.0e-3;      ///< [N m] generalised-force floor (sensor noise, model error)
  double friction_fraction = 0.1;  ///< eps_tau of IV.3
  double alpha = 2.0;            ///< margin on the IV.5 bound
  int window_q = 12;             ///< consecutive samples above xi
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

/// Plain data: one JfdSegment per continuum segment.
struct JfdState {
  std::vector<JfdSegment> segments;
};

class JfdDetector {
 public:
  using Options = JfdOptions;
  using State = JfdState;

  /// Throws InputError when options are invalid.
  JfdDetector(const model::Robot& robot, const Options& options);

  /// One load-cell sample at t [s]: J_joint (m x n, kinematics::joint_jacobian at the
  /// commanded Psi), measured tau_lc (m) and model tau_model (m) [N]. Returns true when a
  /// segment detected a collision at this sample. No allocation.
  bool update(double t, const Eigen::Ref<const MatX>& J_joint,
              const Eigen::Ref<const VecX>& tau_lc, const Eigen::Ref<const VecX>& tau_model);

  void rearm(int segment);
  void reset();
  const Options& options() const { return options_; }
  const State& state() const { return state_; }
  void set_state(const State& s);

 private:
  Options options_;
  std::vector<int> psi_offset_;  // per segment
  State state_;
  VecX diff_, rho_, load_;
};

}  // namespace tendril::sensing
