#include "tendril/sim/sensors.hpp"

#include <cmath>

#include "tendril/math/so3.hpp"

namespace tendril::sim {

std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t k) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (k + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double TrackerOptions::bias_rms_position() const {
  return std::sqrt(std::max(0.0, total_rms_position * total_rms_position -
                                     jitter_rms_position * jitter_rms_position));
}

double TrackerOptions::bias_rms_angle() const {
  return std::sqrt(std::max(0.0, total_rms_angle * total_rms_angle - jitter_rms_angle * jitter_rms_angle));
}

bool TrackerOptions::is_valid(std::string* why) const {
  auto fail = [&](const char* w) {
    if (why) *why = w;
    return false;
  };
  if (!(rate > 0.0 && std::isfinite(rate))) return fail("tracker.rate: must be positive");
  if (!(jitter_rms_position >= 0.0 && total_rms_position >= jitter_rms_position)) {
    return fail("tracker.total_rms_position: must be >= jitter_rms_position >= 0");
  }
  if (!(jitter_rms_angle >= 0.0 && total_rms_angle >= jitter_rms_angle)) {
    return fail("tracker.total_rms_angle: must be >= jitter_rms_angle >= 0");
  }
  if (!(latency >= 0.0)) return fail("tracker.latency: must be >= 0");
  if (!(dropout_probability >= 0.0 && dropout_probability < 1.0)) {
    return fail("tracker.dropout_probability: must be in [0, 1)");
  }
  if (bias_terms < 1) return fail("tracker.bias_terms: must be at least 1");
  if (!(bias_wavelength > 0.0)) return fail("tracker.bias_wavelength: must be positive");
  if (!(workspace_max.array() > workspace_min.array()).all()) {
    return fail("tracker.workspace_max: must exceed workspace_min on every axis");
  }
  return true;
}

TrackerBiasField::TrackerBiasField(const TrackerOptions& o) {
  std::mt19937_64 rng(o.installation_seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 6.283185307179586);
  const double kmag = 6.283185307179586 / o.bias_wavelength;
  for (int j = 0; j < o.bias_terms; ++j) {
    Vec3 dir(normal(rng), normal(rng), normal(rng));
    dir.normalize();
    k_.push_back(dir * kmag * (0.5 + std::abs(normal(rng)) * 0.5));
    phase_.push_back(uniform(rng));
    a_p_.emplace_back(normal(rng), normal(rng), normal(rng));
    a_r_.emplace_back(normal(rng), normal(rng), normal(rng));
  }
  // Scale so the RMS over a fixed quasi-random set of points of the workspace box is exact.
  const int n = 4096;
  double sp = 0.0, sr = 0.0;
  const Vec3 lo = o.workspace_min, span = o.workspace_max - o.workspace_min;
  for (int i = 0; i < n; ++i) {
    // Additive recurrence (R3 sequence): low-discrepancy points in the box.
    const Vec3 f(std::fmod(0.5 + i * 0.8191725133961645, 1.0), std::fmod(0.5 + i * 0.6710436067037893, 1.0),
                 std::fmod(0.5 + i * 0.5497004779019703, 1.0));
    Vec3 dp, dr;
    evaluate(lo + span.cwiseProduct(f), dp, dr);
    sp += dp.squaredNorm();
    sr += dr.squaredNorm();
  }
  const double gp = sp > 0.0 ? o.bias_rms_position() / std::sqrt(sp / n) : 0.0;
  const double gr = sr > 0.0 ? o.bias_rms_angle() / std::sqrt(sr / n) : 0.0;
  for (Vec3& a : a_p_) a *= gp;
  for (Vec3& a : a_r_) a *= gr;
}

void TrackerBiasField::evaluate(const Vec3& p, Vec3& dp, Vec3& dr) const {
  dp.setZero();
  dr.setZero();
  for (size_t j = 0; j < k_.size(); ++j) {
    const double s = std::sin(k_[j].dot(p) + phase_[j]);
    dp += a_p_[j] * s;
    dr += a_r_[j] * s;
  }
}

EmTracker::EmTracker(const TrackerOptions& options, std::uint64_t seed)
    : options_(options), bias_(options), rng_(seed) {
  const int slots = static_cast<int>(std::ceil(options.latency * options.rate)) + 2;
  queue_.assign(static_cast<size_t>(slots), Pose());
  queue_time_.assign(static_cast<size_t>(slots), 0.0);
  queue_valid_.assign(static_cast<size_t>(slots), 0);
}

Pose EmTracker::measure(const Pose& X) {
  Vec3 dp, dr;
  bias_.evaluate(X.p, dp, dr);
  const double sp = options_.jitter_rms_position / std::sqrt(3.0);
  const double sr = options_.jitter_rms_angle / std::sqrt(3.0);
  Vec3 np(normal_(rng_), normal_(rng_), normal_(rng_));
  Vec3 nr(normal_(rng_), normal_(rng_), normal_(rng_));
  Pose y;
  y.p = X.p + dp + sp * np;
  y.R = math::exp_so3(dr) * X.R * math::exp_so3(sr * nr);
  if (options_.five_dof) {
    // Roll about the sensor axis is not observable: report the minimal rotation taking the
    // world z axis to the measured sensor axis.
    const Vec3 z = y.R.col(2);
    const Vec3 axis = Vec3::UnitZ().cross(z);
    const double s = axis.norm(), c = z.z();
    y.R = s > 1e-12 ? math::rot_axis(axis / s, std::atan2(s, c))
                    : (c > 0.0 ? Mat3::Identity() : math::rot_x(3.14159265358979323846));
  }
  return y;
}

bool EmTracker::update(double t, const Pose& X) {
  const double period = 1.0 / options_.rate;
  while (t + 1e-12 >= next_sample_) {
    const int slot = (head_ + count_) % static_cast<int>(queue_.size());
    queue_[static_cast<size_t>(slot)] = measure(X);
    queue_time_[static_cast<size_t>(slot)] = next_sample_;
    queue_valid_[static_cast<size_t>(slot)] = uniform_(rng_) >= options_.dropout_probability;
    if (count_ < static_cast<int>(queue_.size())) {
      ++count_;
    } else {
      head_ = (head_ + 1) % static_cast<int>(queue_.size());
    }
    next_sample_ += period;
  }
  bool released = false;
  while (count_ > 0 && queue_time_[static_cast<size_t>(head_)] + options_.latency <= t + 1e-12) {
    const auto h = static_cast<size_t>(head_);
    if (queue_valid_[h]) last_ = queue_[h];  // a dropout holds the last value
    last_valid_ = queue_valid_[h] != 0;
    last_stamp_ = queue_time_[h];
    head_ = (head_ + 1) % static_cast<int>(queue_.size());
    --count_;
    released = true;
  }
  return released;
}

bool LoadCellOptions::is_valid(std::string* why) const {
  if (!(noise_rms >= 0.0) || !std::isfinite(offset)) {
    if (why) *why = "load_cell: noise_rms must be >= 0 and offset finite";
    return false;
  }
  return true;
}

LoadCell::LoadCell(const LoadCellOptions& options, std::uint64_t seed) : options_(options), rng_(seed) {}

double LoadCell::measure(double force) { return force + options_.offset + options_.noise_rms * normal_(rng_); }

}  // namespace tendril::sim
