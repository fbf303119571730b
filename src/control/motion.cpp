#include "tendril/control/motion.hpp"

#include <algorithm>
#include <cmath>

#include "tendril/model/error.hpp"

namespace tendril::control {

using model::Robot;

bool RateLimits::is_valid(std::string* why) const {
  if (!(q_dot_max > 0.0) || !(psi_dot_max > 0.0)) {
    if (why) *why = "q_dot_max, psi_dot_max: must be positive";
    return false;
  }
  return true;
}

namespace {

/// The uniform factor (<= 1) that keeps every rate within its limit: |psi_dot| and |J_joint psi_dot|.
/// Sets kRateScaled in status when it is below 1.
double rate_scale(const Eigen::Ref<const VecX>& psi_dot, const MatX& J_joint, const RateLimits& limits,
                  std::uint32_t& status) {
  double scale = 1.0;
  const double pmax = psi_dot.cwiseAbs().maxCoeff();
  if (pmax > limits.psi_dot_max) scale = std::min(scale, limits.psi_dot_max / pmax);
  for (Eigen::Index r = 0; r < J_joint.rows(); ++r) {
    const double qd = std::abs(J_joint.row(r).dot(psi_dot));
    if (qd > limits.q_dot_max) scale = std::min(scale, limits.q_dot_max / qd);
  }
  if (scale < 1.0) status |= kRateScaled;
  return scale;
}

}  // namespace

std::uint32_t integrate_rates(const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& psi_dot,
                              const MatX& J_joint, double dt, const Eigen::Ref<const VecX>& lo,
                              const Eigen::Ref<const VecX>& hi, const RateLimits& limits,
                              VecX& psi_next) {
  psi_next = psi;
  if (!psi_dot.allFinite() || !std::isfinite(dt) || !(dt > 0.0)) return kRateRejected;
  std::uint32_t status = kRateOk;
  const double scale = rate_scale(psi_dot, J_joint, limits, status);
  for (Eigen::Index i = 0; i < psi.size(); ++i) {
    const double x = psi[i] + dt * scale * psi_dot[i];  // III.42
    const double c = std::clamp(x, lo[i], hi[i]);
    if (c != x) status |= kRateClamped;
    psi_next[i] = c;
  }
  return status;
}

std::uint32_t integrate_rates(const Robot& robot, const Eigen::Ref<const VecX>& psi,
                              const Eigen::Ref<const VecX>& psi_dot, const MatX& J_joint, double dt,
                              const Eigen::Ref<const VecX>& lo, const Eigen::Ref<const VecX>& hi,
                              const RateLimits& limits, VecX& psi_next) {
  psi_next = psi;
  if (!psi_dot.allFinite() || !std::isfinite(dt) || !(dt > 0.0)) return kRateRejected;
  std::uint32_t status = kRateOk;
  const double scale = rate_scale(psi_dot, J_joint, limits, status);
  for (Eigen::Index i = 0; i < psi.size(); ++i) psi_next[i] = psi[i] + dt * scale * psi_dot[i];  // III.42
  for (int s : robot.segment_stages()) {
    const int j = robot.stage(s).psi_offset;
    // Crossing straight from the theta < theta_0 side (the sign of q(Psi) = r cos(.) (theta - theta_0)
    // flips together with cos(delta + pi)).
    if (hi[j] >= model::kTheta0 && psi_next[j] > model::kTheta0 && psi[j] <= model::kTheta0) {
      psi_next[j] = 2.0 * model::kTheta0 - psi_next[j];
      // delta + pi, kept in (-pi, pi] when delta is unbounded: a task that holds a segment at
      // straight may cross on successive ticks (the shape and q do not change; delta is
      // undefined there), and delta must not wind up.
      double d = psi_next[j + 1] + M_PI;
      if (std::isinf(lo[j + 1]) && std::isinf(hi[j + 1])) {
        d = std::remainder(d, 2.0 * M_PI);
      } else if (d > hi[j + 1]) {
        d -= 2.0 * M_PI;
      }
      psi_next[j + 1] = d;
    }
  }
  for (Eigen::Index i = 0; i < psi.size(); ++i) {
    const double c = std::clamp(psi_next[i], lo[i], hi[i]);
    if (c != psi_next[i]) status |= kRateClamped;
    psi_next[i] = c;
  }
  return status;
}

bool ResectoscopeFixtureOptions::is_valid(const Robot& robot, std::string* why) const {
  try {
    const int s = robot.stage_index(segment);
    if (robot.stage(s).type != model::StageType::kSegment) {
      if (why) *why = "segment: '" + segment + "' is not a continuum segment";
      return false;
    }
    const int i = robot.stage_index(insertion);
    if (robot.stage(i).type != model::StageType::kInsertion) {
      if (why) *why = "insertion: '" + insertion + "' is not an insertion stage";
      return false;
    }
  } catch (const InputError& e) {
    if (why) *why = e.what();
    return false;
  }
  if (!(k_d >= 0.0)) {
    if (why) *why = "k_d: must not be negative";
    return false;
  }
  return true;
}

ResectoscopeFixture::ResectoscopeFixture(const Robot& robot, ResectoscopeFixtureOptions options)
    : options_(std::move(options)) {
  std::string why;
  if (!options_.is_valid(robot, &why)) throw InputError("resectoscope fixture: " + why);
  const model::Stage& seg = robot.stage(robot.stage_index(options_.segment));
  theta_ = seg.psi_offset;
  length_ = seg.segment.length;
  ins_ = robot.stage(robot.stage_index(options_.insertion)).psi_offset;
}

double ResectoscopeFixture::safe_angle(double q_ins) const {
  if (q_ins >= 0.0) return options_.theta_min;
  const double frac = std::min(-q_ins / length_, 1.0);
  return options_.theta_min + (model::kTheta0 - options_.theta_min) * frac;  // III.43
}

void ResectoscopeFixture::update(const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& psi_dot_des,
                                 double dt, FixtureCommand& f, VecX& lo) const {
  const double q = psi[ins_];
  const double q_next = q + dt * psi_dot_des[ins_];
  f.active = false;
  f.k = 0;
  if (q > 0.0 && q_next > 0.0) return;  // Algorithm 3: outside the tube, no fixture
  const double safe_now = safe_angle(q), safe_next = safe_angle(q_next);
  f.active = true;
  f.k = 1;
  f.V_bar.col(0).setZero();
  f.V_bar(theta_, 0) = 1.0;  // III.40
  f.psi_dot_fix.setZero();
  const double rise = std::max(safe_next - safe_now, 0.0) / dt;
  f.psi_dot_fix[theta_] = options_.k_d * std::max(safe_now - psi[theta_], 0.0) + rise;  // III.41
  lo[theta_] = std::max(lo[theta_], safe_next);
}

bool CscOptions::is_valid(std::string* why) const {
  if (!(kp >= 0.0) || !(kd >= 0.0) || !(max_correction >= 0.0) || !(derivative_filter > 0.0)) {
    if (why) *why = "kp, kd, max_correction must not be negative; derivative_filter must be positive";
    return false;
  }
  return true;
}

ConfigurationSpaceController::ConfigurationSpaceController(const Robot& robot, CscOptions options)
    : robot_(&robot), options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("csc: " + why);
  reset(robot.psi_home());
}

