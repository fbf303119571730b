#pragma once
// Where on a segment the contact is (Bajo 2013, Algorithm 5), plus a continuous refinement.
//
// Discrete search (Algorithm 5): for each guessed contact disk j = 0 ... N (sigma_j = j L / N,
// d0 the base disk = no contact, dN the end disk) a contact model with the contact made at
// (theta_c, delta_c) predicts the ISA point r_j(t) of the end disk relative to the base disk for
// every window sample; the mean SMD  mu_j = mean_t |r_j(t) - r_bar(t)|  is the table entry of
// Tables IV.1-IV.3 and the smallest marks the disk.
//
// Contact models (ContactFrame):
//   kBase  (the reference's assumption A2, II.26-II.37): the contact frame C is fixed in the
//          segment's base frame B, the arc [0, sigma] keeps its shape at contact and the
//          remainder bends by Theta = theta_sigma - theta in the commanded plane delta.
//   kWorld: the contact point P is fixed in the tracker (world) frame M, where the
//          obstacle is, at P = X_MB(t_c) p_arc(sigma; theta_c, delta_c). Each sample carries the
//          measured base pose X_MB(t) and its twist (v_B, w_B in M); the point in B is
//          q(t) = R_MB^T (P - p_MB), q' = -R_MB^T (w_B x (P - p_MB) + v_B). The proximal arc
//          [0, sigma] is the constant-curvature arc from B whose chord points at q (a circular
//          arc of bend b in plane delta has its chord at b/2 from the base tangent, II.2):
//            delta_p = atan2(-q_y, q_x),  beta_p = 2 atan2(rho, q_z),  rho = |(q_x, q_y)|,
//          the length mismatch |q| vs the chord is sliding along the body. The remainder
//          [sigma, L] takes the bend the actuation leaves (II.4: a secondary backbone at angle
//          phi changes length by r sum_i beta_i cos(delta_i + phi) over the arcs i, in disk
//          frames without twist): the bend vectors u = beta (cos delta, sin delta) add up,
//          u_r = u_cmd - u_p. The end disk twist relative to B composes the two arcs' twists
//          (II.31-II.37 in the rotated frame C). With a base at rest and delta = delta_c this is
//          A2; it differs when the base moves (a contact on segment 2 or 3, whose proximal
//          segments keep moving and yield) because the obstacle does not move with the base.
//   kNormal: the rod blocks the point only along the push direction n (the body point's
//          velocity at contact without its tangential part); along the rod and the body the
//          point moves as the free model's point at sigma (measured base, commanded arc):
//          P(t) = P_f(t) - n n.(P_f(t) - P(t_c)). Between kWorld (base moving into the rod) and
//          A2 (base moving along it).
//   kElastic: the point is held in M as in kWorld, but the touched segment's proximal part is
//          not a rigid arc: it bends under the contact force. Elastic beam (uniform EI, small
//          increments from the contact shape, Delta u the bend-vector increment): the
//          actuation's moment is uniform along the segment, the contact force F at sigma adds
//          (p(sigma) - p(s)) x F on [0, sigma] only, so the curvature increment is
//          Delta k(s) = Delta k_d + a (sigma - s) on [0, sigma] and Delta k_d on [sigma, L]. The
//          backbones fix the total bend (II.4): L Delta k_d + a sigma^2 / 2 = Delta u_cmd; the
//          rod holds the point: the deflection of sigma, q_perp = Delta k_d sigma^2 / 2
//          + a sigma^3 / 3, is what the base motion imposes. With u_a = 2 q_perp / sigma (the
//          bend of the chord arc through q) the remainder's bend vector is
//            u_r = (L - sigma) Delta k_d = (L - sigma) / (L - 3 sigma / 4) (u - 3/4 u_a),
//          u_p = u - u_r the proximal part's; evaluated with the exact chord arc u_a of kWorld
//          (it is continuous at t_c: u_a = sigma/L u_c gives u_r = (L - sigma)/L u_c). The frame
//          at sigma has its origin at q and the orientation of the arc of bend u_p; the
//          remainder is the arc u_r from there. With the base at rest the end disk moves as
//          A2's with its pivot at sigma' = L - (L - sigma/2)(L - sigma)/(L - 3 sigma/4) < sigma
//          (0.8 sigma at sigma = L/2): the reason A2 puts segment 1's contacts a disk proximal.
//   kAuto (default): kBase and kElastic are both searched and the model whose best disk has the
//          smaller mean SMD is kept (same number of parameters, so the residual decides). On
//          the plant a contact on segment 2 follows kElastic (segment 1 yields and turns the
//          base while the rod holds the point), one on segment 1 (base at rest) kElastic or A2
//          (they differ by the pivot), one on segment 3 A2 more often (neither fits well).
// Continuous refinement: successive parabolic interpolation of the mean squared SMD J(sigma)
// from the discrete minimum and its neighbours, at most refine_steps evaluations of J, each
// clamped to the bracket of the discrete minimum. Uncertainty: Gauss-Newton,
// var(sigma) = s^2 / sum_t |dr/dsigma|^2 with sum_t |dr/dsigma|^2 = n J''/2 (J'' the curvature
// of the last parabola) and s^2 = n J_min / (3 n - 1), inflated by the number of correlated
// samples (the filter window): the residuals of neighbouring samples share most of their
// tracker noise.

