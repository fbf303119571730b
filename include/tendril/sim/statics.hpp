#pragma once
// Quasi-static equilibrium of the whole robot from mechanics (plant-model.md §4.2-§4.3):
// a Cosserat rod (the primary backbones) carrying push-pull secondary backbones as
// Cosserat strings (Rucker & Webster 2011 form, extended to multi-backbone), backbones of
// distal segments passing through proximal ones, disks transmitting the backbone loads at
// the segment end disks; actuation lines with series compliance, backlash and capstan
// friction with direction memory; tip wrench, gravity, and unilateral point contacts with
// obstacles. Insertion, planar, wrist and tool stages are rigid transforms placed by their
// actuators.
//
// Not the controllers' model: nothing here uses the constant-curvature kinematics.
//
// Unknowns (scaled): rod force n(0) [N] and moment m(0) [N x 10 mm] at the base disk, the
// robot-side tension of every backbone [N], the position of every coupled (opposing-pair)
// actuator [mm], and per contact its force [N] and arc length [mm]. Residuals: tip force and
// moment balance, backbone length (or force) constraints, coupled-actuator force balance,
// contact complementarity and closest-point conditions. Shooting with fixed-step RK4,
// Newton with forward-difference Jacobian, Broyden updates between refreshes (warm
// starts), continuation in the actuation and loads for cold starts. Deterministic bit for bit.
//
//   StaticsSolver solver(robot, StaticsOptions{});
//   StaticsInput in = solver.make_input();   // sized for the robot
//   in.q = q;                                // actuator positions
//   const StaticsResult& r = solver.solve_cold(in);   // later: solver.solve(in) warm

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sim/environment.hpp"

namespace tendril::sim {

/// Maximum numbers the solver preallocates for (fixed-size buffers, no allocation per solve).
inline constexpr int kMaxBackbones = 32;
inline constexpr int kMaxContacts = 8;
/// Scaled unknowns per contact: normal force lambda [N], arc length s [mm], and the two
/// tangential (friction) force components [N] in a basis normal to the obstacle normal.
inline constexpr int kContactUnknowns = 4;
/// Friction state of a contact (Obstacle::mu > 0: Coulomb with stick and slip).
inline constexpr int kContactFrictionless = 0;  ///< no friction (mu = 0, or found this solve)
inline constexpr int kContactStick = 1;         ///< the body point is held at the anchor
inline constexpr int kContactSlip = 2;          ///< sliding: |friction| = mu lambda

enum class ActuatorMode {
  kPosition,  ///< the actuator holds a position q (through its line)
  kForce      ///< the actuator applies a force (tension positive); 0 lets a backbone slide
};

struct StaticsOptions {
  int steps_per_segment = 8;        ///< RK4 steps per segment (fixed: deterministic)
  int max_iterations = 60;          ///< Newton iterations per solve
  double tolerance = 1e-9;          ///< scaled residual, infinity norm
  double moment_scale = 0.01;       ///< [m]: moments are residuals in N x 10 mm
  double length_scale = 1e-3;       ///< [m]: lengths are residuals in mm
  double fd_step = 1e-7;            ///< forward-difference step in scaled unknowns
  double refresh_rate = 0.7;        ///< refresh the Jacobian when |r| drops by less than this
  int max_continuation_steps = 64;  ///< cold start: most load steps tried
  bool line_compliance = true;      ///< series spring EA/L of each actuation line
  bool backlash = true;             ///< line dead band (ActuationLine::backlash)
  double backlash_smoothing = 0.02; ///< [N]: force over which the dead band is taken up
  bool line_friction = true;        ///< capstan friction along the line (mu, wrap_angle)
  bool disk_friction = true;        ///< capstan friction at the disk holes (mu, backbone bend)
  bool backbone_extensible = true;  ///< false: secondary backbones axially rigid (1e4 x EA)
  bool gravity = false;
  Vec3 g_W = Vec3(0.0, 0.0, -9.81); ///< [m/s^2] in the world frame
  double density = 6450.0;          ///< backbones [kg/m^3] (NiTi)
  double contact_tolerance = 1e-7;  ///< [m]: a node deeper than this starts a contact
  int max_active_set_rounds = 12;   ///< contact and friction active-set passes per solve
  /// Body radius used for contact [m]; 0: each segment's pitch radius + secondary o.d.
  double body_radius = 0.0;
  /// Radius of the probe sphere centred at the chain tip [m] (probe1seg: 5 mm); 0: no probe.
  /// The probe presses on soft obstacles by their force law (and on rigid ones by a penalty
  /// spring of probe_rigid_stiffness); its force enters the tip balance as a wrench at the
  /// last end disk.
  double probe_radius = 0.0;
  double probe_rigid_stiffness = 1e4;  ///< [N/m]

