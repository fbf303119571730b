#include "tendril/sensing/jfd.hpp"

#include <cmath>
#include <stdexcept>

#include "tendril/model/error.hpp"

namespace tendril::sensing {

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
  if (xi_floor == 0.0 && friction_fraction == 0.0) {
    return fail("jfd.xi_floor, jfd.friction_fraction: one must be > 0");
  }
  if (window_q < 1) return fail("jfd.window_q: must be at least 1 sample");
  return true;
}

JfdDetector::JfdDetector(const model::Robot& robot, const Options& options) : options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError(why);
  for (int s : robot.segment_stages()) psi_offset_.push_back(robot.stage(s).psi_offset);
  state_.segments.resize(psi_offset_.size());
  diff_ = VecX::Zero(robot.num_q());
  rho_ = VecX::Zero(robot.num_psi());
  load_ = VecX::Zero(robot.num_psi());
}

void JfdDetector::reset() {
  for (JfdSegment& s : state_.segments) s = JfdSegment{};
}

void JfdDetector::rearm(int segment) {
  JfdSegment& s = state_.segments.at(static_cast<size_t>(segment));
  s.detected = false;
  s.counter = 0;
}

void JfdDetector::set_state(const State& s) {
  if (s.segments.size() != state_.segments.size()) {
    throw std::logic_error("jfd: state of another robot");
  }
  state_.segments = s.segments;  // same size: no allocation
}

bool JfdDetector::update(double t, const Eigen::Ref<const MatX>& J, const Eigen::Ref<const VecX>& tau_lc,
                         const Eigen::Ref<const VecX>& tau_model) {
  if (J.rows() != diff_.size() || J.cols() != rho_.size() || tau_lc.size() != diff_.size() ||
      tau_model.size() != diff_.size()) {
    throw InputError("jfd: J_joint must be " + std::to_string(diff_.size()) + " x " +
                     std::to_string(rho_.size()) + " and the force vectors " +
                     std::to_string(diff_.size()) + " long");
  }
  diff_ = tau_model - tau_lc;
  rho_.noalias() = J.transpose() * diff_;     // IV.2 before the norm
  load_.noalias() = J.transpose() * tau_lc;   // IV.5 bound
  bool any = false;
  for (size_t k = 0; k < state_.segments.size(); ++k) {
    JfdSegment& s = state_.segments[k];
    const auto o = static_cast<Eigen::Index>(psi_offset_[k]);
    s.chi = rho_.segment<2>(o).norm();
    s.xi = options_.xi_floor +
           options_.alpha * options_.friction_fraction * load_.segment<2>(o).norm();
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
