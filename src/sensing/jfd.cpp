#include "tendril/sensing/jfd.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tendril/model/error.hpp"

namespace tendril::sensing {

const char* jfd_model_name(JfdModel m) {
  switch (m) {
    case JfdModel::kFraction: return "fraction";
    case JfdModel::kCapstan: return "capstan";
  }
  return "?";
}

bool JfdOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(xi_floor >= 0.0) || !std::isfinite(xi_floor)) return fail("jfd.xi_floor: must be >= 0");
  if (!(friction_fraction >= 0.0) || !(friction_fraction < 1.0)) {
    return fail("jfd.friction_fraction: must be in [0, 1)");
  }
  if (!(alpha >= 1.0) || !std::isfinite(alpha)) return fail("jfd.alpha: must be >= 1");
  if (model == JfdModel::kFraction && xi_floor == 0.0 && friction_fraction == 0.0) {
    return fail("jfd.xi_floor, jfd.friction_fraction: one must be > 0");
  }
  if (!(residual_fraction >= 0.0) || !(residual_fraction < 1.0)) {
    return fail("jfd.residual_fraction: must be in [0, 1)");
  }
  if (!(load_cell_noise >= 0.0) || !std::isfinite(load_cell_noise)) {
    return fail("jfd.load_cell_noise: must be >= 0 [N]");
  }
  if (model == JfdModel::kCapstan && xi_floor == 0.0 && residual_fraction == 0.0 && load_cell_noise == 0.0) {
    return fail("jfd.xi_floor, jfd.residual_fraction, jfd.load_cell_noise: one must be > 0");
  }
  if (window_q < 1) return fail("jfd.window_q: must be at least 1 sample");
  return true;
}

JfdDetector::JfdDetector(const model::Robot& robot, const Options& options) : options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError(why);
  for (int s : robot.segment_stages()) psi_offset_.push_back(robot.stage(s).psi_offset);
  state_.segments.resize(psi_offset_.size());
  const int m = robot.num_q();
  lines_.resize(static_cast<size_t>(m));
  for (int a = 0; a < m; ++a) {
    const model::Actuator& act = robot.actuators()[static_cast<size_t>(a)];
    if (act.kind != model::ActuatorKind::kBackbone || act.backbones.empty()) continue;
    const model::Backbone& bb = robot.backbones()[static_cast<size_t>(act.backbones.front())];
    const model::ActuationLine& line = robot.stage(bb.stage).segment.line;
    Line& l = lines_[static_cast<size_t>(a)];
    l.mu = line.mu;
    l.wrap = line.wrap_angle;
    l.k_line = line.stiffness();
    l.backlash = line.backlash;
    for (int s : bb.through) l.theta_index.push_back(robot.stage(s).psi_offset);
  }
  state_.direction.assign(static_cast<size_t>(m), 0.0);
  diff_ = VecX::Zero(m);
  rho_ = VecX::Zero(robot.num_psi());
  load_ = VecX::Zero(robot.num_psi());
  tau_r_ = VecX::Zero(m);
  u_ = VecX::Zero(m);
  qdot_ = VecX::Zero(m);
}

void JfdDetector::reset() {
  for (JfdSegment& s : state_.segments) s = JfdSegment{};
  std::fill(state_.direction.begin(), state_.direction.end(), 0.0);
  state_.t_prev = 0.0;
  state_.started = false;
}

void JfdDetector::rearm(int segment) {
  JfdSegment& s = state_.segments.at(static_cast<size_t>(segment));
  s.detected = false;
  s.counter = 0;
}

void JfdDetector::set_state(const State& s) {
  if (s.segments.size() != state_.segments.size() || s.direction.size() != state_.direction.size()) {
    throw std::logic_error("jfd: state of another robot");
  }
  state_.segments = s.segments;  // same sizes: no allocation
  state_.direction = s.direction;
  state_.t_prev = s.t_prev;
  state_.started = s.started;
}

namespace {

void check_sizes(Eigen::Index m, Eigen::Index n, const Eigen::Ref<const MatX>& J,
                 const Eigen::Ref<const VecX>& tau_lc, const Eigen::Ref<const VecX>& tau_model) {
  if (J.rows() != m || J.cols() != n || tau_lc.size() != m || tau_model.size() != m) {
    throw InputError("jfd: J_joint must be " + std::to_string(m) + " x " + std::to_string(n) +
                     " and the force vectors " + std::to_string(m) + " long");
  }
}

}  // namespace

