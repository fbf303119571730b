#include "tendril/sensing/displacement.hpp"

#include <algorithm>
#include <cmath>

#include "tendril/kinematics/segment.hpp"
#include "tendril/model/error.hpp"

namespace tendril::sensing {

bool DisplacementOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!(threshold > 0.0) || !std::isfinite(threshold)) return fail("displacement.threshold: must be positive [m]");
  if (!(window_s > 0.0) || !std::isfinite(window_s)) return fail("displacement.window_s: must be positive [s]");
  if (average < 1 || average > 1000) return fail("displacement.average: must be in [1, 1000] samples");
  if (!(max_travel > 0.0) || !std::isfinite(max_travel)) return fail("displacement.max_travel: must be positive [m]");
  if (window_q < 1) return fail("displacement.window_q: must be at least 1 sample");
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) return fail("displacement.rate_hz: must be positive [Hz]");
  if (window_s * rate_hz > 100000.0) return fail("displacement.window_s: at most 100000 samples of the tracker");
  if (!(jitter_position >= 0.0) || !(jitter_angle >= 0.0) || !(jitter_gain >= 0.0) || !std::isfinite(jitter_position) ||
      !std::isfinite(jitter_angle) || !std::isfinite(jitter_gain)) {
    return fail("displacement.jitter_position, jitter_angle, jitter_gain: must be >= 0");
  }
  return true;
}

double DisplacementOptions::effective_threshold(double length) const {
  const double per_axis = std::sqrt(2.0 / 3.0 * (jitter_position * jitter_position +
                                                 jitter_angle * length * jitter_angle * length));
  const double sigma_d = per_axis * std::sqrt(2.0 / static_cast<double>(average));
  return std::max(threshold, jitter_gain * sigma_d);
}

DisplacementDrift::DisplacementDrift(double length, const Options& options) : length_(length), options_(options) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError(why);
  window_ = std::max(1, static_cast<int>(std::lround(options_.window_s * options_.rate_hz)));
  threshold_ = options_.effective_threshold(length_);
  state_.raw.assign(static_cast<size_t>(options_.average), Vec3::Zero());
  // window_ + 1 entries: the newest and the one window_s before it.
  state_.mean.assign(static_cast<size_t>(window_ + 1), Vec3::Zero());
  state_.model.assign(static_cast<size_t>(window_ + 1), Vec3::Zero());
}

void DisplacementDrift::reset() {
  // The rings keep their size; mean and model are written before they are read again.
  State& s = state_;
  std::fill(s.raw.begin(), s.raw.end(), Vec3::Zero());
  s.raw_sum = Vec3::Zero();
  s.samples = 0;
  s.counter = 0;
  s.detected = false;
  s.detect_time = 0.0;
  s.last = DisplacementSample{};
}

void DisplacementDrift::rearm() {
  state_.detected = false;
  state_.counter = 0;
}

const DisplacementSample& DisplacementDrift::update(double t, const Pose& X_BG, double theta, double delta) {
  State& s = state_;
  const Vec3 p_model = kinematics::segment_frame_at(length_, theta, delta, length_).p;
  const Vec3 dev = X_BG.p - p_model;
  const auto A = static_cast<long>(s.raw.size());
  Vec3& slot = s.raw[static_cast<size_t>(s.samples % A)];
  s.raw_sum += dev - slot;
  slot = dev;
  const long n_avg = std::min(s.samples + 1, A);
  const auto W = static_cast<long>(s.mean.size());
  const auto now = static_cast<size_t>(s.samples % W);
  s.mean[now] = s.raw_sum / static_cast<double>(n_avg);
  s.model[now] = p_model;
  ++s.samples;
  DisplacementSample& out = s.last;
  out = DisplacementSample{};
  out.t = t;
  // Tested once the average is full and the ring holds a whole window after it.
  if (s.samples >= A + W - 1) {
    const auto then = static_cast<size_t>((s.samples - W) % W);  // window_ samples before now
    out.d = (s.mean[now] - s.mean[then]).norm();
    out.travel = (s.model[now] - s.model[then]).norm();
    out.tested = out.travel < options_.max_travel;
    out.above = out.tested && out.d > threshold_;
  }
  if (out.above) {
    ++s.counter;
    if (!s.detected && s.counter >= options_.window_q) {
      s.detected = true;
      s.detect_time = t;
      out.detected_now = true;
    }
  } else {
    s.counter = 0;
  }
  return out;
}

}  // namespace tendril::sensing
