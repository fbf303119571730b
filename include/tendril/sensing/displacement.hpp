#pragma once
// End-disk displacement drift: a tracker test for a contact on a slowly moving segment (not in
// the reference; docs/sensing.md, "Slow contacts: the displacement test").
//
// The SMD (smd.hpp) compares screw axes; while a segment moves slowly its screw axis is
// ill-defined and the threshold grows as 1/|w|, so a contact that presses a slowly moving
// segment can stay under it. This test needs no motion. With p_BG the end disk's position in its
// base disk frame from the tracker and p_BG,model the model's at the commanded (theta, delta),
//   e(t) = mean over the last `average` samples of (p_BG - p_BG,model),
//   d(t) = |e(t) - e(t - window_s)|,
// the change of the deviation over the window: the tracker's smooth bias and the model's steady
// error cancel, a blocked point of the segment does not. d is tested only where the model's end
// disk moved less than max_travel during the window (in faster motion the model's own error
// changes more, and the SMD sees the contact); d > threshold for window_q consecutive samples
// is a detection, latched until rearm(). The threshold is at least jitter_gain times the RMS of
// d's per-axis noise from the tracker's white jitter (jitter_position, jitter_angle per sensor,
// 3-D RMS): sigma_d = sqrt(2/3 (j_p^2 + (j_a L)^2)) sqrt(2 / average), the relative pose of two
// sensors averaged over `average` samples, twice. With the default tracker (0.3 mm, 0.1 deg) that
// is 0.065 mm, and 7.5 sigma_d = 0.49 mm is under the 0.5 mm floor; with 1.4 mm / 0.5 deg of white
// jitter it is 2.3 mm.

#include <string>
#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::sensing {

struct DisplacementOptions {
  double threshold = 0.5e-3;  ///< [m] on d
  double window_s = 0.75;     ///< [s] the span of the change
  int average = 31;           ///< samples averaged into e (the tracker's jitter)
  double max_travel = 4e-3;   ///< [m] the model's end-disk travel in the window above which d is not tested
  int window_q = 12;          ///< consecutive samples above threshold
  double rate_hz = 125.0;     ///< tracker rate: sizes the window's ring
  double jitter_position = 0.0;  ///< the tracker's white position noise per sensor, 3-D RMS [m]
  double jitter_angle = 0.0;     ///< its white angular noise per sensor, 3-D RMS [rad]
  double jitter_gain = 7.5;      ///< the threshold is at least this many sigma_d of that noise
  bool is_valid(std::string* why) const;
  /// max(threshold, jitter_gain sigma_d) for a segment of this length [m].
  double effective_threshold(double length) const;
};

struct DisplacementSample {
  double t = 0.0;
  double d = 0.0;       ///< |e(t) - e(t - window_s)| [m] (0 until the window is full)
  double travel = 0.0;  ///< the model's end-disk travel over the window [m]
  bool tested = false;  ///< the window is full and travel < max_travel
  bool above = false;
  bool detected_now = false;
};

/// Plain data: the rings of raw deviations and of the averaged deviation and model position.
struct DisplacementState {
  std::vector<Vec3> raw;                 ///< ring of p_BG - p_BG,model (average entries)
  std::vector<Vec3> mean, model;         ///< rings of e and p_BG,model (window entries)
  Vec3 raw_sum = Vec3::Zero();
  long samples = 0;
  int counter = 0;                       ///< consecutive samples above the threshold
  bool detected = false;                 ///< latched until rearm()
  double detect_time = 0.0;
  DisplacementSample last;
};

class DisplacementDrift {
 public:
  using Options = DisplacementOptions;
  using State = DisplacementState;

  /// length: the segment's length [m]. Throws InputError for invalid options.
  DisplacementDrift(double length, const Options& options);

  /// One tracker sample at t: X_BG the end disk in its base disk frame (tracker), the commanded
  /// theta, delta. No allocation.
  const DisplacementSample& update(double t, const Pose& X_BG, double theta, double delta);

  void rearm();
  void reset();
  const Options& options() const { return options_; }
  const State& state() const { return state_; }
  /// The threshold d is tested against (Options::effective_threshold) [m].
  double threshold() const { return threshold_; }

 private:
  double length_;
  double threshold_ = 0.0;
  Options options_;
  int window_ = 1;  // ring entries spanning window_s
  State state_;
};

}  // namespace tendril::sensing