#include <array>
#include <span>
#include <string>
#include <string_view>

#include "tendril/math/types.hpp"
#include "tendril/sensing/pose_rate.hpp"
#include "tendril/sensing/smd.hpp"

namespace tendril::sensing {

inline constexpr int kMaxContactDisks = 33;  ///< guessed disks d0 ... d32
inline constexpr int kMaxContactOnsets = 16;  ///< candidate contact instants of the joint search

/// Where the contact point stays fixed (see above).
enum class ContactFrame {
  kWorld,  ///< in the tracker frame: the obstacle does not move (needs base poses)
  kBase,   ///< in the segment's base frame (assumption A2, the reference's Algorithm 5)
  kNormal, ///< in M along the push direction only, moving with the free body otherwise (sliding)
  kAuto,   ///< kBase and kElastic both searched; the one with the smaller minimum mean SMD wins
  kElastic,  ///< held in M, the proximal part bends under the contact force (elastic beam)
};

/// "world", "base", "normal", "elastic", "auto".
const char* contact_frame_name(ContactFrame f);
/// The contact model named `name` ("auto", "base", "world", "normal", "elastic"); false for any
/// other name.
bool contact_frame_from_name(std::string_view name, ContactFrame& out);

struct ContactLocationOptions {
  int intervals = 0;          ///< N: guessed disks L/N apart; 0 = the segment's disks - 1
  bool refine = true;         ///< continuous sigma refinement
  double window_s = 0.5;      ///< estimation window from the start of the detection window [s]
  int skip_samples = 0;       ///< extra samples skipped after the filter transient
  int min_samples = 8;        ///< fewer usable samples: no estimate
  int correlated_samples = 63;  ///< samples sharing noise (the filter window), for the uncertainty
  ContactFrame frame = ContactFrame::kAuto;  ///< contact model
  int refine_steps = 3;       ///< at most this many parabolic steps of the refinement
  /// The contact instant searched with the disk (estimate_contact_location_and_instant, used
  /// by CollisionDetector): candidates every onset_step_s up to onset_search_s before and
  /// onset_search_after_s after the detector's assumed instant [s]; both 0: the assumed instant
  /// only (the reference's Algorithm 5, the default: no gain measured on the plant,
  /// docs/collision-experiments.md).
  double onset_search_s = 0.0;
  double onset_search_after_s = 0.0;
  double onset_step_s = 0.1;  ///< spacing of the candidate instants [s]
  int onset_stride = 8;       ///< the instant's search uses every onset_stride-th window sample
  /// d0 (the free segment) stays in the table but is not a candidate for the estimate: the
  /// caller already knows the segment is in contact (CollisionDetector runs Algorithm 5 only on
  /// segments classified kContact). false: the reference's Algorithm 5, d0 included.
  bool exclude_free = false;
  bool is_valid(std::string* why) const;
};

/// One sample of the estimation window: the command, the sensed ISA point and the measured
/// base disk pose with its twist (window centre of the same filter; identity and zero twist:
/// a base at rest in M, for which kWorld is A2 with the bend-vector remainder).
struct ContactSample {
  double theta = 0.0, delta = 0.0;          ///< commanded configuration [rad]
  double theta_dot = 0.0, delta_dot = 0.0;  ///< commanded rates [rad/s]
  Vec3 r_sensed = Vec3::Zero();             ///< sensed ISA point (baseline removed) [m], in B
  Mat3 R_MB = Mat3::Identity();             ///< base disk orientation in the tracker frame M
  Vec3 p_MB = Vec3::Zero();                 ///< base disk origin in M [m]
  Vec3 v_MB = Vec3::Zero();                 ///< velocity of the base origin, in M [m/s]
  Vec3 w_MB = Vec3::Zero();                 ///< angular velocity of the base, in M [rad/s]
};

struct ContactEstimate {
  bool valid = false;
  int disk = 0;               ///< index of the guessed disk with the smallest mean SMD
  double sigma_disk = 0.0;    ///< its arc length [m]
  double sigma = 0.0;         ///< refined arc length [m] (= sigma_disk without refinement)
  double sigma_std = 0.0;     ///< 1-sigma uncertainty of sigma [m]
  double mean_smd_min = 0.0;  ///< mean SMD at sigma [m]
  int num_disks = 0;          ///< N + 1
  ContactFrame frame = ContactFrame::kAuto;  ///< the contact model of the table (kAuto resolved)
  int samples = 0;            ///< samples used
  int onset = 0;              ///< candidate contact instant chosen (index into the candidates; 0: the first)
  double onset_mean_smd = 0.0;  ///< its smallest mean SMD on the strided window of the instant's search [m]
  /// sigma, sigma_std, disk and sigma_disk are the load cells' (CollisionDetector with
  /// CollisionOptions::force_location); the table (mean_smd) stays Algorithm 5's.
  bool from_forces = false;
  std::array<double, kMaxContactDisks> mean_smd{};  ///< mean SMD per guessed disk [m]
};

/// The measured base-disk pose X_MB of one segment through the SMD's filter (same window, same
/// samples, so entry i belongs to the same window centre as SegmentSmd::history(i)): the window
/// mean of the pose (rotation: exponential-coordinate mean) and the Savitzky-Golay twist, kept
/// for the last kSmdHistory SMD samples. No allocation after construction.
class BasePoseHistory {
 public:
  /// The options must be valid (SmdOptions::filter).
  explicit BasePoseHistory(const PoseRateOptions& filter);
  /// One tracker sample of the base pose; `index` is the SMD history index this sample wrote
  /// (-1: the SMD wrote none).
  void update(const Pose& X_MB, long index);
  void reset();
  /// Writes R_MB, p_MB, v_MB, w_MB of `s` for SMD history sample `index` (left unchanged when
  /// it is not held or the base filter was not full then). True when written.
  bool fill(long index, ContactSample& s) const;

