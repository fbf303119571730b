#include "tendril/statics/actuation.hpp"

#include <cmath>
#include <string>

#include "tendril/kinematics/segment.hpp"
#include "tendril/model/error.hpp"

namespace tendril::statics {

using model::Robot;

namespace {

// J_joint and J_task with each segment's delta column divided by Theta_k. Both columns are
// proportional to Theta_k (II.18; the delta column of II.11-II.14 vanishes with the bend), so
// the scaled columns are finite at Theta = 0 and the normal equations stay well conditioned.
void scaled_jacobians(const Robot& robot, StaticsWorkspace& sws, const Eigen::Ref<const VecX>& psi) {
  sws.J_joint_scaled = sws.kin.J_joint;
  sws.J_task_scaled = sws.kin.J_task;
  const Vec3& p_tip = sws.kin.tip.p;
  for (const SegmentEnergyModel& seg : sws.segments) {
    const int id = seg.theta_index + 1;
    const double delta = psi[id];
    sws.J_joint_scaled.col(id).setZero();
    for (const SegmentDriver& d : seg.drivers) {
      sws.J_joint_scaled(d.row, id) += -d.radius * std::sin(delta + d.angle);  // II.18 / Theta
    }
    // Local delta column of II.11-II.14 divided by Theta = -beta.
    const double beta = model::kTheta0 - psi[seg.theta_index];
    const double cd = std::cos(delta), sd = std::sin(delta);
    const kinematics::ArcCoefficients a = kinematics::arc_coefficients(beta);
    const double half = kinematics::arc_coefficients(0.5 * beta).f0;
    const double f1_over_beta = 0.5 * half * half;  // (1 - cos b) / b^2
    const Vec3 v_local(seg.length * f1_over_beta * sd, seg.length * f1_over_beta * cd, 0.0);
    const Vec3 w_local(-cd * a.f0, sd * a.f0, a.f1);
    const Mat3& R_base = kinematics::stage_base_frame(robot, sws.kin, seg.stage).R;
    const Vec3 w0 = R_base * w_local;
    const Vec3 r = p_tip - sws.kin.X_0[static_cast<size_t>(seg.stage)].p;
    sws.J_task_scaled.block<3, 1>(0, id) = R_base * v_local + w0.cross(r);
    sws.J_task_scaled.block<3, 1>(3, id) = w0;
  }
}

// Solves J_joint_scaled^T tau = rhs_scaled for the minimum-norm tau. The rows of passive
// segments are reacted by the environment: their columns are dropped (identity in the normal
// matrix, zero right-hand side), so they neither constrain nor receive actuator force.
void solve_tau(StaticsWorkspace& sws) {
  for (const SegmentEnergyModel& seg : sws.segments) {
    if (!seg.passive) continue;
    sws.J_joint_scaled.middleCols<2>(seg.theta_index).setZero();
    sws.rhs_scaled.segment<2>(seg.theta_index).setZero();
  }
  sws.normal.noalias() = sws.J_joint_scaled.transpose() * sws.J_joint_scaled;
  for (const SegmentEnergyModel& seg : sws.segments) {
    if (!seg.passive) continue;
    sws.normal(seg.theta_index, seg.theta_index) = 1.0;
    sws.normal(seg.theta_index + 1, seg.theta_index + 1) = 1.0;
  }
  sws.llt.compute(sws.normal);
  bool ok = sws.llt.info() == Eigen::Success;
  if (ok) {
    const double scale = sws.normal.diagonal().maxCoeff();
    const double pivot = sws.llt.matrixLLT().diagonal().cwiseAbs2().minCoeff();
    ok = pivot > 1e-12 * scale;
  }
  sws.used_fallback = !ok;
  if (ok) {
    sws.y = sws.rhs_scaled;
    sws.llt.solveInPlace(sws.y);
    sws.tau.noalias() = sws.J_joint_scaled * sws.y;
  } else {
    sws.scratch_nm = sws.J_joint_scaled.transpose();
    sws.cod.compute(sws.scratch_nm);
    sws.tau = sws.cod.solve(sws.rhs_scaled);
  }
}

void forces_at(const Robot& robot, StaticsWorkspace& sws, const Eigen::Ref<const VecX>& psi,
               const Eigen::Ref<const Vec6>& w) {
  energy_gradient_hessian(robot, sws, psi);
  kinematics::forward_kinematics(robot, sws.kin, psi);
  kinematics::task_jacobian(robot, sws.kin);
  kinematics::joint_jacobian(robot, sws.kin, psi);
  scaled_jacobians(robot, sws, psi);
  sws.generalized_force.noalias() = sws.kin.J_task.transpose() * w;
  sws.rhs_scaled = sws.grad_scaled;
  sws.rhs_scaled.noalias() -= sws.J_task_scaled.transpose() * w;
  solve_tau(sws);
}

}  // namespace

const VecX& actuation_forces(const Robot& robot, StaticsWorkspace& sws,
                             const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const Vec6>& w) {
  check_workspace(robot, sws);
  assert(psi.size() == robot.num_psi());
  forces_at(robot, sws, psi, w);
  return sws.tau;
}

const MatX& actuation_force_jacobian(const Robot& robot, StaticsWorkspace& sws,
                                     const Eigen::Ref<const VecX>& psi) {
  check_workspace(robot, sws);
  assert(psi.size() == robot.num_psi());
  forces_at(robot, sws, psi, Vec6::Zero());
  const Eigen::Index n = robot.num_psi();
  if (sws.used_fallback) {
    // Rank-deficient J_joint: the pseudo-inverse is not differentiable in closed form here;
    // central differences of the least-squares forces (workspace buffers only).
    sws.scratch_m = sws.tau;
    sws.scratch_n2 = psi;
    const double h = 1e-6;
    for (Eigen::Index j = 0; j < n; ++j) {
      sws.scratch_n = sws.scratch_n2;
      sws.scratch_n[j] += h;
      forces_at(robot, sws, sws.scratch_n, Vec6::Zero());
      sws.J_tau_psi.col(j) = sws.tau;
      sws.scratch_n[j] -= 2.0 * h;
      forces_at(robot, sws, sws.scratch_n, Vec6::Zero());
      sws.J_tau_psi.col(j) -= sws.tau;
      sws.J_tau_psi.col(j) /= 2.0 * h;
    }
    forces_at(robot, sws, sws.scratch_n2, Vec6::Zero());
    return sws.J_tau_psi;
  }
  // tau = J^ y with N y = b^, N = J^T J (J = J_joint_scaled, b = rhs_scaled). For each Psi_j:
  //   dtau = dJ y + J N^{-1} (db - dJ^T tau - J^T dJ y)     (II.51-II.58 generalised)
  // J_joint_scaled depends only on the deltas: d/d delta_k changes the theta_k column by
  // -r sin(delta_k + phi) and the delta_k column by -r cos(delta_k + phi).
  sws.scratch_nn = sws.grad_scaled_jacobian;  // columns: db / dPsi_j
  sws.J_tau_psi.setZero();
  for (const SegmentEnergyModel& seg : sws.segments) {
    const int it = seg.theta_index, id = it + 1;
    if (seg.passive) {  // dropped rows and columns (solve_tau)
      sws.scratch_nn.middleRows<2>(it).setZero();
      continue;
    }
    const double delta = psi[id];
    sws.scratch_m.setZero();  // dJ y
    double dJt_tau_theta = 0.0, dJt_tau_delta = 0.0;
    for (const SegmentDriver& d : seg.drivers) {
      const double dcol_theta = -d.radius * std::sin(delta + d.angle);
      const double dcol_delta = -d.radius * std::cos(delta + d.angle);
      sws.scratch_m[d.row] += dcol_theta * sws.y[it] + dcol_delta * sws.y[id];
      dJt_tau_theta += dcol_theta * sws.tau[d.row];
      dJt_tau_delta += dcol_delta * sws.tau[d.row];
    }
    sws.scratch_nn(it, id) -= dJt_tau_theta;
    sws.scratch_nn(id, id) -= dJt_tau_delta;
    sws.scratch_nn.col(id).noalias() -= sws.J_joint_scaled.transpose() * sws.scratch_m;
    sws.J_tau_psi.col(id) = sws.scratch_m;
  }
  sws.llt.solveInPlace(sws.scratch_nn);
  sws.J_tau_psi.noalias() += sws.J_joint_scaled * sws.scratch_nn;
  return sws.J_tau_psi;
}

bool CompensationOptions::is_valid(std::string* why) const {
  if (!(eta > 0.0) || !std::isfinite(eta)) {
    if (why != nullptr) *why = "eta: must be a positive finite number";
    return false;
  }
  return true;
}

const VecX& actuation_compliance(const Robot& robot, const StaticsWorkspace& sws) {
  check_workspace(robot, sws);
  return sws.compliance;
}

namespace {

void check_options(const CompensationOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("compensation options: " + why);
}

}  // namespace

const VecX& compensation(const Robot& robot, StaticsWorkspace& sws, const Eigen::Ref<const VecX>& psi,
                         const Eigen::Ref<const Vec6>& w, const Eigen::Ref<const VecX>& lambda,
                         const CompensationOptions& options) {
  check_workspace(robot, sws);
  check_options(options);
  if (lambda.size() != 0 && lambda.size() != robot.num_q()) {
    throw InputError("lambda: robot '" + robot.name() + "' has " + std::to_string(robot.num_q()) +
                     " actuators, got " + std::to_string(lambda.size()) + " force deviations");
  }
  forces_at(robot, sws, psi, w);
  sws.epsilon = sws.tau;
  if (lambda.size() != 0) sws.epsilon += lambda;
  sws.epsilon = options.eta * sws.compliance.cwiseProduct(sws.epsilon);  // II.41, V.12
  if (options.with_preload) {
    for (size_t a = 0; a < robot.actuators().size(); ++a) {
      const model::Actuator& act = robot.actuators()[a];
      if (act.kind != model::ActuatorKind::kBackbone || act.backbones.size() != 1) continue;
      const model::ActuationLine& line = robot.stage(act.stage).segment.line;
      sws.epsilon[static_cast<Eigen::Index>(a)] +=
          std::exp(2.0 * line.mu * line.wrap_angle) * line.preload / line.stiffness();
    }
  }
  return sws.epsilon;
}

const MatX& compensation_jacobian(const Robot& robot, StaticsWorkspace& sws,
                                  const Eigen::Ref<const VecX>& psi,
                                  const CompensationOptions& options) {
  check_workspace(robot, sws);
  check_options(options);
  actuation_force_jacobian(robot, sws, psi);
  sws.J_epsilon = options.eta * (sws.compliance.asDiagonal() * sws.J_tau_psi);  // II.42
  return sws.J_epsilon;
}

const MatX& configuration_stiffness(const Robot& robot, StaticsWorkspace& sws,
                                    const Eigen::Ref<const VecX>& psi,
                                    const Eigen::Ref<const Vec6>& w) {
  check_workspace(robot, sws);
  assert(psi.size() == robot.num_psi());
  forces_at(robot, sws, psi, w);
  sws.K_psi = sws.hessian_U;
  // - sum_a tau_a d2q_a/dPsi2: q_a = sum_k r cos(delta_k + phi) Theta_k, so per segment
  // d2/dtheta ddelta = -r sin(.), d2/ddelta2 = -r cos(.) Theta_k (V.38, second term).
  for (const SegmentEnergyModel& seg : sws.segments) {
    const int it = seg.theta_index, id = it + 1;
    const double Theta = psi[it] - model::kTheta0;
    double td = 0.0, dd = 0.0;
    for (const SegmentDriver& d : seg.drivers) {
      const double t = sws.tau[d.row];
      td += t * (-d.radius * std::sin(psi[id] + d.angle));
      dd += t * (-d.radius * std::cos(psi[id] + d.angle) * Theta);
    }
    sws.K_psi(it, id) -= td;
    sws.K_psi(id, it) -= td;
    sws.K_psi(id, id) -= dd;
  }
  // + J^T K_a J: locked actuators, elastic lines (V.41-V.44 with dtau/dPsi = -K_a J_joint).
  sws.scratch_nm.noalias() = sws.kin.J_joint.transpose() * sws.K_a.asDiagonal();
  sws.K_psi.noalias() += sws.scratch_nm * sws.kin.J_joint;
  return sws.K_psi;
}

namespace {

int segment_model_index(const Robot& robot, const StaticsWorkspace& sws, int stage) {
  for (size_t i = 0; i < sws.segments.size(); ++i) {
    if (sws.segments[i].stage == stage) return static_cast<int>(i);
  }
  throw InputError("stage: '" + (stage >= 0 && stage < robot.num_stages() ? robot.stage(stage).name
                                                                          : std::to_string(stage)) +
                   "' is not a continuum segment");
}

}  // namespace

Mat2 segment_stiffness(const Robot& robot, const StaticsWorkspace& sws, int stage) {
  check_workspace(robot, sws);
  const int k = segment_model_index(robot, sws, stage);
  const int it = sws.segments[static_cast<size_t>(k)].theta_index;
  return sws.K_psi.block<2, 2>(it, it);
}

double joint_force_deviation(const Robot& robot, StaticsWorkspace& sws,
                             const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& tau_lc,
                             int stage) {
  check_workspace(robot, sws);
  const int k = segment_model_index(robot, sws, stage);
  if (tau_lc.size() != robot.num_q()) {
    throw InputError("tau_lc: expected " + std::to_string(robot.num_q()) + " actuation forces, got " +
                     std::to_string(tau_lc.size()));
  }
  energy_gradient_hessian(robot, sws, psi);
  kinematics::joint_jacobian(robot, sws.kin, psi);
  const int it = sws.segments[static_cast<size_t>(k)].theta_index;
  const Vec2 residual = sws.grad_U.segment<2>(it) -
                        sws.kin.J_joint.middleCols<2>(it).transpose() * tau_lc;  // IV.2
  return residual.norm();
}

double detectability_bound(const Robot& robot, StaticsWorkspace& sws,
                           const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& tau_lc,
                           double eps_tau, int stage) {
  check_workspace(robot, sws);
  const int k = segment_model_index(robot, sws, stage);
  if (tau_lc.size() != robot.num_q()) {
    throw InputError("tau_lc: expected " + std::to_string(robot.num_q()) + " actuation forces, got " +
                     std::to_string(tau_lc.size()));
  }
  if (!(eps_tau >= 0.0)) throw InputError("eps_tau: must not be negative");
  kinematics::joint_jacobian(robot, sws.kin, psi);
  const int it = sws.segments[static_cast<size_t>(k)].theta_index;
  const Vec2 g = sws.kin.J_joint.middleCols<2>(it).transpose() * tau_lc;  // IV.5
  return eps_tau * g.norm();
}

}  // namespace tendril::statics
