#pragma once
// Actuation forces from statics, their rate, actuation compensation, configuration-space
// stiffness and joint-force deviation (Bajo 2013, II.38-II.58, IV.2-IV.5, V.11-V.13,
// V.34-V.44, VI.23-VI.25). Derivations and corrections of the printed forms: docs/statics.md.
//
// Sign conventions (virtual work II.38, w^T dx + tau^T dq = dU): tau_a is the force the
// actuator applies along +q_a (push positive, so tension is negative); w = [f; m] is the wrench
// the environment applies to the tip, in the robot base frame {0}, at the tip origin.
// Hence J_joint^T tau + J_task^T w = grad U (II.39, V.30).

#include <string>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/statics/energy.hpp"

namespace tendril::statics {

/// Actuation forces that hold psi under the tip wrench w (V.11):
///   tau = (J_joint^T)^+ (grad U - J_task^T w),
/// the minimum-norm solution. With more backbones than segment coordinates (3 backbones,
/// 2 DoF) the null space of J_joint^T is an internal load (all backbones pushed equally)
/// that statics cannot fix; the minimum-norm choice carries none. Each segment's delta row
/// is divided by Theta_k before solving, so the result is the continuous limit at and near
/// straight. If J_joint is rank deficient (e.g. a passive segment with fewer crossing
/// backbones than coordinates) tau is the minimum-norm least-squares solution and
/// sws.used_fallback is set. For coupled opposing backbones tau_a is the net force of the
/// pair (push on the first minus push on the opposite); the split depends on the preload.
/// Also computes grad U and H_psi, the kinematics (sws.kin) and sws.generalized_force.
/// psi: n; w: 6 [N, N m]. Result in sws.tau (m).
const VecX& actuation_forces(const model::Robot& robot, StaticsWorkspace& sws,
                             const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const Vec6>& w);

/// Free-space actuation forces (w = 0) and their Jacobian J_tau_psi = dtau/dPsi (m x n,
/// II.57-II.58 generalised, analytic). Results in sws.tau and sws.J_tau_psi; returns the latter.
const MatX& actuation_force_jacobian(const model::Robot& robot, StaticsWorkspace& sws,
                                     const Eigen::Ref<const VecX>& psi);

/// Options of the actuation compensation (II.41, V.12).
struct CompensationOptions {
  double eta = 1.0;         ///< scale of the modelled forces (model uncertainty), > 0
  bool with_preload = true; ///< add the stretch of single lines under their preload f_s

  /// True when the options are usable; otherwise writes the reason to *why (if not null).
  bool is_valid(std::string* why) const;
};

/// Compliance of each actuator's transmission [m/N] (V.40-V.42, II.41), constant for a robot,
/// stored in sws.compliance at construction and returned here: for a backbone actuator
///   c_a = (e^{2 mu phi} / k_c + 1 / k_b) / n_a,  k_c = E_line A_line / L_line,
///   k_b = E_s A_s / L_b (L_b the segment lengths the backbone crosses),
/// n_a the number of backbones the actuator drives (a preloaded push-pull pair is two lines
/// in parallel). Insertion, planar and wrist actuators are rigid (c_a = 0).
const VecX& actuation_compliance(const model::Robot& robot, const StaticsWorkspace& sws);

/// Joint-space compensation epsilon (m) so that q~ = q(Psi) + epsilon (II.40-II.41, V.12-V.13,
/// VI.23): epsilon_a = c_a eta (tau_a + lambda_a) + [n_a = 1] e^{2 mu phi} f_s / k_c, with tau
/// the actuation forces of V.11 for the tip wrench w and lambda (m, may be empty: zero) the
/// force deviation of the uncertainty table (V.14). Result in sws.epsilon.
const VecX& compensation(const model::Robot& robot, StaticsWorkspace& sws,
                         const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const Vec6>& w,
                         const Eigen::Ref<const VecX>& lambda, const CompensationOptions& options);

/// Rate form of the free-space compensation (II.42): d epsilon / dt = J_epsilon Psi_dot with
/// J_epsilon = eta diag(c) J_tau_psi (m x n), so a resolved-rate controller commands
/// q~_dot = (J_joint + J_epsilon) Psi_dot. Result in sws.J_epsilon.
const MatX& compensation_jacobian(const model::Robot& robot, StaticsWorkspace& sws,
                                  const Eigen::Ref<const VecX>& psi,
                                  const CompensationOptions& options);

/// Configuration-space stiffness K_psi (n x n, V.35-V.44 corrected) at psi under the tip
/// wrench w, the backbone actuators locked and their lines elastic:
///   K_psi = H_psi - sum_a tau_a d^2 q_a / dPsi^2 + J_joint^T K_a J_joint,
/// the derivative of the generalised force f = grad U - J_joint^T tau (V.35) when
/// dtau/dPsi = -K_a J_joint (a locked actuator's line stretches by the backbone's
/// lengthening). Rigid actuators (insertion, planar, wrist) contribute no K_a term.
/// Result in sws.K_psi; also leaves sws.tau for w.
const MatX& configuration_stiffness(const model::Robot& robot, StaticsWorkspace& sws,
                                    const Eigen::Ref<const VecX>& psi,
                                    const Eigen::Ref<const Vec6>& w);

/// The 2 x 2 block of sws.K_psi of a segment stage (its theta and delta rows and columns);
/// call configuration_stiffness first. Throws InputError if stage is not a segment.
Mat2 segment_stiffness(const model::Robot& robot, const StaticsWorkspace& sws, int stage);

/// Joint-force deviation chi (IV.2) of a segment stage: the norm of
/// grad U_k - J_{q_k psi_k}^T tau_lc over the segment's two coordinates, tau_lc (m) the
/// sensed actuation forces [N]. Uses sws.grad_U and sws.kin.J_joint of the last
/// actuation_forces or energy_gradient_hessian + joint Jacobian call at psi; recomputes them.
double joint_force_deviation(const model::Robot& robot, StaticsWorkspace& sws,
                             const Eigen::Ref<const VecX>& psi,
                             const Eigen::Ref<const VecX>& tau_lc, int stage);

/// Detectability bound (IV.5): the smallest chi a contact must produce on a segment stage to
/// be told apart from load-cell errors of relative size eps_tau, for a calibrated robot:
///   chi_min = eps_tau || J_{q_k psi_k}^T tau_lc ||
/// (IV.4-IV.5 print the square of this, chi_c). Recomputes the joint Jacobian at psi.
double detectability_bound(const model::Robot& robot, StaticsWorkspace& sws,
                           const Eigen::Ref<const VecX>& psi,
                           const Eigen::Ref<const VecX>& tau_lc, double eps_tau, int stage);

}  // namespace tendril::statics
