#pragma once
// Screw motion deviation (SMD, IV.14) of one continuum segment and its collision detector
// (IV.15-IV.17, Algorithm 4), one tracker sample at a time.
//
// Per sample: the measured relative pose X_BG (IV.12-IV.13) enters a Savitzky-Golay
// differentiator (pose_rate.hpp); at the window centre (lag (N-1)/2 samples) the sensed ISA
// point r_bar (IV.9) is compared with the model's r(sigma = 0) computed from the command of
// that same instant:   mu = |r(0) - r_bar|                                          (IV.14)
//
// Two departures from the reference, both switchable, because the reference tracker has a
// smooth, pose-dependent bias (1.3 mm / 0.45 deg) on top of 0.3 mm / 0.1 deg jitter:
//  1. Baseline. A bias shifts the sensed ISA by a smooth offset b(t) (a constant offset of the
//     end-disk reading moves the whole axode by it). b is tracked by an exponentially
//     forgetting mean of r_bar - r weighted by |w|^2 while no deviation is flagged, and the
//     detector tests mu_b = |r_bar - r - b|. A contact shifts the ISA abruptly (the
//     constrained Jacobian differs from the free one at the instant of contact) and is caught
//     before b can follow. baseline_time = 0 gives the reference's mu. While the CUSUM below
//     holds evidence of a deviation (S > 0) b learns at baseline_cusum_weight of its weight:
//     a contact loaded slowly enough to stay under epsilon is not absorbed before S adds it up.
//  2. Adaptive threshold. epsilon(t) = epsilon_floor + epsilon_gain * s_r(t), where s_r is the
//     RMS error of r_bar that the tracker jitter produces through the filter and through the
//     first-order sensitivity of IV.6 at the model's current twist:
//       dr = (w x du + dw x u)/|w|^2 - 2 r (w.dw)/|w|^2,  du = dv + dp x w + p x dw,
//     with per-axis errors of the filtered p, v, w from TrackerErrorModel and
//     PoseRateOptions::slope_gain(). s_r grows as 1/|w| at low speed, so slow motion raises the
//     threshold instead of raising false alarms. Without the baseline the bias RMS is added to
//     the position error. ThresholdMode::kFixed uses the constant epsilon of the reference.
// Gate (IV.15): detection runs only while the model's |w| > zeta; zeta = 0 selects the bound
// alpha * eps_s * f_s * g with eps_s the per-axis angular jitter of the relative pose and g the
// filter's slope gain (g = sqrt(2) for the reference's two-point difference), i.e. alpha times
// the per-axis RMS error of the filtered |w|. alpha = 8, not the reference's "2 or 3": the
// first-order propagation of the threshold holds while that error is small against |w|; on the
// plant, with alpha = 3, the sensed ISA at the start of the motion (|w| 5-8 times the error)
// ran up to 1.7 epsilon for several samples (docs/sensing.md, The gate).
//
// CUSUM (cusum_limit > 0; not in the reference). IV.17 needs Q consecutive samples above
// epsilon: a contact whose deviation hovers about epsilon (a contact near the base disk, slow
// motion) resets the count at every noisy dip and is never detected. The normalised deviation
// also feeds a one-sided CUSUM over the enabled samples,
//   S <- max(0, S + min(mu_b / epsilon, 4) - cusum_drift),   detection when S >= cusum_limit,
// which adds the evidence of samples between cusum_drift * epsilon and epsilon. Either rule
// detects; cusum_limit = 0 leaves IV.17 alone.

#include <array>
#include <string>

#include "tendril/math/types.hpp"
#include "tendril/sensing/pose_rate.hpp"
#include "tendril/sensing/screw.hpp"