void ConfigurationSpaceController::reset(const Eigen::Ref<const VecX>& psi) {
  state_.psi_cmd = psi;
  state_.e_prev = VecX::Zero(psi.size());
  state_.e_dot = VecX::Zero(psi.size());
  state_.initialized = false;
  correction_ = VecX::Zero(psi.size());
}

const VecX& ConfigurationSpaceController::update(const Eigen::Ref<const VecX>& psi_d,
                                                 const Eigen::Ref<const VecX>& psi_dot_d,
                                                 const Eigen::Ref<const VecX>& psi_meas,
                                                 const Eigen::Ref<const Eigen::Matrix<bool, Eigen::Dynamic, 1>>& measured,
                                                 double dt) {
  (void)psi_dot_d;
  const Eigen::Index n = psi_d.size();
  const double a = dt / (options_.derivative_filter + dt);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!measured[i] || !std::isfinite(psi_meas[i])) {
      correction_[i] = 0.0;
      continue;
    }
    double e = psi_d[i] - psi_meas[i];  // III.1
    if (robot_->psi_names()[static_cast<size_t>(i)].ends_with(".delta")) e = std::remainder(e, 2.0 * M_PI);
    if (state_.initialized) {
      const double raw = (e - state_.e_prev[i]) / dt;
      state_.e_dot[i] += a * (raw - state_.e_dot[i]);
    }
    state_.e_prev[i] = e;
    // Psi_cmd = Psi_d + integral of (K_p e + K_d e_dot): the Psi_dot_d term of III.8 is Psi_d itself.
    correction_[i] += dt * (options_.kp * e + options_.kd * state_.e_dot[i]);
    correction_[i] = std::clamp(correction_[i], -options_.max_correction, options_.max_correction);
  }
  state_.initialized = true;
  state_.psi_cmd = psi_d + correction_;
  return state_.psi_cmd;
}

const VecX& ConfigurationSpaceController::feed_forward(const Eigen::Ref<const VecX>& psi_d) {
  state_.psi_cmd = psi_d + correction_;
  return state_.psi_cmd;
}

}  // namespace tendril::control
