#pragma once
// Where on a segment the contact is, from the load cells (intrinsic force sensing): a second
// contact-location estimate beside Algorithm 5 (contact_location.hpp), which reads the tracker.
// Not in the reference's Ch. IV; it is built from the configuration-space stiffness of its
// Ch. V (V.35-V.44, statics::configuration_stiffness). Derivation (docs/sensing.md, Contact
// location from the load cells):
//
// A point force F (robot base frame {0}) at arc length sigma of segment k adds J_c(sigma)^T F to
// the generalised forces, J_c = dp(sigma)/dPsi (3 x n) the constant-curvature point Jacobian.
// The backbone actuators hold their positions and their lines are elastic, so the robot yields
// by dPsi = K_psi^+ J_c^T F (K_psi = H_psi - sum_a tau_a d2q_a/dPsi2 + J_joint^T K_a J_joint,
// the locked-actuator stiffness), and the lines' forces change by d tau = -K_a J_joint dPsi. The
// joint force deviation rho = J_joint^T (tau_model - tau_r) (jfd.hpp, IV.2 before the norm)
// therefore changes by
//   d rho = G J_c(sigma)^T F,   G = (J_joint^T K_a J_joint) K_psi^+.                  (1)
// With rigid lines G = I (the statics balance alone); with the plant's lines G differs from I
// and from segment to segment, and leaving it out puts segment 2's contacts 8-10 mm distal
// (docs/collision-experiments.md).
//
// Estimate: d rho is the change of rho from before_s before the contact instant to the first
// instant after it where |d rho| reaches change_level (each the mean over average_s), G and
// J_c at the command of the later instant. For every candidate sigma on segment k the force is
// the least-squares fit of (1) (3 unknowns, n equations) and the residual r(sigma) = |d rho -
// G J_c^T F|; the smallest of `grid` candidates is refined by golden section. sigma_std is the
// Gauss-Newton uncertainty from the curvature of r^2 at the minimum and s^2 = r^2 / (n - 4),
// at least (model_error |d rho|)^2.
// The location is observable when the point moves with at least 4 coordinates (F and sigma:
// 4 unknowns): on bajo3seg segments 2 and 3, not segment 1 (its two coordinates fit any sigma).
//
// Usage: CollisionDetector feeds update() with every load-cell sample that has the command's
// configuration and calls estimate() where it runs Algorithm 5 (CollisionOptions::force_location).

#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "tendril/kinematics/chain.hpp"
#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/statics/workspace.hpp"