namespace tendril::sensing {

/// Error model of one 6-DoF EM sensor (RMS over the three axes together).
struct TrackerErrorModel {
  double jitter_position = 0.3e-3;                ///< white noise [m]
  double jitter_angle = 0.1 * 0.017453292519943295;  ///< white noise [rad]
  double bias_position = 1.3e-3;                  ///< smooth, pose-dependent bias [m]
  double bias_angle = 0.45 * 0.017453292519943295;   ///< [rad]
  bool is_valid(std::string* why) const;
};

enum class ThresholdMode { kFixed, kAdaptive };

struct SmdOptions {
  PoseRateOptions filter;          ///< differentiator of the relative pose (window, rate)
  int window_q = 12;               ///< Q of IV.17: consecutive samples above epsilon [samples]
  double zeta = 0.0;               ///< gate on the model's |w| [rad/s]; 0: IV.15 bound
  double zeta_alpha = 8.0;         ///< alpha of IV.15 (> 1): gate at alpha x the |w| error RMS
  ThresholdMode threshold = ThresholdMode::kAdaptive;
  double epsilon = 3.0e-3;         ///< fixed epsilon_k [m] (kFixed)
  double epsilon_floor = 1.0e-3;   ///< epsilon_0 [m] (kAdaptive): model error, residual bias
  double epsilon_gain = 3.5;       ///< multiplier of the propagated jitter RMS (kAdaptive)
  double baseline_time = 2.0;      ///< forgetting time of the bias baseline [s]; 0: off
  double baseline_gate = 0.5;      ///< innovations of the baseline clipped to gate * epsilon
  double baseline_prior_s = 0.25;  ///< weight of the prior b = 0: samples at 0.1 rad/s [s]
  /// Fraction of its weight with which a sample adapts b while the CUSUM is positive (S > 0:
  /// the recent samples ran above cusum_drift * epsilon on balance), in [0, 1]; 1: every sample
  /// below epsilon adapts b alike (the rule before 2026-12-13), 0: b is frozen while S > 0.
  double baseline_cusum_weight = 0.35;
  /// On a detection b returns to its value where the detected deviation began (the CUSUM's
  /// last zero crossing, before that sample adapted b): the samples of the contact's rising
  /// ramp that stayed below epsilon do not leave part of the step in b through the hold and
  /// the rearm. Free motion without a detection is unchanged. false: b keeps them.
  bool baseline_rollback = true;
  /// Once the model's |w| passes zeta the gate also waits, at most this long, for the measured
  /// |w| to pass it, and then stays open while the model's |w| > zeta (a contact that slows the
  /// segment is still tested): where the plant lags the command (the start of the motion, a
  /// reversal) the sensed ISA of a barely moving segment is not tested; a segment that does not
  /// follow its command at all is, after the wait [s]. 0: the model's |w| alone (IV.15).
  double gate_wait_s = 0.25;
  double cusum_drift = 0.7;        ///< k of the CUSUM on mu_b / epsilon (< 1)
  double cusum_limit = 5.0;        ///< h of the CUSUM [samples x ratio]; 0: off (IV.17 only)
  TrackerErrorModel tracker;

