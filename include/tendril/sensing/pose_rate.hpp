#pragma once
// Velocity of a tracked relative pose from 125 Hz electromagnetic tracker samples.
//
// Filter: a Savitzky-Golay estimate over a centred window of N (odd) samples. For a symmetric
// window the slope of the quadratic least-squares fit at the centre equals that of the linear
// fit, so the derivative is the least-squares slope over the window and the value the window
// mean. Both are kept as running sums: one update is O(1) whatever N.
//   - Position p_BG: slope of the N samples.
//   - Rotation R_BG: exponential coordinates phi in a local chart R = exp(phi) R_ref (R_ref is
//     re-anchored when |phi| grows past 0.25 rad); w = J_l(phi_c) phi_dot with J_l the left
//     Jacobian of SO(3), exact to first order in the window's curvature.
// Lag: the estimate belongs to the centre sample, (N - 1)/2 samples old (96 ms for N = 25 at
// 125 Hz). It has zero phase there; callers compare it with the model at the same delayed
// instant, which is why every sample carries a payload (time, command) returned with the
// centre. Noise gain of the slope: sqrt(12 / (N (N^2 - 1))) / dt per axis (0.0277/dt for
// N = 25, against sqrt(2)/dt for a two-point difference); of the mean: 1/sqrt(N).

#include <array>
#include <string>

#include "tendril/math/types.hpp"

namespace tendril::sensing {

inline constexpr int kMaxRateWindow = 63;  ///< largest window, samples (0.5 s at 125 Hz)
inline constexpr int kRatePayload = 5;     ///< doubles of payload carried with each sample

struct PoseRateOptions {
  int window = 63;         ///< N, odd, 3 ... kMaxRateWindow
  double rate_hz = 125.0;  ///< sample rate f_s [Hz]

  /// False (with the reason) when a field is out of range.
  bool is_valid(std::string* why) const;
  int lag_samples() const { return (window - 1) / 2; }
  double lag_s() const { return lag_samples() / rate_hz; }
  /// Per-axis noise gain of the slope, in units of 1/dt: sqrt(12 / (N (N^2 - 1))).
  double slope_gain() const;
};

/// Everything the filter keeps between samples; plain data, copyable.
struct PoseRateState {
  int count = 0;          ///< samples held (<= window)
  int oldest = 0;         ///< ring index of the oldest sample
  int since_refresh = 0;  ///< updates since the running sums were recomputed from the ring
  Mat3 R_ref = Mat3::Identity();
  std::array<Vec3, kMaxRateWindow> p{};
  std::array<Vec3, kMaxRateWindow> phi{};
  std::array<std::array<double, kRatePayload>, kMaxRateWindow> payload{};
  Vec3 s0_p = Vec3::Zero(), s1_p = Vec3::Zero();      ///< sum x_j, sum j x_j (positions)
  Vec3 s0_phi = Vec3::Zero(), s1_phi = Vec3::Zero();  ///< the same for phi
};

/// The estimate at the centre of a full window.
struct PoseRate {
  bool valid = false;      ///< false until the window is full
  Vec3 p = Vec3::Zero();   ///< smoothed p_BG [m], in B
  Vec3 v = Vec3::Zero();   ///< velocity of G's origin [m/s], in B
  Vec3 w = Vec3::Zero();   ///< angular velocity of G relative to B [rad/s], in B
  std::array<double, kRatePayload> payload{};  ///< payload of the centre sample
};

/// Adds one sample X_BG (relative pose of end disk G in base disk B) with its payload to
/// `state`; writes the estimate at the window centre to `out` (valid once N samples are held).
/// The options must be valid. No allocation.
void pose_rate_update(const PoseRateOptions& options, PoseRateState& state, const Pose& X_BG,
                      const std::array<double, kRatePayload>& payload, PoseRate& out);

/// The same filter as an object owning its state.
class PoseRateFilter {
 public:
  using Options = PoseRateOptions;
  using State = PoseRateState;

  /// Throws InputError naming the field when options are invalid.
  explicit PoseRateFilter(const Options& options);

  /// Adds one sample X_BG (relative pose of end disk G in base disk B) with its payload; returns
  /// the estimate at the window centre in `out` (valid once N samples are held). No allocation.
  const PoseRate& update(const Pose& X_BG, const std::array<double, kRatePayload>& payload);

  void reset();
  const Options& options() const { return options_; }
  const State& state() const { return state_; }
  void set_state(const State& s) { state_ = s; }
  const PoseRate& last() const { return out_; }

 private:
  Options options_;
  State state_;
  PoseRate out_;
};

/// Left Jacobian of SO(3): d/dt exp(phi) = [J_l(phi) phi_dot]x exp(phi). Accurate near 0.
Mat3 so3_left_jacobian(const Vec3& phi);

}  // namespace tendril::sensing
