#pragma once
// Scenario files: what one run does (robot, environment, plant and sensors, controller,
// inputs, duration, seed, metrics and checks). Schema: docs/scenarios.md.
//
// All values are SI after loading (files may declare `angles: deg` and `units: mm`).

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::app {

/// Loop rates [Hz]. Every rate must divide `joint` (the base rate of the loop).
struct Rates {
  double joint = 1000.0;    ///< joint servo loop and plant step
  double config = 125.0;    ///< configuration-space feedback (CSC)
  double tracker = 125.0;   ///< EM tracker samples
  double force = 200.0;     ///< force loop and wrench estimator
  double master = 125.0;    ///< master device input
  double record = 125.0;    ///< recording of the time series
  double replay = 25.0;     ///< frames of the 3-D replay in the report
};

/// An obstacle of the environment, world frame (kinds as in sim::ObstacleKind).
struct ObstacleSpec {
  std::string type = "sphere";  ///< sphere | cylinder | plane | straight_tube | curved_tube |
                                ///< block | diamond_block
  std::string name;
  Vec3 center = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  double radius = 0.0;
  double length = 0.0;
  double bend_radius = 0.0;
  double bend_angle = 0.0;
  Vec3 rpy = Vec3::Zero();   ///< curved tube and block frame orientation (roll, pitch, yaw) [rad]
  /// Soft contact law: "linear" or "hunt_crossley" (f = k d_ref (d/d_ref)^exponent, d_ref 1 mm).
  std::string law = "linear";
  double exponent = 1.5;
  /// Blocks: full extents [x, y, depth] of the box in its frame (center: top-face centre) [m].
  Vec3 size = Vec3::Zero();
  /// Diamond block: rhombus diagonals along the frame's x and y, height, top-face scale.
  Vec2 diamond_diagonals = Vec2::Zero();
  double diamond_height = 0.0;
  double diamond_top = 0.4;
  /// Blocks: an embedded stiff tube (0: none): stiffness over its axis [N/m], a point on the
  /// axis and its direction in the block frame, the width of the stiffening [m].
  double inclusion_stiffness = 0.0;
  Vec3 inclusion_point = Vec3::Zero();
  Vec3 inclusion_axis = Vec3::UnitY();
  double inclusion_width = 0.004;
  double stiffness = 0.0;    ///< 0 rigid, else N/m
  double mu = 0.0;           ///< Coulomb friction of body contacts (stick/slip); 0 frictionless
  /// Optional time window [s] in which the obstacle exists (for impacts that come and go).
  double appear = 0.0;
  double disappear = 1e300;
};

struct TrackerSpec {
  bool enabled = true;
  double bias_position_rms = 1.37e-3;   ///< [m] smooth bias (total 1.4 mm with 0.3 mm jitter)
  double bias_angle_rms = 0.00855;      ///< [rad] (total 0.5 deg with 0.1 deg jitter)
  double jitter_position_rms = 0.3e-3;  ///< [m] 3-D RMS of white noise
  double jitter_angle_rms = 0.001745;   ///< [rad]
  double latency = 0.0;                 ///< [s]
  double dropout_rate = 0.0;            ///< probability per sample
  bool five_dof = false;
};

struct PlantSpec {
  bool ideal = false;              ///< no line compliance, backlash, friction, gravity
  bool gravity = false;
  std::optional<double> mu;        ///< overrides every line's friction coefficient
  std::optional<double> backlash;  ///< overrides every line's backlash [m]
  double servo_kp = 0.0;           ///< 0: the plant's default joint PD gains
  double servo_kd = 0.0;
  double servo_velocity_limit = 0.0;      ///< [m/s], 0: default
  double servo_acceleration_limit = 0.0;  ///< [m/s^2], 0: default
  double load_cell_noise = 0.05;   ///< [N] standard deviation
  double load_cell_offset = 0.0;   ///< [N]
  TrackerSpec tracker;
  bool tip_force_sensor = false;
  double probe_radius = 0.0;       ///< [m] probe sphere at the tool point (probe1seg: 5 mm); 0: none
  /// A constant tip wrench switched on during [start, stop) (e.g. a hanging weight) [N, N m].
  Vec6 tip_wrench = Vec6::Zero();
  double tip_wrench_start = 0.0;
  double tip_wrench_stop = 1e300;
};

/// A configuration-space trajectory: the desired Psi(t).
struct TrajectorySpec {
  std::string type = "hold";  ///< hold | quintic | sinusoid | waypoints
  VecX from;                  ///< quintic, waypoints: start; hold: the held configuration;
                              ///< sinusoid: the centre (hold, sinusoid: home when omitted)
  VecX to;                    ///< quintic: goal
  /// waypoints: configurations reached one after another from `from`, each by a quintic
  /// rest-to-rest move of `duration` seconds, the first starting at `start`.
  std::vector<VecX> waypoints;
  double start = 0.0;         ///< [s]
  double duration = 1.0;      ///< [s] of the quintic
  /// sinusoid: Psi(t) = from + amplitude sin(2 pi f (t - start)) on `coordinate` (name)
  std::string coordinate;
  double amplitude = 0.0;
  double frequency = 0.0;     ///< [Hz]
};

/// One sample of a recorded master motion (a line of the master CSV file).
struct MasterSample {
  double t = 0.0;   ///< [s], strictly increasing along the file
  Pose X;           ///< master pose: position [m] and orientation (unit quaternion qx qy qz qw)
  bool clutch = false;  ///< true: clutch pressed (the slave does not follow)
};

/// Master input for telemanipulation.
struct MasterSpec {
  std::string type = "none";  ///< none | csv | targets
  std::string file;           ///< csv: path (relative to the scenario file) with t,x,y,z,qx,qy,qz,qw[,clutch]
  /// targets: tip poses in the robot base frame to reach one after another, each held for
  /// hold seconds (a scripted master).
  std::vector<Pose> targets;
  double hold = 2.0;
  double scale = 1.0;
  Mat3 R_0mb = Mat3::Identity();
  Mat3 R_t = Mat3::Identity();
  std::string rotation_frame = "tool";  ///< tool | base
  bool fixed_orientation = false;
};

/// One breakpoint of a force set-point profile: from `time` the reference moves to `force`,
/// linearly over `ramp` seconds (0: a step). Before the first breakpoint the reference is 0.
struct ForceSetpoint {
  double time = 0.0;   ///< [s]
  double force = 0.0;  ///< pressing force [N] (files may give grams: force.unit g)
  double ramp = 0.0;   ///< [s]
};

/// Hybrid motion/force control (Ch. V, Fig. V.2) in the runner: `controller.type: hybrid` and
/// the `controller.hybrid` section (docs/scenarios.md, docs/hybrid.md). Vectors in the robot
/// base frame {0}; forces are the pressing force along `direction` (positive into the surface).
struct HybridSpec {
  // Contact (V.1-V.4): the force-controlled directions.
  std::string contact = "point";  ///< point | line | plane
  Vec3 direction = Vec3::UnitX();  ///< unit pressing direction (the contact normal is -direction)
  Vec3 line = Vec3::UnitZ();       ///< line contact: the line direction (orthogonal to direction)
  std::vector<ForceSetpoint> force;  ///< set-point profile (sorted by time)
  double settle_window = 1.0;      ///< [s] at the end of each step for its steady state
  // Motion along the free directions.
  std::string motion = "hold";     ///< hold | trajectory | raster
  double motion_gain = 2.0;        ///< [1/s] on the tip position error (III.18 form)
  /// raster (as app/palpation): a boustrophedon over the rectangle through raster_center
  /// spanned by raster_along (lines) and raster_across (steps between lines).
  Vec3 raster_center = Vec3::Zero();
  Vec3 raster_along = Vec3::UnitZ();
  Vec3 raster_across = Vec3::UnitY();
  double raster_length = 0.01;     ///< [m] along
  double raster_width = 0.0;       ///< [m] across
  int raster_lines = 1;
  double speed = 0.004;            ///< [m/s] along the raster
  double transit_speed = 0.006;    ///< [m/s] from the touch point to the raster start
  double settle_time = 1.0;        ///< [s] engaged before the raster starts
  // Gains (V.7) and the feed-forward lag (V.11).
  double kp_force = 6.0;           ///< K_f,p [1/s]
  double ki_force = 0.0;           ///< K_f,i [1/s^2]
  double integral_limit = 0.05;    ///< [N s]
  double feed_forward_time_constant = 0.05;  ///< [s]
  // Force source.
  std::string source = "intrinsic";  ///< intrinsic | tip_sensor
  std::string table = "scan";        ///< intrinsic: V.14 tables from a calibration scan | none
  bool force_calibration = false;    ///< intrinsic: calibrate the estimator against the tip sensor
  /// intrinsic, table scan: the lines' capstan friction identified from the two direction tables
  /// (statics::identify_capstan_friction) takes the load increment back to the robot side.
  bool capstan_friction = false;
  double direction_band = 0.0;       ///< intrinsic: stick band of the direction of motion [rad]
  double scan_delta_min = -0.2617993877991494;  ///< [rad] calibration scan band (-15 deg)
  double scan_delta_max = 0.2617993877991494;   ///< [rad] (15 deg)
  double scan_sweep_time = 4.0;                 ///< [s] per sweep
  // Engage / disengage.
  std::string engage = "contact";  ///< contact (the sensed force crosses engage_threshold) | start
  double engage_threshold = 0.0196133;  ///< [N] (2 g)
  double approach_speed = 0.003;   ///< [m/s] along direction before contact
  double max_approach_time = 10.0; ///< [s] without contact: the approach stops (event)
  double disengage_time = 1e300;   ///< [s] back to full motion control
  // Contact loss while engaged: the sensed force stays below loss_threshold for loss_time.
  std::string on_contact_loss = "hold";  ///< hold (pause the motion) | retract (disengage, back off)
  double loss_threshold = 0.0049033;     ///< [N] (0.5 g)
  double loss_time = 0.1;                ///< [s]
  double retract_distance = 0.005;       ///< [m] after disengaging or retracting
  double retract_speed = 0.003;          ///< [m/s]
};

struct ControllerSpec {
  std::string type = "joint";     ///< joint | csc | teleop | hybrid
  double csc_kp = 4.0;            ///< [1/s]
  double csc_kd = 0.0;
  bool compensation = true;       ///< model-based actuation compensation (statics)
  // teleop: Algorithm 2 parameters (Table VI.1) and redundancy resolution
  double v_max = 0.015, v_min = 0.0005, eps_p = 0.0005, lambda_p = 3.0;
  double omega_max = 0.5235987755982988, omega_min = 0.017453292519943295;
  double eps_o = 0.017453292519943295, lambda_o = 3.0;
  std::string task = "full";      ///< full | five_dof | prioritized
  bool joint_limit_weights = false;
  std::string fixture = "none";   ///< none | resectoscope
  double fixture_kd = 20.0;
  double q_dot_max = 0.01;        ///< [m/s]
  /// collision reaction (when the sensing layer is present): none | stop_segments | hold
  std::string reaction = "none";
  HybridSpec hybrid;              ///< type hybrid
};

/// Online collision detection (Ch. IV, sensing layer) in the runner: the detectors, their
/// thresholds and what to do on a detection (docs/sensing.md, docs/scenarios.md). The reaction
/// itself is ControllerSpec::reaction (`controller.reaction` or `sensing.collision.reaction`).
struct CollisionSpec {
  bool enabled = false;
  std::string detectors = "either"; ///< smd | jfd | both | either (either: the SMD or the capstan JFD)
  std::string threshold = "adaptive";  ///< adaptive | fixed (the SMD's epsilon)
  int window_q = 12;                ///< Q of IV.17 [samples]
  int filter_window = 63;           ///< Savitzky-Golay window of the pose rate [samples, odd]
  double epsilon = 3.0e-3;          ///< fixed epsilon [m]
  double epsilon_floor = 1.0e-3;    ///< adaptive: epsilon_0 [m]
  double epsilon_gain = 3.5;        ///< adaptive: multiplier of the propagated jitter RMS
  double zeta = 0.0;                ///< gate on the model |w| [rad/s]; 0: the IV.15 bound
  double zeta_alpha = 8.0;          ///< alpha of the IV.15 bound (> 1), when zeta = 0
  double gate_wait_s = 0.25;        ///< the SMD's gate waits at most this for the measured |w| > zeta [s]
  double baseline_time = 2.0;       ///< forgetting time of the SMD bias baseline [s]; 0: off
  double baseline_cusum_weight = 0.35;  ///< the baseline's weight while the CUSUM is positive, in [0, 1]
  double cusum_drift = 0.7;         ///< k of the SMD's CUSUM on mu_b / epsilon, in (0, 1)
  double cusum_limit = 5.0;         ///< h of the SMD's CUSUM; 0: IV.17 alone
  double distal_explains_s = 0.6;   ///< a distal detection this soon explains a proximal one [s]
  /// Roles from the deviations' onsets: a proximal deviation that began at most this long before
  /// the distal one is explained by it [s]; 0: detection times only (sensing::CollisionOptions).
  double onset_explains_s = 0.0;
  /// A proximal segment detected first keeps its contact when the deviation that fired it
  /// began more than this before the distal one's [s]; 0: off (sensing::CollisionOptions).
  double proximal_onset_keeps_s = 0.3;
  bool locate_from_onset = true;    ///< Algorithm 5's contact instant from the SMD onset
  /// Algorithm 5 also searches the contact instant up to this long before / after the assumed
  /// one [s] (sensing::ContactLocationOptions::onset_search_s, onset_search_after_s); 0: the
  /// assumed instant only.
  double contact_onset_search_s = 0.0;
  double contact_onset_search_after_s = 0.0;
  /// The contact instant of a JFD-first detection from where chi last was at most this fraction
  /// of xi (sensing::CollisionOptions::jfd_onset_fraction); 0: the JFD window's start.
  double jfd_onset_fraction = 0.0;
  bool locate = true;               ///< Algorithm 5 on segments in contact
  std::string contact_model = "auto";  ///< Algorithm 5's contact model: auto | base | world | normal | elastic
  /// One contact model per segment (chain order; `contact_model: [elastic, elastic, auto]`);
  /// empty: contact_model on every segment (sensing::CollisionOptions::contact_models).
  std::vector<std::string> contact_models;
  /// Algorithm 5 leaves d0, the free segment, out of the estimate on a segment in contact
  /// (sensing::ContactLocationOptions::exclude_free).
  bool contact_exclude_free = false;
  /// Contact location from the load cells where it is observable (segments with a proximal
  /// segment) when the JFD is fed (sensing::CollisionOptions::force_location).
  bool locate_with_load_cells = true;
  /// A contact the detectors place on a segment with a proximal segment is moved to a more
  /// distal segment whose point force explains the load cells' change much better
  /// (sensing::ForceLocationOptions::identify).
  bool identify_with_load_cells = true;
  /// The JFD's onset extrapolated along its ramp, and the earlier of it and the SMD's as
  /// Algorithm 5's instant (sensing::CollisionOptions::jfd_onset_extrapolate).
  bool jfd_onset_extrapolate = false;
  /// The end-disk displacement test (sensing::CollisionOptions::displacement_segments) on these
  /// segments, by name (chain order as written; empty: none), and their 0-based indices.
  std::vector<std::string> displacement_segments;
  std::vector<int> displacement_segment_index;
  double displacement_threshold = 0.5e-3;  ///< [m]
  double displacement_window_s = 0.75;     ///< [s]
  int displacement_average = 31;           ///< [samples]
  double displacement_max_travel = 4e-3;   ///< [m]
  int displacement_window_q = 12;          ///< [samples]
  bool stop_affected = false;       ///< stop_segments also stops the deflected proximal ones
  /// Clears a latched SMD detection this long after it fired (repeated impacts); 0: latched.
  double rearm_s = 0.0;
  // JFD (IV.1-IV.5)
  std::string jfd_model = "capstan";  ///< capstan (the lines' friction with their direction) | fraction (IV.3-IV.5)
  double jfd_xi_floor = 1.0e-3;     ///< [N m]
  double jfd_friction_fraction = 0.1;  ///< fraction: eps_tau of IV.3
  double jfd_residual_fraction = 0.02;  ///< capstan: relative error of the robot-side forces
  double jfd_load_cell_noise = 0.01;    ///< capstan: load-cell noise RMS [N]
  double jfd_alpha = 1.5;
  int jfd_window_q = 12;            ///< [samples]
};

struct SensingSpec {
  CollisionSpec collision;
};

/// A check: a metric against a limit.
struct CheckSpec {
  std::string name;      ///< defaults to "<metric> <op> <limit>"
  std::string metric;
  std::string op = "<=";  ///< <= | >= | < | > | ==
  double limit = 0.0;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source;       ///< file path or "builtin:<name>"
  std::string text;         ///< the resolved scenario as YAML (written to scenario.yaml)
  std::string robot = "bajo3seg";
  double duration = 5.0;    ///< [s]
  std::uint64_t seed = 1;
  Rates rates;
  std::vector<ObstacleSpec> obstacles;
  PlantSpec plant;
  ControllerSpec controller;
  TrajectorySpec trajectory;
  MasterSpec master;
  SensingSpec sensing;
  std::vector<std::string> metrics;  ///< metric groups to compute (empty: defaults)
  std::vector<CheckSpec> checks;
};

/// Parses a scenario. `source` names it in errors; `base_dir` resolves relative paths.
/// Overrides `key.path=value` (e.g. "duration=2", "controller.type=csc", "seed=7") are applied
/// to the YAML before validation. Throws InputError "<source>:<line>: <field>: <rule>".
Scenario load_scenario_yaml(const std::string& yaml_text, const std::string& source,
                            const std::string& base_dir,
                            const std::vector<std::string>& overrides = {});

/// Reads a scenario file; the same errors.
Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides = {});

/// Built-in scenarios (the files of scenarios/ compiled in), sorted names and one-line summaries.
std::vector<std::pair<std::string, std::string>> builtin_scenarios();

/// A SCENARIO argument: a built-in name, else a path.
Scenario resolve_scenario(const std::string& name_or_path, const std::vector<std::string>& overrides = {});

/// The name of the default scenario (`tendril run` with no argument).
const char* default_scenario_name();

/// The scenario as YAML in SI units (`units: m`, `angles: rad`), every field written out, numbers
/// with enough digits to round-trip: loading it again gives the same Scenario. This is
/// Scenario::text of a loaded scenario.
std::string scenario_to_yaml(const Scenario& scenario);

/// Reads a master CSV file: lines `t,x,y,z,qx,qy,qz,qw[,clutch]` (SI; an optional first header
/// line of names; `#` comments and blank lines skipped). Throws InputError
/// "<path>:<line>:<column>: <rule>" for a malformed file (wrong column count, a value that is not a
/// finite number, a quaternion that is not unit within 1e-3, times not strictly increasing).
std::vector<MasterSample> load_master_csv(const std::string& path);

}  // namespace tendril::app
