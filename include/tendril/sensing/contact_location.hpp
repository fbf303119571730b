#pragma once
// Where on a segment the contact is (Bajo 2013, Algorithm 5), plus a continuous refinement.
//
// Discrete search (Algorithm 5): for each guessed contact disk j = 0 ... N (sigma_j = j L / N,
// d0 the base disk = no contact, dN the end disk) the constrained model (II.26-II.37) with the
// contact made at (theta_c, delta_c) predicts the ISA point r_j(t) for the commanded motion of
// every window sample; the mean SMD  mu_j = mean_t |r_j(t) - r_bar(t)|  is the table entry of
// Tables IV.1-IV.3 and the smallest marks the disk.
// Continuous refinement: the mean squared SMD J(sigma) is interpolated by a parabola through
// the discrete minimum and its neighbours, then polished by one Newton step with central
// differences. Uncertainty: Gauss-Newton, var(sigma) = s^2 / sum_t |dr/dsigma|^2 with
// s^2 = n J_min / (3 n - 1), inflated by the number of correlated samples (the filter
// window): the residuals of neighbouring samples share most of their tracker noise.

#include <array>
#include <span>
#include <string>

#include "tendril/math/types.hpp"

namespace tendril::sensing {

inline constexpr int kMaxContactDisks = 33;  ///< guessed disks d0 ... d32

struct ContactLocationOptions {
  int intervals = 0;          ///< N: guessed disks L/N apart; 0 = the segment's disks - 1
  bool refine = true;         ///< continuous sigma refinement
  double window_s = 0.5;      ///< estimation window from the start of the detection window [s]
  int skip_samples = 0;       ///< extra samples skipped after the filter transient
  int min_samples = 8;        ///< fewer usable samples: no estimate
  int correlated_samples = 63;  ///< samples sharing noise (the filter window), for the uncertainty
  bool is_valid(std::string* why) const;
};

/// One sample of the estimation window: the command and the sensed ISA point.
struct ContactSample {
  double theta = 0.0, delta = 0.0;          ///< commanded configuration [rad]
  double theta_dot = 0.0, delta_dot = 0.0;  ///< commanded rates [rad/s]
  Vec3 r_sensed = Vec3::Zero();             ///< sensed ISA point (baseline removed) [m], in B
};

struct ContactEstimate {
  bool valid = false;
  int disk = 0;               ///< index of the guessed disk with the smallest mean SMD
  double sigma_disk = 0.0;    ///< its arc length [m]
  double sigma = 0.0;         ///< refined arc length [m] (= sigma_disk without refinement)
  double sigma_std = 0.0;     ///< 1-sigma uncertainty of sigma [m]
  double mean_smd_min = 0.0;  ///< mean SMD at sigma [m]
  int num_disks = 0;          ///< N + 1
  int samples = 0;            ///< samples used
  std::array<double, kMaxContactDisks> mean_smd{};  ///< mean SMD per guessed disk [m]
};

/// Algorithm 5 and the refinement on one segment of length L [m] with N intervals, contact
/// made at (theta_c, delta_c) [rad]; window holds the samples to use (options.skip_samples and
/// window_s are applied by the caller that builds it). Writes `out`. No allocation.
void estimate_contact_location(double L, int intervals, double theta_c, double delta_c,
                               std::span<const ContactSample> window,
                               const ContactLocationOptions& options, ContactEstimate& out);

}  // namespace tendril::sensing