 private:
  struct Entry {
    long index = -1;
    Mat3 R = Mat3::Identity();
    Vec3 p = Vec3::Zero(), v = Vec3::Zero(), w = Vec3::Zero();
  };
  PoseRateFilter filter_;
  std::array<Entry, kSmdHistory> ring_{};
};

/// Algorithm 5 and the refinement on one segment of length L [m] with N intervals; `at_contact`
/// is the sample of the contact instant (its theta, delta = (theta_c, delta_c) [rad] and, for
/// kWorld, its base pose X_MB(t_c)); window holds the samples to use (options.skip_samples and
/// window_s are applied by the caller that builds it). Writes `out`. No allocation.
void estimate_contact_location(double L, int intervals, const ContactSample& at_contact,
                               std::span<const ContactSample> window,
                               const ContactLocationOptions& options, ContactEstimate& out);

/// Algorithm 5 with the contact instant unknown among `onsets` (candidate contact samples, as
/// `at_contact` above; onsets[0] the detector's assumed instant). Stage 1: for every candidate,
/// the discrete search over the disks (both models for kAuto; d0, the free segment, does not
/// depend on the instant) on every options.onset_stride-th sample of the window; the candidate
/// with the smallest mean SMD is kept (out.onset). Stage 2: estimate_contact_location at it
/// (the whole window, the table and the refinement). One candidate: estimate_contact_location.
/// The window must hold samples after every candidate's filter transient. No allocation.
void estimate_contact_location_and_instant(double L, int intervals, std::span<const ContactSample> onsets,
                                           std::span<const ContactSample> window,
                                           const ContactLocationOptions& options, ContactEstimate& out);

/// The same with the contact at (theta_c, delta_c) and the base at rest at the identity at t_c.
void estimate_contact_location(double L, int intervals, double theta_c, double delta_c,
                               std::span<const ContactSample> window,
                               const ContactLocationOptions& options, ContactEstimate& out);

/// ISA point (IV.9) of the end disk relative to the base, in B, that the contact model predicts
/// for sample s with the contact at sigma [m] made at `at_contact` (sigma = 0: the free segment).
/// For tests and tools; the estimator evaluates the same model. With the pointers set, also the
/// model's end-disk pose X_BG and twist (v: velocity of the end-disk origin, w: angular
/// velocity, both relative to B, in B).
Vec3 contact_model_isa(double L, double sigma, const ContactSample& at_contact,
                       const ContactSample& s, ContactFrame frame, Pose* X_BG = nullptr,
                       Vec3* v = nullptr, Vec3* w = nullptr);

}  // namespace tendril::sensing
