#pragma once
// Hybrid motion/force control of multi-backbone continuum robots (Bajo 2013, Ch. V, Fig. V.2)
// and the configuration-space motion/compliance split of VI.64-VI.65. Derivations and the
// corrections of the printed equations: docs/hybrid.md.
//
// Conventions: twists t = [v; w] and wrenches w = [f; m] in the robot base frame {0} at the tip
// (the last frame of the chain, the probe). The wrench is the one the ENVIRONMENT applies to
// the robot, as in the statics layer (V.30: J_joint^T tau + J_task^T w = grad U) and in the
// reference's shape-estimation experiments ("-0.1 N in x" when pressing along +x). With this
// sign the force branch V.8 reads Psi_dot_f = -K_psi^-1 J_task^T Omega_f w_des (docs/hybrid.md).
//
// One force-loop tick (HybridController::update):
//   w_e      = Omega_f (w_ref - w_sensed)                               (V.5, projected)
//   w_des    = K_fp w_e + K_fi int w_e dt                               (V.7)
//   Psi_dot  = J^+ Omega_m t_des  -  K_psi^-1 J^T Omega_f w_des          (V.6 + V.8 = V.9)
//   Psi      = Psi_prev + dt Psi_dot   (limits: integrate_rates)         (V.10)
//   tau_des  = (J_joint^T)^+ (grad U - J^T w_ff), w_ff -> Omega_f w_ref  (V.11)
//   q_des    = q(Psi) + K_a^-1 (tau_des + lambda)                        (V.12-V.13)
// Nothing allocates after construction.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include "tendril/control/motion.hpp"
#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/uncertainty_table.hpp"
#include "tendril/statics/wrench.hpp"

