#pragma once
// Elastic energy of the backbones, its gradient and Hessian (Bajo 2013, II.38-II.39,
// II.55-II.56, V.33 generalised to any chain), and the statics workspace.
//
// Model (docs/statics.md): in segment k every backbone that crosses it (the primary, the
// segment's own secondary backbones and the secondary backbones of distal segments passing
// through) bends through the same angle |Theta_k| with constant curvature over its own
// length in the segment, l_ik = L_k + r_i cos(delta_k + phi_i) Theta_k (II.4 / V.24). Its
// energy is E_i I_i kappa^2 l_ik / 2 with kappa l_ik = |Theta_k|:
//   U = sum_k [ E_p I_p Theta_k^2 / (2 L_k) + sum_i E_i I_i Theta_k^2 / (2 l_ik) ].
// Insertion, planar and wrist coordinates carry no energy; wrist drive lines are cables and
// carry none either. U only depends on the segment coordinates, so H_psi is block diagonal.
//
// Usage:
//   StaticsWorkspace sws(robot);
//   energy_gradient_hessian(robot, sws, psi);      // sws.energy, sws.grad_U, sws.hessian_U
//   actuation_forces(robot, sws, psi, w);          // sws.tau (actuation.hpp)
// Nothing allocates after the workspace is built.

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/statics/workspace.hpp"

namespace tendril::statics {

/// Elastic energy U(Psi) [J]; also stored in sws.energy. Throws InputError if a backbone's
/// length in a segment would not be positive (|Theta| r >= L: outside the model).
double elastic_energy(const model::Robot& robot, StaticsWorkspace& sws,
                      const Eigen::Ref<const VecX>& psi);

/// U, its gradient (n, V.33 generalised) and Hessian H_psi (n x n, II.56 generalised) at psi.
/// Results in sws.energy, sws.grad_U and sws.hessian_U; returns sws.grad_U.
const VecX& energy_gradient_hessian(const model::Robot& robot, StaticsWorkspace& sws,
                                    const Eigen::Ref<const VecX>& psi);

}  // namespace tendril::statics