  bool is_valid(std::string* why) const;
  /// The gate actually used: zeta, or the IV.15 bound when zeta = 0.
  double zeta_used() const;
  /// IV.15 bound for this filter and tracker: alpha * eps_s * f_s * g.
  double zeta_bound() const;
};

inline constexpr int kSmdHistory = 192;  ///< samples kept for contact location (1.5 s at 125 Hz)

/// One sample of the history that contact location (Algorithm 5) reads.
struct SmdHistorySample {
  double t = 0.0;                    ///< instant of the sample (window centre) [s]
  double theta = 0.0, delta = 0.0;   ///< commanded configuration [rad]
  double theta_dot = 0.0, delta_dot = 0.0;  ///< commanded rates [rad/s]
  Vec3 r_sensed = Vec3::Zero();      ///< r_bar - b: sensed ISA point, baseline removed [m]
  double epsilon = 0.0;              ///< threshold at that instant [m]
  double mu_b = 0.0;                 ///< tested deviation at that instant [m]
  bool enabled = false;              ///< |w| > zeta
};

/// What one update produced (for logs and plots).
struct SmdSample {
  bool valid = false;        ///< the filter window is full
  double t = 0.0;            ///< instant the values belong to (current time - lag) [s]
  bool enabled = false;      ///< the gate is open: model |w| > zeta (IV.15; SmdOptions::gate_wait_s)
  double omega = 0.0;        ///< model |w| [rad/s]
  double mu = 0.0;           ///< IV.14: |r(0) - r_bar| [m]
  double mu_b = 0.0;         ///< the same with the baseline removed [m]
  double epsilon = 0.0;      ///< threshold [m]
  Vec3 r_model = Vec3::Zero(), r_sensed = Vec3::Zero();
  bool above = false;        ///< F(t) of IV.16 (the tested deviation above epsilon, enabled)
  bool detected_now = false; ///< IV.17 reached at this sample
  double cusum = 0.0;        ///< S of the CUSUM after this sample
};

/// Everything the detector of one segment keeps; plain data, copyable.
struct SmdState {
  PoseRateState filter;
  double baseline_weight = 0.0;     ///< sum of forgotten |w|^2 weights (0: not started)
  Vec3 baseline = Vec3::Zero();     ///< b [m]
  int counter = 0;                  ///< c_t of Algorithm 4
  bool window_open = false;         ///< d_t of Algorithm 4
  double window_start = 0.0;        ///< t_c of IV.17: first sample above epsilon [s]
  long window_start_index = 0;      ///< history sample number of t_c
  bool detected = false;            ///< latched until rearm()
  double detect_time = 0.0;         ///< instant of detection: current time, lag included [s]
  double detect_sample_time = 0.0;  ///< instant of the sample that completed IV.17 [s]
  long samples = 0;                 ///< history samples written (monotonic)
  bool gate_open = false;           ///< the gate (IV.15 with SmdOptions::gate_wait_s)
  bool model_on = false;            ///< the model's |w| > zeta at the last sample
  double model_on_since = 0.0;      ///< window-centre instant it last passed zeta [s]
  double cusum = 0.0;               ///< S of the CUSUM
  long cusum_start_index = 0;       ///< history sample where S last left 0
  Vec3 baseline_onset = Vec3::Zero();  ///< b when S last left 0 (baseline_rollback)
  std::array<SmdHistorySample, kSmdHistory> history{};
};

/// SMD and Algorithm 4 for one segment of length L.
class SegmentSmd {
 public:
  using Options = SmdOptions;
  using State = SmdState;

  /// Throws InputError when options are invalid or length is not positive.
  SegmentSmd(double length, const Options& options);

  /// One tracker sample at time t [s]: X_BG measured (IV.12-IV.13), the commanded (theta,
  /// delta) [rad] and their rates [rad/s] at t. Returns the SMD of the window centre. No
  /// allocation.
  const SmdSample& update(double t, const Pose& X_BG, double theta, double delta,
                          double theta_dot, double delta_dot);

  /// Clears a latched detection and the CUSUM (the window and baseline stay; b was frozen
  /// from the detection on).
  void rearm();
  void reset();

  const Options& options() const { return options_; }
  const State& state() const { return state_; }
  void set_state(const State& s);
  const SmdSample& last() const { return out_; }
  double length() const { return length_; }
  /// History sample number k (k < state().samples, at most kSmdHistory old).
  const SmdHistorySample& history(long k) const {
    return state_.history[static_cast<size_t>(k % kSmdHistory)];
  }

 private:
  double threshold(const Vec3& p, const Vec3& v, const Vec3& w, const Vec3& r) const;

  double length_;
  Options options_;
  State state_;
  PoseRate rate_;
  SmdSample out_;
  double zeta_ = 0.0;
};

}  // namespace tendril::sensing
