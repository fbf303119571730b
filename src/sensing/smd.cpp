#include "tendril/sensing/smd.hpp"

#include <algorithm>
#include <cmath>

#include "tendril/model/error.hpp"

namespace tendril::sensing {

namespace {

bool fail(std::string* why, const std::string& m) {
  if (why != nullptr) *why = m;
  return false;
}

bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

bool TrackerErrorModel::is_valid(std::string* why) const {
  if (!non_negative(jitter_position)) return fail(why, "tracker.jitter_position: must be >= 0");
  if (!non_negative(jitter_angle)) return fail(why, "tracker.jitter_angle: must be >= 0");
  if (!non_negative(bias_position)) return fail(why, "tracker.bias_position: must be >= 0");
  if (!non_negative(bias_angle)) return fail(why, "tracker.bias_angle: must be >= 0");
  return true;
}

bool SmdOptions::is_valid(std::string* why) const {
  if (!filter.is_valid(why)) return false;
  if (!tracker.is_valid(why)) return false;
  if (window_q < 1) return fail(why, "window_q: must be at least 1 sample");
  if (!non_negative(zeta)) return fail(why, "zeta: must be >= 0 (0 selects the IV.15 bound)");
  if (!(zeta_alpha > 1.0) || !std::isfinite(zeta_alpha)) {
    return fail(why, "zeta_alpha: must be > 1 (IV.15)");
  }
  if (!(epsilon > 0.0) || !std::isfinite(epsilon)) return fail(why, "epsilon: must be positive");
  if (!non_negative(epsilon_floor)) return fail(why, "epsilon_floor: must be >= 0");
  if (!non_negative(epsilon_gain)) return fail(why, "epsilon_gain: must be >= 0");
  if (threshold == ThresholdMode::kAdaptive && epsilon_floor == 0.0 && epsilon_gain == 0.0) {
    return fail(why, "epsilon_floor, epsilon_gain: an adaptive threshold needs one of them > 0");
  }
  if (!non_negative(baseline_time)) return fail(why, "baseline_time: must be >= 0 (0: off)");
  if (!(baseline_gate > 0.0) || !(baseline_gate <= 1.0)) {
    return fail(why, "baseline_gate: must be in (0, 1]");
  }
  if (!non_negative(gate_wait_s)) return fail(why, "gate_wait_s: must be >= 0 (0: the model's |w| alone)");
  if (!non_negative(baseline_prior_s)) return fail(why, "baseline_prior_s: must be >= 0");
  if (!(baseline_cusum_weight >= 0.0) || !(baseline_cusum_weight <= 1.0)) {
    return fail(why, "baseline_cusum_weight: must be in [0, 1]");
  }
  if (!(cusum_drift > 0.0) || !(cusum_drift < 1.0)) return fail(why, "cusum_drift: must be in (0, 1)");
  if (!non_negative(cusum_limit)) return fail(why, "cusum_limit: must be >= 0 (0: off)");
  return true;
}

double SmdOptions::zeta_bound() const {
  // Per-axis angular jitter of the relative pose (two sensors), IV.15 with the filter's gain.
  const double eps_s = tracker.jitter_angle * std::sqrt(2.0 / 3.0);
  return zeta_alpha * eps_s * filter.rate_hz * filter.slope_gain();
}

double SmdOptions::zeta_used() const { return zeta > 0.0 ? zeta : zeta_bound(); }

SegmentSmd::SegmentSmd(double length, const Options& options) : length_(length), options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("smd: " + why);
  if (!(length > 0.0) || !std::isfinite(length)) {
    throw InputError("smd: segment length must be positive");
  }
  zeta_ = options_.zeta_used();
}

void SegmentSmd::reset() {
  state_ = State{};
  out_ = SmdSample{};
  rate_ = PoseRate{};
}

void SegmentSmd::rearm() {
  state_.detected = false;
  state_.counter = 0;
  state_.window_open = false;
  state_.cusum = 0.0;
}

void SegmentSmd::set_state(const State& s) { state_ = s; }

double SegmentSmd::threshold(const Vec3& p, const Vec3& v, const Vec3& w, const Vec3& r) const {
  if (options_.threshold == ThresholdMode::kFixed) return options_.epsilon;
  const TrackerErrorModel& tr = options_.tracker;
  const double N = options_.filter.window;
  const double g = options_.filter.slope_gain() * options_.filter.rate_hz;  // 1/s
  const double w2 = w.squaredNorm();
  const double p2 = p.squaredNorm();
  // Per-axis variances of one relative-pose sample: the end sensor's and the base sensor's
  // position jitter, and the base sensor's angular jitter swinging p.
  const double ja2 = tr.jitter_angle * tr.jitter_angle / 3.0;
  double var_p = (2.0 * tr.jitter_position * tr.jitter_position) / 3.0 + p2 * ja2;
  const double var_w = 2.0 * ja2 * g * g;
  const double var_v = var_p * g * g;
  var_p /= N;
  if (options_.baseline_time <= 0.0) {
    var_p += (2.0 * tr.bias_position * tr.bias_position + p2 * tr.bias_angle * tr.bias_angle) / 3.0;
  }
  const Vec3 u = v + p.cross(w);
  // E|a x e|^2 = 2 |a|^2 s^2 for isotropic e of per-axis variance s^2 (see smd.hpp).
  const double var_r = 2.0 * var_v / w2 + 2.0 * var_p +
                       var_w * (2.0 * p2 / w2 + 2.0 * u.squaredNorm() / (w2 * w2) +
                                4.0 * r.squaredNorm() / w2);
  return options_.epsilon_floor + options_.epsilon_gain * std::sqrt(var_r);
}

const SmdSample& SegmentSmd::update(double t, const Pose& X_BG, double theta, double delta,
                                    double theta_dot, double delta_dot) {
  State& s = state_;
  pose_rate_update(options_.filter, s.filter, X_BG, {t, theta, delta, theta_dot, delta_dot}, rate_);
  out_.detected_now = false;
  out_.valid = rate_.valid;
  if (!rate_.valid) return out_;
  const auto& c = rate_.payload;  // the command of the window centre
  out_.t = c[0];
  Vec3 p, v, w;
  segment_model_twist(length_, 0.0, 0.0, 0.0, c[1], c[2], c[3], c[4], p, v, w);
  const ScrewAxis model = screw_axis(p, v, w);  // Algorithm 4, sigma = 0
  // The sensed ISA; a sensed |w| of zero (a blocked segment) is floored so mu becomes large.
  Vec3 w_bar = rate_.w;
  if (w_bar.squaredNorm() < 1e-18) w_bar = Vec3(1e-9, 0.0, 0.0);
  const ScrewAxis sensed = screw_axis(rate_.p, rate_.v, w_bar, 0.0);
  out_.omega = model.speed;
  // Gate (IV.15): the model's |w| > zeta; with gate_wait_s it opens once the measured |w| has
  // passed zeta too, or gate_wait_s after the model's did, and stays open while the model's does.
  if (!(model.speed > zeta_)) {
    s.gate_open = false;
    s.model_on = false;
  } else if (!s.gate_open) {
    if (!s.model_on) s.model_on_since = out_.t;
    s.model_on = true;
    s.gate_open = rate_.w.squaredNorm() > zeta_ * zeta_ ||
                  out_.t - s.model_on_since >= options_.gate_wait_s - 1e-9;
  }
  out_.enabled = s.gate_open;
  out_.r_model = model.r;
  out_.r_sensed = sensed.r;
  const Vec3 dev = sensed.r - model.r;
  out_.mu = dev.norm();  // IV.14
  const bool use_baseline = options_.baseline_time > 0.0;
  out_.mu_b = use_baseline ? (dev - s.baseline).norm() : out_.mu;
  out_.epsilon = out_.enabled ? threshold(p, v, w, model.r) : 0.0;
  out_.above = out_.enabled && out_.mu_b > out_.epsilon;  // IV.16

  // CUSUM of the normalised deviation over the enabled samples.
  if (out_.enabled && out_.epsilon > 0.0) {
    if (s.cusum == 0.0) {
      s.cusum_start_index = s.samples;
      s.baseline_onset = s.baseline;  // before this sample adapts b
    }
    s.cusum = std::max(0.0, s.cusum + std::min(out_.mu_b / out_.epsilon, 4.0) - options_.cusum_drift);
  } else {
    s.cusum = 0.0;
  }
  out_.cusum = s.cusum;
  const bool cusum_fires = options_.cusum_limit > 0.0 && s.cusum >= options_.cusum_limit;

  const bool was_open = s.window_open;

  // Algorithm 4 with the window of IV.17.
  if (out_.above) {
    ++s.counter;
    if (!s.window_open) {
      s.window_open = true;
      s.window_start = out_.t;
      s.window_start_index = s.samples;
    }
    if (!s.detected && s.counter >= options_.window_q) {
      s.detected = true;
      s.detect_time = t;
      s.detect_sample_time = out_.t;
      out_.detected_now = true;
    }
  } else {
    s.counter = 0;
    s.window_open = false;
    // While S > 0 the samples weigh baseline_cusum_weight of their |w|^2 (0: b holds).
    const double weight_scale = s.cusum > 0.0 ? options_.baseline_cusum_weight : 1.0;
    if (out_.enabled && use_baseline && !s.detected && weight_scale > 0.0) {
      // An |w|^2-weighted, exponentially forgetting mean of r_bar - r, started from a prior
      // b = 0 worth baseline_prior_s of samples at |w| = 0.1 rad/s (slow, noisy samples weigh
      // little), with each innovation clipped to baseline_gate * epsilon: a contact's step
      // can move b by at most Q * gain * gate * epsilon before it is detected; a slow one,
      // which keeps mu_b under epsilon but S > 0, at baseline_cusum_weight of that rate.
      const double rate = options_.filter.rate_hz;
      const double forget = std::exp(-1.0 / (options_.baseline_time * rate));
      if (s.baseline_weight == 0.0) s.baseline_weight = 0.01 * options_.baseline_prior_s * rate;
      const double weight = weight_scale * w.squaredNorm();
      s.baseline_weight = forget * s.baseline_weight + weight;
      Vec3 innovation = dev - s.baseline;
      const double cap = options_.baseline_gate * out_.epsilon;
      const double size = innovation.norm();
      if (size > cap) innovation *= cap / size;
      s.baseline += (weight / s.baseline_weight) * innovation;
    }
  }

  if (cusum_fires && !s.detected) {
    s.detected = true;
    s.detect_time = t;
    s.detect_sample_time = out_.t;
    // Contact location starts from IV.17's window if it was open, else where S left 0.
    if (!was_open) s.window_start_index = s.cusum_start_index;
    out_.detected_now = true;
  }
  // The deviation that was detected began where S last left 0 (IV.17's window opens later:
  // mu_b > epsilon implies S > 0): b returns to its value there and stays frozen until rearm().
  if (out_.detected_now && use_baseline && options_.baseline_rollback && s.cusum > 0.0) {
    s.baseline = s.baseline_onset;
  }

  SmdHistorySample& h = s.history[static_cast<size_t>(s.samples % kSmdHistory)];
  h.t = out_.t;
  h.theta = c[1];
  h.delta = c[2];
  h.theta_dot = c[3];
  h.delta_dot = c[4];
  h.r_sensed = use_baseline ? Vec3(sensed.r - s.baseline) : sensed.r;
  h.epsilon = out_.epsilon;
  h.mu_b = out_.mu_b;
  h.enabled = out_.enabled;
  ++s.samples;
  return out_;
}

}  // namespace tendril::sensing