  /// --ideal: no line compliance, backlash, friction or gravity, axially rigid backbones
  /// (the assumptions of the constant-curvature model).
  static StaticsOptions ideal();
  /// False (and *why) when a field is out of range.
  bool is_valid(std::string* why) const;
};

/// What the actuators do and what loads the robot; sized by StaticsSolver::make_input().
struct StaticsInput {
  std::vector<ActuatorMode> mode;   ///< per actuator (m); rigid stages always kPosition
  VecX q;                           ///< actuator positions [m] (m): backbone length changes,
                                    ///< insertion, planar, wrist q = r_w gamma
  VecX force;                       ///< actuator forces [N] (m), force mode; tension positive
  Vec6 tip_wrench_W = Vec6::Zero(); ///< [f; m] at the last end disk, world frame
  const std::vector<Obstacle>* obstacles = nullptr;  ///< environment (not owned)
  double load_scale = 1.0;          ///< continuation parameter in (0, 1] (set by solve_cold)
};

/// One point contact of the solution.
struct ContactResult {
  int obstacle = -1;      ///< index into the input's obstacles
  int stage = -1;         ///< segment stage index
  double sigma = 0.0;     ///< arc length within the segment [m]
  Vec3 p_W = Vec3::Zero();      ///< centreline point [m]
  Vec3 force_W = Vec3::Zero();  ///< force of the obstacle on the body [N] (normal + friction)
  double normal_force = 0.0;    ///< lambda >= 0 [N], along the obstacle normal
  Vec3 friction_W = Vec3::Zero();  ///< tangential (friction) part of force_W [N]
  int friction = kContactFrictionless;  ///< kContactFrictionless, kContactStick or kContactSlip
  double gap = 0.0;       ///< signed gap at the solution [m]
};

/// The equilibrium (sized once; the caller may copy it).
struct StaticsResult {
  bool converged = false;
  int iterations = 0;          ///< Newton iterations (all passes)
  int evaluations = 0;         ///< rod integrations
  int jacobians = 0;           ///< Jacobian refreshes
  double residual = 0.0;       ///< scaled residual, infinity norm
  std::vector<Pose> X_stage;   ///< end frame of every stage, world frame (chain order)
  Pose tip;                    ///< last frame of the chain
  std::vector<Pose> nodes;     ///< centreline frames at the RK4 nodes, all segments
  std::vector<Vec3> curvature; ///< body-frame curvature u at the nodes [1/m]
  std::vector<Vec3> strain;    ///< body-frame shear/extension v at the nodes (e3 unloaded)
  std::vector<double> node_s;  ///< arc length of each node along the continuum part [m]
  std::vector<int> node_stage; ///< segment stage of each node
  VecX backbone_tension;       ///< robot-side tension per robot backbone [N] (wrist lines 0)
  VecX backbone_actuator_force;///< actuator-side tension per backbone [N]
  VecX backbone_length;        ///< centreline-offset path length inside the robot [m]
  VecX backbone_slide;         ///< robot-side displacement y of each backbone [m]
  VecX actuator_force;         ///< per actuator: the force its load cell reads [N]
  VecX actuator_position;      ///< per actuator: position [m] (computed in force mode)
  std::vector<ContactResult> contacts;
  Vec3 probe_force_W = Vec3::Zero();  ///< force of the obstacles on the probe sphere [N]
  double probe_gap = 0.0;             ///< smallest signed gap of the probe sphere [m] (inf: none)
};

/// Solver memory for warm starts: the unknowns, the contact set, the friction state and the
/// Jacobian. A plain value the caller can copy, store and restore.
struct StaticsState {
  VecX x;                       ///< scaled unknowns of the last solution
  int num_contacts = 0;
  std::array<int, kMaxContacts> contact_obstacle{};
  /// Scaled arc length a contact is held at when it reached an end of the body; NaN: free.
  std::array<double, kMaxContacts> contact_pin{};
  /// Contact friction (obstacles with mu > 0), a return mapping per solve: each solve starts
  /// stuck at the anchor (the contact point of the last solution, its arc length and obstacle
  /// normal) and slips along the stuck trial's force direction if that exceeds mu lambda.
  std::array<int, kMaxContacts> contact_friction{};
  std::array<Vec3, kMaxContacts> contact_anchor{};
  std::array<double, kMaxContacts> contact_anchor_s{};  ///< scaled [mm]
  std::array<Vec3, kMaxContacts> contact_anchor_normal{};
  std::array<Vec2, kMaxContacts> contact_slip_dir{};   ///< unit, in the tangent basis
  VecX slide_prev;              ///< robot-side displacement y per mechanical backbone [m]
  std::vector<int> friction_mode;  ///< per mechanical backbone: 0 stuck, -1 retract, +1 extend
  VecX bend_angle;              ///< accumulated bend of each backbone in the robot [rad]
  MatX J;                       ///< Jacobian at (near) x
  bool jacobian_valid = false;
  bool initialized = false;     ///< false: straight robot, no history
};

class StaticsSolver {
 public:
  /// Builds the layout and every buffer; throws InputError if options are invalid, the
  /// robot has no continuum segment or too many backbones.
  StaticsSolver(const model::Robot& robot, const StaticsOptions& options = {});