namespace tendril::control {

/// A 6 x k basis (k <= 6) with fixed maximum size: no heap.
using Basis6 = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, 6>;

enum class ContactType {
  kNone,    ///< no contact: full motion control (N empty, T = I)
  kPoint,   ///< frictionless point contact: force along the normal (n = 1)
  kLine,    ///< line contact: normal force and the moment that would lift the line (n = 2)
  kPlane,   ///< plane contact: normal force and both tilting moments (n = 3)
  kCustom,  ///< any wrench basis N given by the caller
};

/// "none", "point", "line", "plane", "custom".
const char* contact_type_name(ContactType type);

/// A contact by its wrench basis N (6 x n, the constraining wrenches) and twist basis T
/// (6 x (6 - n), the allowed motions), both in {0} at the tip; N^T T = 0 (V.1-V.2).
struct ContactDescription {
  ContactType type = ContactType::kNone;
  Basis6 N = Basis6(6, 0);
  Basis6 T = Basis6::Identity(6, 6);
  Vec3 normal = Vec3::UnitZ();   ///< unit contact normal (point, line, plane) in {0}
  Vec3 tangent = Vec3::UnitX();  ///< a unit tangent (the line direction of a line contact)
  int degree() const { return static_cast<int>(N.cols()); }  ///< n, degree of constraint
};

/// Frictionless point contact with unit normal n (V.2 with the bases in their intended roles:
/// the printed N and T of V.2 are swapped, see docs/hybrid.md): N = [n; 0], T spans the
/// tangent translations and all rotations. Throws InputError for a zero normal.
ContactDescription point_contact(const Vec3& normal);

/// Line contact along direction `line` (orthogonalised against the normal) on a surface with
/// normal n: N = [[n; 0], [0; n x l]]. Throws InputError for a zero or parallel pair.
ContactDescription line_contact(const Vec3& normal, const Vec3& line);

/// Plane (face) contact with normal n: N = [[n; 0], [0; t1], [0; t2]].
ContactDescription plane_contact(const Vec3& normal);

/// A contact from any wrench basis N (6 x n, n <= 6, full column rank); T is the orthogonal
/// complement. Throws InputError for a rank-deficient or non-finite basis.
ContactDescription custom_contact(const Eigen::Ref<const MatX>& N);

/// B (B^T B)^+ B^T for a 6 x k basis (V.3, VI.64 form): the orthogonal projector onto the
/// span of B. Singular values below tol times the largest are dropped. Result in Omega.
void projector(const Eigen::Ref<const Basis6>& B, Mat6& Omega, double tol = 1e-9);

/// Omega_f = N (N^T N)^-1 N^T (V.3) and Omega_m = T (T^T T)^-1 T^T = I - Omega_f (V.4).
void contact_projections(const ContactDescription& contact, Mat6& Omega_f, Mat6& Omega_m);

/// The a priori contact model of the wrench estimator (V.19-V.20) for a contact: force in the
/// plane of the normal and the tangent, no moment (point contacts; line and plane contacts
/// transmit moments and get no prior).
statics::ContactPrior contact_prior(const ContactDescription& contact);

/// Shifts a wrench [f; m] given about point a to point b (both in {0}): m_b = m_a + (a - b) x f.
Vec6 shift_wrench(const Eigen::Ref<const Vec6>& w_a, const Vec3& p_a, const Vec3& p_b);

/// Motion controller output t_des (III.18 form, proportional): [k_v (p_des - p); k_w e_R] plus a
/// feed-forward twist, e_R = orientation_error(R_des, R).
Vec6 pose_twist(const Pose& X_des, const Pose& X, double k_v, double k_w,
                const Eigen::Ref<const Vec6>& t_ff);

/// Configuration-space motion/compliance split (VI.64-VI.65): the columns of T (n x k) span the
/// position-controlled directions of Psi; Omega = T (T^T T)^+ T^T, Omega_bar = I - Omega.
class ConfigurationSplit {
 public:
  /// Throws InputError if T has not n rows or is not finite. Setup only (allocates).
  ConfigurationSplit(const model::Robot& robot, const Eigen::Ref<const MatX>& T);
  /// Selects coordinates by name ("insertion", "seg2.delta"): T = their unit columns (VI.66).
  static ConfigurationSplit from_names(const model::Robot& robot,
                                       const std::vector<std::string>& motion_coordinates);
  const MatX& Omega() const { return Omega_; }
  const MatX& Omega_bar() const { return Omega_bar_; }
  /// Psi_dot = Omega Psi_dot_m + Omega_bar Psi_dot_c (n each). No allocation.
  void merge(const Eigen::Ref<const VecX>& psi_dot_m, const Eigen::Ref<const VecX>& psi_dot_c,
             Eigen::Ref<VecX> psi_dot) const;

 private:
  MatX Omega_, Omega_bar_;
};

struct HybridOptions {
  double kp_force = 6.0;     ///< K_f,p of V.7 [1/s] (times the identity)
  /// K_f,i of V.7 [1/s^2]. The resolved rates already integrate the proportional part (V.10),
  /// so it alone removes a steady error; an integral term adds overshoot (docs/hybrid.md).
  double ki_force = 0.0;
  double integral_limit = 0.05;  ///< anti-windup: |int w_e dt| per component [N s]
  /// Motion branch (V.6): damped least squares J^T (J J^T + damping I)^-1 with translational
  /// rows divided by length_scale; orientation rows weighted by orientation_weight (0: the
  /// motion task is the tip position only, for robots with fewer than six coordinates).
  double damping = 1e-6;
  double length_scale = 0.05;  ///< [m]
  double orientation_weight = 0.0;
  /// Stiffness assumed for coordinates the statics model holds rigid (insertion, planar
  /// stages, wrist) so that K_psi can be inverted in V.8 [N/m or N m/rad]; a force along them
  /// moves them by w / rigid_stiffness per second of unit gain.
  double rigid_stiffness = 200.0;
  /// Feed-forward wrench of V.11: follows Omega_f w_ref through a first-order lag of this time
  /// constant [s] (0: at once), so engaging, disengaging and reference steps move q smoothly.
  bool feed_forward = true;
  double feed_forward_time_constant = 0.05;
  bool compensation = true;  ///< V.12-V.13; false: q_des = q(Psi)
  statics::CompensationOptions compensation_options;
  RateLimits limits;
  /// Low-pass on the sensed wrench before V.5 [s] (0: none).
  double wrench_filter_time_constant = 0.0;

