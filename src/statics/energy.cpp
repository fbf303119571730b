#include "tendril/statics/energy.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "tendril/model/error.hpp"

namespace tendril::statics {

using model::Robot;
using model::Stage;
using model::StageType;

StaticsWorkspace::StaticsWorkspace(const Robot& robot)
    : robot_id(robot.id()),
      kin(robot),
      grad_U(VecX::Zero(robot.num_psi())),
      hessian_U(MatX::Zero(robot.num_psi(), robot.num_psi())),
      grad_scaled(VecX::Zero(robot.num_psi())),
      grad_scaled_jacobian(MatX::Zero(robot.num_psi(), robot.num_psi())),
      tau(VecX::Zero(robot.num_q())),
      generalized_force(VecX::Zero(robot.num_psi())),
      J_tau_psi(MatX::Zero(robot.num_q(), robot.num_psi())),
      epsilon(VecX::Zero(robot.num_q())),
      J_epsilon(MatX::Zero(robot.num_q(), robot.num_psi())),
      compliance(VecX::Zero(robot.num_q())),
      K_a(VecX::Zero(robot.num_q())),
      K_psi(MatX::Zero(robot.num_psi(), robot.num_psi())),
      J_joint_scaled(MatX::Zero(robot.num_q(), robot.num_psi())),
      rhs_scaled(VecX::Zero(robot.num_psi())),
      J_task_scaled(MatX::Zero(6, robot.num_psi())),
      normal(MatX::Zero(robot.num_psi(), robot.num_psi())),
      y(VecX::Zero(robot.num_psi())),
      cod(robot.num_psi(), robot.num_q()),
      scratch_nm(MatX::Zero(robot.num_psi(), robot.num_q())),
      scratch_nn(MatX::Zero(robot.num_psi(), robot.num_psi())),
      scratch_n(VecX::Zero(robot.num_psi())),
      scratch_n2(VecX::Zero(robot.num_psi())),
      scratch_m(VecX::Zero(robot.num_q())) {
  std::vector<int> model_of_stage(static_cast<size_t>(robot.num_stages()), -1);
  for (int s : robot.segment_stages()) {
    const Stage& st = robot.stage(s);
    SegmentEnergyModel m;
    m.stage = s;
    m.theta_index = st.psi_offset;
    m.length = st.segment.length;
    m.EI_primary = st.segment.primary.E * st.segment.primary.second_moment();
    m.EI_total = m.EI_primary;
    m.GJ_total = st.segment.primary.G * st.segment.primary.polar_moment();
    m.passive = st.segment.passive;
    model_of_stage[static_cast<size_t>(s)] = static_cast<int>(segments.size());
    segments.push_back(std::move(m));
  }
  for (const model::Backbone& bb : robot.backbones()) {
    if (bb.local_index < 0) continue;  // wrist drive line: a cable, no bending energy
    const model::Tube& tube = robot.stage(bb.stage).segment.secondary;
    for (int s : bb.through) {
      SegmentEnergyModel& m = segments[static_cast<size_t>(model_of_stage[static_cast<size_t>(s)])];
      m.backbones.push_back({tube.E * tube.second_moment(), bb.radius, bb.angle, std::cos(bb.angle), std::sin(bb.angle)});
      m.EI_total += tube.E * tube.second_moment();
      m.GJ_total += tube.G * tube.polar_moment();
    }
  }
  for (size_t a = 0; a < robot.actuators().size(); ++a) {
    const model::Actuator& act = robot.actuators()[a];
    const model::Stage& st = robot.stage(act.stage);
    const int row = static_cast<int>(a);
    switch (act.kind) {  // as kinematics::joint_jacobian (II.24-II.25, VI.16)
      case model::ActuatorKind::kInsertion:
      case model::ActuatorKind::kPlanarX:
        joint_constants.push_back({row, st.psi_offset, 1.0});
        break;
      case model::ActuatorKind::kPlanarZ:
        joint_constants.push_back({row, st.psi_offset + 1, 1.0});
        break;
      case model::ActuatorKind::kWrist:
        joint_constants.push_back({row, st.psi_offset, st.wrist.radius});
        break;
      case model::ActuatorKind::kBackbone:
        break;
    }
    if (act.backbones.empty()) continue;
    const model::Backbone& bb = robot.backbones()[static_cast<size_t>(act.backbones.front())];
    for (int s : bb.through) {
      segments[static_cast<size_t>(model_of_stage[static_cast<size_t>(s)])].drivers.push_back(
          {row, bb.radius, bb.angle, std::cos(bb.angle), std::sin(bb.angle)});
    }
  }
  // Transmission compliance per actuator (V.40-V.42, II.41); see actuation.hpp.
  for (size_t a = 0; a < robot.actuators().size(); ++a) {
    const model::Actuator& act = robot.actuators()[a];
    if (act.kind != model::ActuatorKind::kBackbone || act.backbones.empty()) continue;
    const Stage& owner = robot.stage(act.stage);
    const model::ActuationLine& line = owner.segment.line;
    const model::Backbone& bb = robot.backbones()[static_cast<size_t>(act.backbones.front())];
    double L_b = 0.0;
    for (int s : bb.through) L_b += robot.stage(s).segment.length;
    const model::Tube& tube = owner.segment.secondary;
    const double k_c = line.stiffness();
    const double k_b = tube.E * tube.area() / L_b;
    const double capstan = std::exp(2.0 * line.mu * line.wrap_angle);
    const double c_line = capstan / k_c + 1.0 / k_b;
    const auto ai = static_cast<Eigen::Index>(a);
    compliance[ai] = c_line / static_cast<double>(act.backbones.size());
    K_a[ai] = 1.0 / compliance[ai];
  }
  shape.resize(segments.size());
  A_loaded.setZero(6, 2 * static_cast<Eigen::Index>(segments.size()) > kMaxSensedCoordinates
                          ? kMaxSensedCoordinates
                          : 2 * static_cast<Eigen::Index>(segments.size()));
}

void check_workspace(const Robot& robot, const StaticsWorkspace& sws) {
  if (sws.robot_id != robot.id()) {
    throw std::logic_error("statics: workspace was built for another robot than '" +
                           robot.name() + "'");
  }
}

namespace {

[[noreturn]] void fail_length(const Robot& robot, const SegmentEnergyModel& seg, double Theta) {
  throw InputError("psi: " + robot.psi_names()[static_cast<size_t>(seg.theta_index)] +
                   ": a backbone's length in the segment would not be positive (Theta = " +
                   std::to_string(Theta) + " rad bends it beyond the model)");
}

// Energy, gradient, Hessian and the Theta-scaled delta quantities of every segment.
// Per backbone (a = E I, b = r cos(delta + phi), s = sin(delta + phi), l = L + b Theta):
//   u        = a Theta^2 / (2 l)
//   du/dTh   = a Theta (2 L + b Theta) / (2 l^2)
//   du/dd    = a r s Theta^3 / (2 l^2)
//   d2u/dTh2 = a L^2 / l^3
//   d2u/dThdd= a r s Theta^2 (3 L + b Theta) / (2 l^3)
//   d2u/dd2  = a r Theta^3 (c l + 2 r s^2 Theta) / (2 l^3)
// (V.33 and II.56 corrected: II.56 prints 1/2 and 3/2 in the off-diagonal terms, a wrong sign
// and a missing b^2 term in the theta-theta term and Theta^2 for Theta^3 in delta-delta.)
template <bool kDerivatives>
double segment_terms(const Robot& robot, StaticsWorkspace& sws, const Eigen::Ref<const VecX>& psi) {
  double U = 0.0;
  for (const SegmentEnergyModel& seg : sws.segments) {
    const int it = seg.theta_index, id = seg.theta_index + 1;
    const double Theta = psi[it] - model::kTheta0;
    const double delta = psi[id];
    const double L = seg.length;
    const double Th2 = Theta * Theta;
    const double cd = std::cos(delta), sd = std::sin(delta);
    U += seg.EI_primary * Th2 / (2.0 * L);
    double g_t = seg.EI_primary * Theta / L, g_d_hat = 0.0;
    double h_tt = seg.EI_primary / L, h_td = 0.0, h_dd_hat = 0.0, gh_dt = 0.0;
    for (const CrossingBackbone& bb : seg.backbones) {
      const double c = cd * bb.cos_angle - sd * bb.sin_angle;  // cos(delta + phi)
      const double s = sd * bb.cos_angle + cd * bb.sin_angle;  // sin(delta + phi)
      const double b = bb.radius * c;
      const double l = L + b * Theta;
      if (!(l > 0.0)) fail_length(robot, seg, Theta);
      const double a = bb.EI;
      const double il = 1.0 / l, il2 = il * il, il3 = il2 * il;
      U += a * Th2 * 0.5 * il;
      if constexpr (kDerivatives) {
        const double ars = a * bb.radius * s;
        g_t += a * Theta * (2.0 * L + b * Theta) * 0.5 * il2;
        g_d_hat += ars * Th2 * 0.5 * il2;  // (du/dd) / Theta
        h_tt += a * L * L * il3;
        h_td += ars * Th2 * (3.0 * L + b * Theta) * 0.5 * il3;
        h_dd_hat += a * bb.radius * Th2 * (c * l + 2.0 * bb.radius * s * s * Theta) * 0.5 * il3;
        gh_dt += ars * Theta * L * il3;  // d/dTheta of (du/dd) / Theta
      }
    }
    if constexpr (kDerivatives) {
      sws.grad_U[it] = g_t;
      sws.grad_U[id] = g_d_hat * Theta;
      sws.hessian_U(it, it) = h_tt;
      sws.hessian_U(it, id) = h_td;
      sws.hessian_U(id, it) = h_td;
      sws.hessian_U(id, id) = h_dd_hat * Theta;
      sws.grad_scaled[it] = g_t;
      sws.grad_scaled[id] = g_d_hat;
      sws.grad_scaled_jacobian(it, it) = h_tt;
      sws.grad_scaled_jacobian(it, id) = h_td;
      sws.grad_scaled_jacobian(id, it) = gh_dt;
      sws.grad_scaled_jacobian(id, id) = h_dd_hat;
    }
  }
  return U;
}

}  // namespace

double elastic_energy(const Robot& robot, StaticsWorkspace& sws, const Eigen::Ref<const VecX>& psi) {
  check_workspace(robot, sws);
  assert(psi.size() == robot.num_psi());
  sws.energy = segment_terms<false>(robot, sws, psi);
  return sws.energy;
}

const VecX& energy_gradient_hessian(const Robot& robot, StaticsWorkspace& sws,
                                    const Eigen::Ref<const VecX>& psi) {
  check_workspace(robot, sws);
  assert(psi.size() == robot.num_psi());
  // Only segment entries are written below; the others stay zero from construction.
  sws.energy = segment_terms<true>(robot, sws, psi);
  return sws.grad_U;
}

}  // namespace tendril::statics