  /// An input sized for the robot: position mode, q = 0, no load.
  StaticsInput make_input() const;

  /// Warm-started solve from the stored state (a cold solve when there is none). Throws
  /// InputError for a wrong size or non-finite value in the input.
  const StaticsResult& solve(const StaticsInput& input);
  /// Solve from the straight shape, without history, with continuation.
  const StaticsResult& solve_cold(const StaticsInput& input);

  const StaticsResult& result() const { return result_; }
  const StaticsState& state() const { return state_; }
  void set_state(const StaticsState& state);
  /// Forgets the history (friction, contacts, warm start).
  void reset();

  const model::Robot& robot() const { return *robot_; }
  const StaticsOptions& options() const { return options_; }
  /// Number of scaled unknowns with the current contact set.
  int num_unknowns() const;
  /// Scaled residual at scaled unknowns x (num_unknowns()), for tests. Uses the stored contact
  /// set and friction modes.
  void residual(const StaticsInput& input, const Eigen::Ref<const VecX>& x, Eigen::Ref<VecX> r);

  /// Deepest penetration [m] (>= 0) of the last solution's centreline nodes, each with its
  /// segment's body radius, and of the probe sphere, into `obstacle` taken as present and not
  /// retracted.
  double penetration(const Obstacle& obstacle) const;

  /// The obstacles changed in place (an obstacle appeared, disappeared or moved in): the next
  /// warm solve integrates afresh instead of reusing the last integration, whose contact gaps
  /// and probe force belong to the old obstacles.
  void invalidate_records() { records_valid_ = false; }

  /// Total (rod + backbones) internal force of every node cross-section, world frame [N], of
  /// the last solution; constant along an unloaded span (a check of the equations).
  void section_forces(std::vector<Vec3>& out) const;

  // Layout of the chain, fixed at construction.
  struct BackboneLayout {
    int robot_index = 0;
    int actuator = 0;
    double sign = 1.0;
    Vec3 r = Vec3::Zero();   // body-frame offset
    double EA = 0.0;
    double area = 0.0;
    double L0 = 0.0;         // straight length inside the robot
    int term_segment = 0;    // index into segments_
    double k_line = 0.0;
    double backlash = 0.0;
    double mu = 0.0;
    double wrap = 0.0;
    bool coupled = false;
  };