namespace tendril::sensing {

struct ForceLocationOptions {
  /// Keep the load cells' history (fed with the command's configuration) for `locate` and
  /// `identify`; false: neither.
  bool enabled = true;
  /// Locate from the load cells on the segments where it is observable; the estimate then
  /// replaces Algorithm 5's sigma.
  bool locate = true;
  double before_s = 0.05;   ///< the reference sample this long before the contact instant [s]
  /// The change is read at the first sample, at least after_s after the contact instant, where
  /// |d rho| reaches change_level (else at the latest sample), with the command of that
  /// instant. (1) is linear about the command: as the command moves on past a held contact the
  /// robot departs from it, and a late reading is placed distally; an early one of a slowly
  /// loaded contact is mostly drift. change_level = 0: read at after_s (0: the latest sample).
  double after_s = 0.1;
  double change_level = 0.008;  ///< [N m]
  /// Also read at the latest sample and keep the reading whose fit explains more of its change.
  bool compare_latest = true;
  double average_s = 0.025; ///< both ends of the change are means over this span [s]
  int grid = 48;            ///< candidate arc lengths per segment before the refinement
  /// No estimate when the fit of (1) explains less than this fraction of |d rho|^2.
  double min_explained = 0.5;
  /// Relative error of (1) in |d rho| (the model's, beside the fit's residual): the floor of
  /// the uncertainty's s, so that a fit that is exact for every sigma (a straight segment's
  /// delta moves nothing) reads as unlocated rather than as certain.
  double model_error = 0.01;
  double max_std_fraction = 0.25;  ///< no estimate when sigma_std exceeds this fraction of L
  /// Which segment (CollisionDetector, docs/sensing.md "Which segment touches, from the load
  /// cells"): a contact classified on segment k is placed on a more distal segment j not yet in
  /// collision when j's fit is valid, its sigma at least one disk interval from j's base
  /// (closer, the point is the end disk of the segment before), and its residual
  /// |d rho - G J_c^T F| at most identify_ratio of that of every observable segment from k to
  /// j - 1. Segment 1 of bajo3seg is not observable: a contact detected there can move to
  /// segment 3 past segment 2's fit, not to segment 2. A light contact on a distal segment
  /// deflects the proximal ones more than its own (its lever arm), so their detectors fire
  /// first or alone.
  bool identify = true;
  double identify_ratio = 0.5;
  double history_s = 2.0;   ///< samples kept [s] (the contact instant must be within them)
  double rate_hz = 200.0;   ///< load-cell rate the history is sized for [Hz]
  bool is_valid(std::string* why) const;
};

struct ForceContactEstimate {
  bool valid = false;
  int segment = -1;
  double sigma = 0.0;       ///< [m]
  double sigma_std = 0.0;   ///< [m]
  Vec3 force = Vec3::Zero();  ///< fitted contact force in {0} [N] (its sign follows the fit)
  double explained = 0.0;   ///< 1 - r^2 / |d rho|^2 at sigma
  double change = 0.0;      ///< |d rho| [N m]
  double t_before = 0.0, t_after = 0.0;  ///< the instants of the change [s]
};

class ForceLocator {
 public:
  using Options = ForceLocationOptions;

  /// Throws InputError when options are invalid.
  ForceLocator(const model::Robot& robot, const Options& options);

  /// One load-cell sample: its instant, the commanded Psi (n) and the JFD's rho (n). No allocation.
  void update(double t, const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& rho);
  /// True when a contact on segment k (chain order) is observable: at least 4 coordinates move
  /// its points.
  bool observable(int k) const;
  /// The estimate for a contact on segment k made at t_contact, from the samples so far. False
  /// (out.valid false) when it is not observable, the history does not reach back, or the fit
  /// explains too little. No allocation.
  bool estimate(int k, double t_contact, ForceContactEstimate& out);
  /// d rho of (1) for a force F ({0}) at sigma on segment k, at psi: for tests and tools.
  VecX predicted_change(int k, double sigma, const Vec3& F, const Eigen::Ref<const VecX>& psi);
  void reset();
  const Options& options() const { return options_; }
  int samples() const { return count_; }

 private:
  struct Sample {
    double t = 0.0;
    VecX psi, rho;
  };
  void prepare(int k, const Eigen::Ref<const VecX>& psi);  // G, base frame and its Jacobian
  double fit(int k, double sigma, Vec3& F);                // r^2 at sigma
  /// d rho = the mean at t_read - tmp_b_ (the reference mean), fitted at the reading's command.
  bool locate_at(int k, double t_ref, double t_read, ForceContactEstimate& out);
  /// Mean rho of the samples in [t0, t1]; *psi_last: the command of the latest of them.
  bool mean_over(double t0, double t1, VecX& out, const VecX** psi_last = nullptr) const;

  const model::Robot* robot_;
  Options options_;
  std::vector<int> stage_, psi_offset_, moving_;  // per segment; moving_: coordinates moving it
  std::vector<Sample> ring_;
  int head_ = 0, count_ = 0;
  kinematics::Workspace ws_;
  statics::StaticsWorkspace sws_;
  Eigen::SelfAdjointEigenSolver<MatX> eig_;
  MatX G_, K_pinv_, JKJ_, Jc_;  // Jc_: 3 x n point Jacobian J_c(sigma)
  Eigen::Matrix<double, Eigen::Dynamic, 3> A_;
  VecX d_, tmp_a_, tmp_b_;  // d rho, the fit's residual, the reference mean before the contact
  VecX psi_;                // the configuration of the reading (prepare)
  Pose X_0B_;
  double length_ = 0.0;
};

}  // namespace tendril::sensing
