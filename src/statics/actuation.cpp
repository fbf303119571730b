#include "tendril/statics/actuation.hpp"

#include <algorithm>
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
  // J_joint itself is assembled here from the same terms as kinematics::joint_jacobian (II.18):
  // theta_k column r cos(delta_k + phi), delta_k column -r Theta_k sin(delta_k + phi).
  sws.J_joint_scaled.setZero();
  for (const ConstantJointEntry& e : sws.joint_constants) sws.J_joint_scaled(e.row, e.col) = e.value;
  sws.J_task_scaled = sws.kin.J_task;
  const Vec3& p_tip = sws.kin.tip.p;
  for (const SegmentEnergyModel& seg : sws.segments) {
    const int it = seg.theta_index, id = it + 1;
    const double delta = psi[id];
    const double cd = std::cos(delta), sd = std::sin(delta);
    for (const SegmentDriver& d : seg.drivers) {
      const double c = cd * d.cos_angle - sd * d.sin_angle;
      const double s = sd * d.cos_angle + cd * d.sin_angle;
      sws.J_joint_scaled(d.row, it) += d.radius * c;
      sws.J_joint_scaled(d.row, id) += -d.radius * s;  // II.18 / Theta
    }
    // Local delta column of II.11-II.14 divided by Theta = -beta.
    const double beta = model::kTheta0 - psi[seg.theta_index];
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
  sws.kin.J_joint = sws.J_joint_scaled;
  for (const SegmentEnergyModel& seg : sws.segments) {
    sws.kin.J_joint.col(seg.theta_index + 1) *= psi[seg.theta_index] - model::kTheta0;
  }
}

// In-place Cholesky factor (lower triangle) of a small symmetric matrix; false when a pivot
// is not clearly positive (rank deficient). Plain loops: n is small and Eigen's dynamic-size
// paths cost more than the arithmetic here.
bool cholesky_in_place(MatX& A) {
  const Eigen::Index n = A.rows();
  double scale = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) scale = std::max(scale, A(j, j));
  for (Eigen::Index j = 0; j < n; ++j) {
    double d = A(j, j);
    for (Eigen::Index k = 0; k < j; ++k) d -= A(j, k) * A(j, k);
    if (!(d > 1e-12 * scale)) return false;
    d = std::sqrt(d);
    A(j, j) = d;
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double v = A(i, j);
      for (Eigen::Index k = 0; k < j; ++k) v -= A(i, k) * A(j, k);
      A(i, j) = v / d;
    }
  }
  return true;
}

// Solves L L^T x = b in place for the factor of cholesky_in_place.
void cholesky_solve_in_place(const MatX& L, double* x) {
  const Eigen::Index n = L.rows();
  for (Eigen::Index i = 0; i < n; ++i) {
    double v = x[i];
    for (Eigen::Index k = 0; k < i; ++k) v -= L(i, k) * x[k];
    x[i] = v / L(i, i);
  }
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    double v = x[i];
    for (Eigen::Index k = i + 1; k < n; ++k) v -= L(k, i) * x[k];
    x[i] = v / L(i, i);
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
  const Eigen::Index n = sws.normal.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index i = j; i < n; ++i) {
      sws.normal(i, j) = sws.J_joint_scaled.col(i).dot(sws.J_joint_scaled.col(j));
    }
  }
  for (const SegmentEnergyModel& seg : sws.segments) {
    if (!seg.passive) continue;
    sws.normal(seg.theta_index, seg.theta_index) = 1.0;
    sws.normal(seg.theta_index + 1, seg.theta_index + 1) = 1.0;
  }
  const bool ok = cholesky_in_place(sws.normal);
  sws.used_fallback = !ok;
  if (ok) {
    sws.y = sws.rhs_scaled;
    cholesky_solve_in_place(sws.normal, sws.y.data());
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
  scaled_jacobians(robot, sws, psi);  // also sws.kin.J_joint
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
    const double cd = std::cos(psi[id]), sd = std::sin(psi[id]);
    sws.scratch_m.setZero();  // dJ y
    double dJt_tau_theta = 0.0, dJt_tau_delta = 0.0;
    for (const SegmentDriver& d : seg.drivers) {
      const double dcol_theta = -d.radius * (sd * d.cos_angle + cd * d.sin_angle);
      const double dcol_delta = -d.radius * (cd * d.cos_angle - sd * d.sin_angle);
      sws.scratch_m[d.row] += dcol_theta * sws.y[it] + dcol_delta * sws.y[id];
      dJt_tau_theta += dcol_theta * sws.tau[d.row];
      dJt_tau_delta += dcol_delta * sws.tau[d.row];
    }
    sws.scratch_nn(it, id) -= dJt_tau_theta;
    sws.scratch_nn(id, id) -= dJt_tau_delta;
    sws.scratch_nn.col(id).noalias() -= sws.J_joint_scaled.transpose() * sws.scratch_m;
    sws.J_tau_psi.col(id) = sws.scratch_m;
  }
  for (Eigen::Index j = 0; j < n; ++j) cholesky_solve_in_place(sws.normal, sws.scratch_nn.col(j).data());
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
    const double cd = std::cos(psi[id]), sd = std::sin(psi[id]);
    double td = 0.0, dd = 0.0;
    for (const SegmentDriver& d : seg.drivers) {
      const double t = sws.tau[d.row];
      td += t * (-d.radius * (sd * d.cos_angle + cd * d.sin_angle));
      dd += t * (-d.radius * (cd * d.cos_angle - sd * d.sin_angle) * Theta);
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