  struct SegmentLayout {
    int stage = 0;
    double length = 0.0;
    double s_begin = 0.0;
    int steps = 1;
    double h = 0.0;
    Vec3 kse = Vec3::Zero(), kbt = Vec3::Zero(), kse_inv = Vec3::Zero(), kbt_inv = Vec3::Zero();
    std::array<int, kMaxBackbones> present{};
    int num_present = 0;
    std::array<int, kMaxBackbones> term{};
    int num_term = 0;
    double mass_per_length = 0.0;
    double body_radius = 0.0;
    int node_offset = 0;
  };

  struct RigidLayout {
    int stage = 0;
  };

 private:
  struct ContactEval {
    double s_local = 0.0;
    int segment = 0;
    Vec3 p = Vec3::Zero(), normal = Vec3::UnitX(), t = Vec3::UnitZ();
    double gap = 0.0;
  };

  void check_input(const StaticsInput& input) const;
  bool run_newton(const StaticsInput& input);
  bool pin_leaving_contacts(const double* dx);
  void integrate(const StaticsInput& input, const double* x, bool record);
  void assemble(const StaticsInput& input, const double* x, double* r);
  void evaluate(const StaticsInput& input, const Eigen::Ref<const VecX>& x, Eigen::Ref<VecX> r);
  void refresh_jacobian(const StaticsInput& input);
  void explicit_jacobian(const StaticsInput& input, double* x);
  bool contact_pass(const StaticsInput& input);
  bool contact_friction_pass(const StaticsInput& input);
  void drop_contact(int k);
  int contact_slot(int k) const { return base_unknowns_ + kContactUnknowns * k; }
  bool friction_pass(const StaticsInput& input);
  void finish(const StaticsInput& input);
  const StaticsResult& solve_with_active_sets(const StaticsInput& input);
  double line_displacement(int b, double tau_act) const;
  double line_force_from_displacement(int b, double y_minus_sq) const;
  double friction_exponent(int b) const;
  double actuator_side(int b, double tau, int mode) const;
  bool records_reusable(const StaticsInput& input) const;
  /// Smallest signed gap of `ob` along the last solution's centreline in the RK4 cell from
  /// node j to j + 1 of segment `seg` (segments_ index) [m], and its arc length s_at [m].
  double cell_min_gap(const Obstacle& ob, int seg, int j, double& s_at) const;

  const model::Robot* robot_;
  StaticsOptions options_;
  std::vector<SegmentLayout> segments_;
  std::vector<RigidLayout> rigid_;
  std::vector<BackboneLayout> backbones_;
  std::vector<int> stage_kind_;     // per stage: index into segments_ (>=0) or -(1 + rigid index)
  std::vector<int> coupled_;        // actuator indices of opposing-pair groups
  std::vector<int> coupled_slot_;   // per actuator: index in coupled_ or -1
  int num_mech_ = 0;                // mechanical backbones
  int base_unknowns_ = 0;

  StaticsState state_;
  StaticsResult result_;
  StaticsInput cont_input_;
  StaticsState saved_state_;

  // Scratch, sized once.
  VecX x_, r_, r_try_, x_try_, dx_, r_base_;
  MatX lu_, Ax_;
  std::vector<int> piv_;
  std::array<double, kMaxBackbones> len_{};      // integrated backbone lengths
  std::array<ContactEval, kMaxContacts> ceval_{};
  Vec6 tip_residual_ = Vec6::Zero();
  // The last integration was at state_.x with these integration inputs (warm starts then
  // need only the assembly for their first residual).
  bool records_valid_ = false;
  bool newton_pinned_ = false;  // the last run_newton stopped to pin a contact at an end
  Vec6 last_tip_ = Vec6::Zero();
  double last_scale_ = 1.0;
  const std::vector<Obstacle>* last_obstacles_ = nullptr;
  int last_contacts_ = 0;
  VecX last_q_;
  double total_length_ = 0.0;
};

}  // namespace tendril::sim