  bool is_valid(std::string* why) const;
};

/// The hybrid motion/force controller of Fig. V.2, run at the force-loop rate.
class HybridController {
 public:
  struct State {
    VecX psi;                      ///< commanded configuration Psi (n)
    VecX psi_dot;                  ///< last Psi_dot (n)
    Vec6 integral = Vec6::Zero();  ///< int Omega_f w_e dt [N s]
    Vec6 w_ff = Vec6::Zero();      ///< feed-forward wrench in use [N, N m]
    Vec6 w_filtered = Vec6::Zero();///< sensed wrench after the low-pass
    bool engaged = false;
    bool initialized = false;
  };

  /// Throws InputError for invalid options. Sizes every buffer (allocates here only).
  HybridController(const model::Robot& robot, HybridOptions options);

  /// Sets Psi (n) and disengages force control; clears the integrator and feed-forward.
  /// Throws InputError for a wrong size or non-finite psi.
  void reset(const Eigen::Ref<const VecX>& psi);

  /// Switches to hybrid control with a contact (bumpless: Psi is kept, the integrator starts
  /// at zero, the feed-forward wrench ramps from its current value). Allocation-free.
  void engage(const ContactDescription& contact);
  /// Back to full motion control (Omega_f = 0); the feed-forward wrench ramps down to zero.
  void disengage();
  bool engaged() const { return state_.engaged; }
  const ContactDescription& contact() const { return contact_; }

  /// One tick of length dt [s]: motion command t_des (6, {0}), reference wrench w_ref (6) and
  /// sensed wrench w_sensed (6), both environment-on-robot, {0}, at the tip. lambda (m, may be
  /// empty) is the uncertainty-table deviation added in the compensation (V.14). Returns
  /// q_des (m). Non-finite inputs are rejected: Psi and q_des are held.
  const VecX& update(const Eigen::Ref<const Vec6>& t_des, const Eigen::Ref<const Vec6>& w_ref,
                     const Eigen::Ref<const Vec6>& w_sensed, double dt,
                     const Eigen::Ref<const VecX>& lambda);

  /// Psi and q_des for the current state without advancing (e.g. after reset()).
  const VecX& joint_command(const Eigen::Ref<const VecX>& lambda);

  const VecX& psi() const { return state_.psi; }
  const VecX& q_des() const { return q_des_; }
  const VecX& psi_dot_motion() const { return psi_dot_m_; }  ///< V.6
  const VecX& psi_dot_force() const { return psi_dot_f_; }   ///< V.8
  const Vec6& w_des() const { return w_des_; }               ///< V.7
  const Mat6& Omega_f() const { return Omega_f_; }
  const Mat6& Omega_m() const { return Omega_m_; }
  std::uint32_t rate_status() const { return rate_status_; }
  const State& state() const { return state_; }
  void set_state(const State& s);
  const HybridOptions& options() const { return options_; }
  /// The statics workspace (kinematics, K_psi, tau, epsilon of the last tick).
  statics::StaticsWorkspace& statics_workspace() { return sws_; }

 private:
  void branches(const Eigen::Ref<const Vec6>& t_des, double dt);
  void command(const Eigen::Ref<const VecX>& lambda);

