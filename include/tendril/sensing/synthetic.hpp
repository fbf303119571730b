#pragma once
// Synthetic tracker data from the kinematics model, for tests, benchmarks and demonstrations
// of the detectors before (or beside) the plant: poses of the base sensor and of every end
// disk from kinematics::forward_kinematics along a quintic rest-to-rest command, with contacts
// imposed by kinematics::set_contact (assumption A2), read through an EM tracker model
//   y = T_bias(x) T_true T_noise    (reference/plant-model.md 3.1)
// with a smooth bias field of the sensor position x (a sum of plane waves, fixed by a seed:
// one "installation") and white Gaussian jitter. Allocates; not for a control tick.

#include <cstdint>
#include <random>
#include <span>
#include <vector>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::sensing {

struct SyntheticTrackerOptions {
  double jitter_position = 0.3e-3;               ///< 3D RMS white noise [m]
  double jitter_angle = 0.1 * 0.017453292519943295;   ///< 3D RMS [rad]
  double bias_position = 1.37e-3;                ///< 3D RMS of the bias over space [m]
  double bias_angle = 0.49 * 0.017453292519943295;    ///< [rad]
  double wavelength_min = 0.10, wavelength_max = 0.30;  ///< spatial scale of the bias [m]
  int bias_waves = 4;                            ///< plane waves per axis
  std::uint64_t seed = 1;                        ///< noise sequence
  std::uint64_t field_seed = 7;                  ///< bias field ("installation")
};

/// An EM tracker: smooth position-dependent bias plus white jitter.
class SyntheticTracker {
 public:
  explicit SyntheticTracker(const SyntheticTrackerOptions& options);
  /// A reading of a sensor whose true pose is X (bias at X.p, then jitter).
  Pose measure(const Pose& X);
  /// The bias alone at a point: translation [m] and rotation vector [rad].
  void bias(const Vec3& x, Vec3& dp, Vec3& dphi) const;

 private:
  struct Wave {
    Vec3 k;        // wave vector [rad/m]
    double phase;  // [rad]
    Vec3 amp_p, amp_r;
  };
  SyntheticTrackerOptions options_;
  std::vector<Wave> waves_;
  std::mt19937_64 rng_;
};

/// A contact imposed on the model at an instant: segment index (chain order) and arc length.
struct SyntheticContact {
  int segment = 0;
  double time = 0.0;   ///< [s]
  double sigma = 0.0;  ///< [m]
};

/// A recorded run: per sample the time, command and sensor readings.
struct SyntheticRun {
  double rate_hz = 125.0;
  std::vector<double> t;
  std::vector<VecX> psi, psi_dot;       ///< commanded
  std::vector<std::vector<Pose>> base;  ///< per sample, per segment: base-disk reading X_MB
  std::vector<std::vector<Pose>> end;   ///< per sample, per segment: end-disk reading X_MG
  /// Per segment: the contact's true configuration at contact (theta_c, delta_c), if any.
  std::vector<double> theta_c, delta_c;
};

/// Samples a quintic from psi_start to psi_end (duration T [s], starting after `rest_before`
/// seconds, followed by `rest_after`) at rate_hz, with the contacts applied from their times
/// on, read by `tracker` (nullptr: exact poses). The base sensor sits at the first segment's
/// base; segment k's base reading is segment k-1's end reading (segments must be adjacent).
SyntheticRun synthetic_run(const model::Robot& robot, const VecX& psi_start, const VecX& psi_end,
                           double T, double rate_hz, std::span<const SyntheticContact> contacts,
                           SyntheticTracker* tracker, double rest_before = 0.5,
                           double rest_after = 0.5);

/// The Ch. IV trajectory of bajo3seg: [72, 0, 72, 0, 72, 45] deg to [45, 45, 45, -45, 45, 45]
/// deg (only for robots with 3 segments and 6 Psi coordinates).
void chapter4_trajectory(VecX& psi_start, VecX& psi_end);

}  // namespace tendril::sensing