bool JfdDetector::update(double t, const Eigen::Ref<const MatX>& J, const Eigen::Ref<const VecX>& tau_lc,
                         const Eigen::Ref<const VecX>& tau_model) {
  check_sizes(diff_.size(), rho_.size(), J, tau_lc, tau_model);
  tau_r_ = tau_lc;
  diff_ = tau_model - tau_lc;
  rho_.noalias() = J.transpose() * diff_;     // IV.2 before the norm
  load_.noalias() = J.transpose() * tau_lc;   // IV.5 bound
  for (size_t k = 0; k < state_.segments.size(); ++k) {
    const auto o = static_cast<Eigen::Index>(psi_offset_[k]);
    state_.segments[k].xi = options_.xi_floor +
                            options_.alpha * options_.friction_fraction * load_.segment<2>(o).norm();
  }
  return test(t);
}

bool JfdDetector::update(double t, const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& psi_dot,
                         const Eigen::Ref<const MatX>& J, const Eigen::Ref<const VecX>& tau_lc,
                         const Eigen::Ref<const VecX>& tau_model) {
  if (options_.model == JfdModel::kFraction) return update(t, J, tau_lc, tau_model);
  check_sizes(diff_.size(), rho_.size(), J, tau_lc, tau_model);
  if (psi.size() != rho_.size() || psi_dot.size() != rho_.size()) {
    throw InputError("jfd: psi and psi_dot must have " + std::to_string(rho_.size()) + " entries");
  }
  const double dt = state_.started ? std::max(0.0, t - state_.t_prev) : 0.0;
  state_.t_prev = t;
  state_.started = true;
  qdot_.noalias() = J * psi_dot;
  for (Eigen::Index a = 0; a < diff_.size(); ++a) {
    const Line& l = lines_[static_cast<size_t>(a)];
    double bend = l.wrap;
    for (int i : l.theta_index) bend += std::abs(psi[i] - model::kTheta0);
    const double kappa = l.mu * bend;
    const double tau = tau_lc[a];
    double& z = state_.direction[static_cast<size_t>(a)];
    // Play operator: the friction reverses after the line has moved through its band.
    const double band = l.backlash + (l.k_line > 0.0 ? 2.0 * std::sinh(kappa) * std::abs(tau) / l.k_line : 0.0);
    if (band > 0.0) {
      z = std::clamp(z + 2.0 * qdot_[a] * dt / band, -1.0, 1.0);
    } else if (qdot_[a] != 0.0) {
      z = qdot_[a] > 0.0 ? 1.0 : -1.0;
    }
    const double drive = tau >= 0.0 ? z : -z;  // +1: the actuator drives the line
    tau_r_[a] = tau * std::exp(-drive * kappa);
    u_[a] = std::abs(tau) * (options_.residual_fraction + (1.0 - std::abs(z)) * std::expm1(kappa)) +
            3.0 * options_.load_cell_noise;
  }
  diff_ = tau_model - tau_r_;
  rho_.noalias() = J.transpose() * diff_;
  for (Eigen::Index c = 0; c < load_.size(); ++c) {
    double b = 0.0;  // sum_a |J_a,c| u_a, without a temporary
    for (Eigen::Index a = 0; a < u_.size(); ++a) b += std::abs(J(a, c)) * u_[a];
    load_[c] = b;
  }
  for (size_t k = 0; k < state_.segments.size(); ++k) {
    const auto o = static_cast<Eigen::Index>(psi_offset_[k]);
    state_.segments[k].xi = options_.xi_floor + options_.alpha * load_.segment<2>(o).norm();
  }
  return test(t);
}

bool JfdDetector::test(double t) {
  bool any = false;
  for (size_t k = 0; k < state_.segments.size(); ++k) {
    JfdSegment& s = state_.segments[k];
    const auto o = static_cast<Eigen::Index>(psi_offset_[k]);
    s.chi = rho_.segment<2>(o).norm();
    s.above = std::isfinite(s.chi) && s.chi > s.xi;
    if (s.above) {
      if (s.counter == 0) s.window_start = t;
      ++s.counter;
      if (!s.detected && s.counter >= options_.window_q) {
        s.detected = true;
        s.detect_time = t;
        any = true;
      }
    } else {
      s.counter = 0;
    }
  }
  return any;
}

}  // namespace tendril::sensing
