#pragma once
// Sensor models of the plant (plant-model.md §3.1): an electromagnetic tracker with a smooth,
// repeatable position-dependent bias field plus white jitter, latency, dropouts and a 5-DoF
// variant; load cells with offset and noise; encoders with a resolution. Every random source
// is a std::mt19937_64 seeded by the caller: the same seed gives bit-identical samples.

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::sim {

struct TrackerOptions {
  double rate = 125.0;                      ///< [Hz]
  double total_rms_position = 1.4e-3;       ///< static accuracy, 3-D RMS [m]
  double jitter_rms_position = 0.3e-3;      ///< white noise, 3-D RMS [m]
  double total_rms_angle = 0.5 * 3.14159265358979323846 / 180.0;   ///< [rad]
  double jitter_rms_angle = 0.1 * 3.14159265358979323846 / 180.0;  ///< [rad]
  double latency = 0.0;                     ///< [s], a multiple of 1/rate is exact
  double dropout_probability = 0.0;         ///< per sample
  bool five_dof = false;                    ///< roll about the sensor z axis not reported
  int bias_terms = 12;                      ///< smooth field: sum of this many plane waves
  double bias_wavelength = 0.25;            ///< [m], typical length of the bias field
  Vec3 workspace_min = Vec3(-0.1, -0.1, 0.0);   ///< box over which the bias RMS is set [m]
  Vec3 workspace_max = Vec3(0.1, 0.1, 0.2);
  std::uint64_t installation_seed = 1;      ///< the bias field (one per installation)

  /// Bias RMS = sqrt(total^2 - jitter^2) (position [m] and angle [rad]).
  double bias_rms_position() const;
  double bias_rms_angle() const;
  bool is_valid(std::string* why) const;
};

/// The repeatable distortion of the tracker: position and rotation-vector offsets as smooth
/// functions of the sensor position, scaled to the configured RMS over the workspace box.
class TrackerBiasField {
 public:
  explicit TrackerBiasField(const TrackerOptions& options);
  /// Position offset [m] and rotation-vector offset [rad] at p_W.
  void evaluate(const Vec3& p_W, Vec3& dp, Vec3& dtheta) const;

 private:
  std::vector<Vec3> k_;        // wave vectors
  std::vector<double> phase_;
  std::vector<Vec3> a_p_, a_r_;
};

/// One EM sensor: y = T_bias(x) T_true T_noise, sampled at `rate`, delayed by `latency`.
class EmTracker {
 public:
  EmTracker(const TrackerOptions& options, std::uint64_t seed);

  /// Measurement of a true pose now (no timing): bias, jitter, 5-DoF projection.
  Pose measure(const Pose& X_true);
  /// Advances to time t with the true pose; returns true when a new sample is released
  /// (after the latency). The released sample is in last().
  bool update(double t, const Pose& X_true);
  const Pose& last() const { return last_; }
  bool last_valid() const { return last_valid_; }
  double last_stamp() const { return last_stamp_; }
  const TrackerOptions& options() const { return options_; }
  const TrackerBiasField& bias() const { return bias_; }

 private:
  TrackerOptions options_;
  TrackerBiasField bias_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  double next_sample_ = 0.0;
  std::vector<Pose> queue_;            // ring buffer of pending samples
  std::vector<double> queue_time_;
  std::vector<char> queue_valid_;
  int head_ = 0, count_ = 0;
  Pose last_;
  bool last_valid_ = false;
  double last_stamp_ = -1.0;
};

struct LoadCellOptions {
  double noise_rms = 0.01;  ///< [N]
  double offset = 0.0;      ///< [N], added to every reading
  bool is_valid(std::string* why) const;
};

class LoadCell {
 public:
  LoadCell(const LoadCellOptions& options, std::uint64_t seed);
  double measure(double force);

 private:
  LoadCellOptions options_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// Seed for the k-th random source derived from a caller's seed (splitmix64).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t k);

}  // namespace tendril::sim