  const model::Robot* robot_;
  HybridOptions options_;
  State state_;
  ContactDescription contact_;
  Mat6 Omega_f_ = Mat6::Zero(), Omega_m_ = Mat6::Identity();
  statics::StaticsWorkspace sws_;
  VecX psi_dot_m_, psi_dot_f_, psi_next_, q_des_, lo_, hi_, gen_, lambda_zero_;
  MatX K_, J_w_;
  Eigen::LDLT<MatX> K_ldlt_;
  Vec6 w_des_ = Vec6::Zero(), w_e_ = Vec6::Zero(), w_ref_cache_ = Vec6::Zero();
  std::vector<bool> rigid_;
  std::uint32_t rate_status_ = kRateOk;
};

/// Where the force feedback comes from.
enum class WrenchSource { kEstimator, kSensor };

struct IntrinsicSensingOptions {
  statics::WrenchEstimateOptions estimate;
  /// |theta_dot| below this keeps the last direction of motion for the table [rad/s]: a line
  /// that stopped keeps the friction of the way it moved.
  double direction_threshold = 1e-3;
  /// Stick band of the direction of motion [rad]: with > 0 the direction changes only once
  /// theta has moved back by this much from its furthest point in the current direction (a
  /// play operator: lines stay stuck in the capstan band until the command has moved back by
  /// the band's stretch, docs/hybrid.md). 0: the rate threshold alone.
  double direction_band = 0.0;
  bool is_valid(std::string* why) const;
};

/// Force feedback from the load cells: the uncertainty tables (V.14, one per segment and
/// direction of motion) then the intrinsic wrench estimator (V.15-V.20). Allocation-free.
class IntrinsicWrenchSensor {
 public:
  /// tables: one per segment stage of the robot, in segment order, or empty (lambda = 0).
  /// The tables must outlive the sensor. Throws InputError for a table of the wrong size.
  IntrinsicWrenchSensor(const model::Robot& robot, IntrinsicSensingOptions options,
                        std::vector<const statics::UncertaintyTable*> tables = {});

  /// Estimate at configuration psi (n) moving at psi_dot (n) from the sensed actuation forces
  /// tau_sensed (m) with the a priori contact model. Returns w (environment on robot, {0}).
  const Vec6& update(const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& psi_dot,
                     const Eigen::Ref<const VecX>& tau_sensed, const statics::ContactPrior& prior);

  /// Optional force calibration of the estimator (as of any force sensor; beyond the reference,
  /// which used an uncalibrated estimator): a table over the distal segment's (theta, delta),
  /// per direction of motion, of 12 values [C row-major (9), c0 (3)] with the corrected tip
  /// force f = C f_est + c0 [N] (the moment is left as estimated). Null: no correction. The
  /// table must outlive the sensor. Throws InputError for a table without 12 values per node.
  void set_force_calibration(const statics::UncertaintyTable* table);
  /// Capstan friction of each segment's lines (statics::identify_capstan_friction, from the
  /// two direction tables), one per segment stage in segment order, or empty: none. With it the
  /// load increment the load cells see beyond the table's free-space force is taken back to
  /// the robot side, tau_r = tau_model + e^{-s kappa} (tau_sensed - lambda_d - tau_model), with
  /// s = +1 for a line the actuator drives in the table's direction of motion d (docs/hybrid.md).
  /// A segment without a table or with an unidentified friction is left additive (V.14).
  /// Setup only (allocates). Throws InputError for a wrong count.
  void set_capstan_friction(std::vector<statics::CapstanFriction> friction);
  const std::vector<statics::CapstanFriction>& capstan_friction() const { return friction_; }
  /// The estimate before the force calibration (the last update).
  const Vec6& raw() const { return sws_.wrench.w; }

  const VecX& lambda() const { return lambda_; }  ///< table deviation of the last update (m)
  const statics::WrenchEstimate& estimate() const { return sws_.wrench; }
  /// Direction of motion per segment used by the last update.
  statics::MotionDirection direction(int segment) const { return direction_[static_cast<size_t>(segment)]; }
  void reset_directions(statics::MotionDirection d);

 private:
  const model::Robot* robot_;
  IntrinsicSensingOptions options_;
  std::vector<const statics::UncertaintyTable*> tables_;
  std::vector<statics::MotionDirection> direction_;
  std::vector<double> extreme_;  ///< furthest theta in the current direction (direction_band)
  statics::StaticsWorkspace sws_;
  VecX lambda_;
  Vec6 w_ = Vec6::Zero();
  const statics::UncertaintyTable* force_calibration_ = nullptr;
  std::vector<statics::CapstanFriction> friction_;
  bool any_friction_ = false;
  VecX tau_model_, tau_eff_, lambda_other_, lambda_none_;
  Eigen::Matrix<double, 12, 1> cal_ = Eigen::Matrix<double, 12, 1>::Zero();
};

}  // namespace tendril::control
