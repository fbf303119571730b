#pragma once
// Force control on the simulated robot (Bajo 2013, Ch. V): the workspace scan that calibrates the
// uncertainty look-up tables (V.14, one per direction of motion) and one force-regulation step
// response with the hybrid controller of control/hybrid.hpp against a soft block pressed by the
// probe (Figs. V.9-V.12). Used by the `force-regulation` experiment and by scans over soft
// phantoms. Documented in docs/hybrid.md.
//
// The plant is the sim layer's (its ground truth only places the block and scores the run); the
// controller sees the load cells (or the tip force sensor) and its own commanded configuration.

#include <cstdint>
#include <string>
#include <vector>

#include "tendril/control/hybrid.hpp"
#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sim/plant.hpp"
#include "tendril/statics/uncertainty_table.hpp"

namespace tendril::app {

/// The Ch. V workspace scan: for each delta (delta_min ... delta_max by delta_step) the segment
/// is bent at constant speed from theta_max to theta_min in sweep_time (the bending table) and
/// back (the straightening table), in free space with the model's compensation; the deviation
/// tau_sensed - tau_model(Psi_cmd) is recorded at sample_rate (V.14). With record_configuration
/// and EM trackers on the segment's base and end disks, the configuration the trackers report
/// (III.9-III.11) is recorded as well, as its deviation from the command (the configuration lag
/// of each direction of motion, which the capstan identification needs).
struct CalibrationScanOptions {
  std::string segment = "seg1";
  double delta_min = -1.5707963267948966;  ///< [rad]
  double delta_max = 1.5707963267948966;   ///< [rad]
  double delta_step = 0.08726646259971647; ///< 5 deg
  double theta_max = 1.5707963267948966;   ///< [rad] start of a bending sweep (straight)
  double theta_min = 0.0;                  ///< [rad] (clamped to the segment's limits)
  double sweep_time = 10.0;                ///< [s] per sweep, as in the reference
  double sample_rate = 200.0;              ///< [Hz]
  double joint_rate = 1000.0;              ///< [Hz] plant step
  VecX psi_base;                           ///< the other coordinates (empty: home)
  bool record_configuration = true;        ///< also record the tracked configuration
  statics::UncertaintyGrid grid;

  bool is_valid(const model::Robot& robot, std::string* why) const;
};

struct CalibrationScanResult {
  statics::UncertaintyTable table;
  /// Tracked minus commanded [theta, delta] [rad] per node and direction of motion, on the
  /// table's grid (2 values per node; all zero and configuration_samples = 0 without trackers).
  statics::UncertaintyTable configuration;
  int configuration_samples = 0;
  int samples = 0;
  int empty_nodes = 0;        ///< nodes (both directions) that received no sample
  double simulated_time = 0.0; ///< [s]
};

/// Runs the scan on a plant built from plant_options (seeded with seed). Throws InputError for
/// bad options.
CalibrationScanResult calibrate_uncertainty_table(const model::Robot& robot,
                                                  const sim::PlantOptions& plant_options,
                                                  const CalibrationScanOptions& options,
                                                  std::uint64_t seed);

/// Where the intrinsic estimator's configuration comes from.
enum class EstimatorConfiguration {
  kCommanded,  ///< the controller's commanded Psi (the reference's choice)
  kTracked,    ///< theta, delta of each segment from the EM trackers on its base and end disks
               ///< (III.9-III.11, kinematics::configuration_from_poses); other coordinates
               ///< and segments without both poses keep the command
};

/// "commanded" or "tracked".
const char* estimator_configuration_name(EstimatorConfiguration c);

/// One force step against a soft block (Figs. V.9-V.12).
struct ForceTrialOptions {
  VecX psi0;                            ///< commanded start configuration (n)
  Vec3 push_direction = Vec3::UnitX();  ///< direction the probe presses along ({0}, unit)
  double force = 0.098;                 ///< step magnitude [N] (10 g)
  double step_time = 0.5;               ///< [s] the reference steps from 0 to force
  double ramp_time = 0.0;               ///< [s] 0: a step; else a linear ramp of this length
  double duration = 3.5;                ///< [s]
  double settle_window = 1.0;           ///< [s] at the end over which steady state is averaged
  double block_stiffness = 300.0;       ///< [N/m] silicone block
  double approach_gap = 0.0;            ///< [m] between the probe and the block at the start
  double probe_radius = 0.005;          ///< [m] (Ch. V probe)
  control::WrenchSource source = control::WrenchSource::kEstimator;
  const statics::UncertaintyTable* table = nullptr;  ///< V.14 table (estimator), may be null
  /// Capstan friction of the segment's lines identified from the table
  /// (statics::identify_capstan_friction); not identified: the table alone (V.14).
  statics::CapstanFriction capstan;
  /// Configuration at which the estimator is evaluated (the direction of motion for the
  /// tables always follows the commanded rates).
  EstimatorConfiguration estimator_configuration = EstimatorConfiguration::kCommanded;
  /// Force calibration of the estimator (IntrinsicWrenchSensor::set_force_calibration), may be null.
  const statics::UncertaintyTable* force_calibration = nullptr;
  control::HybridOptions hybrid;
  control::IntrinsicSensingOptions sensing;
  double force_rate = 200.0;            ///< [Hz] force loop
  double joint_rate = 1000.0;           ///< [Hz]
  double record_rate = 100.0;           ///< [Hz]
  double motion_gain = 2.0;             ///< [1/s] holding the tangent directions
  sim::PlantOptions plant;              ///< plant (its probe radius and obstacles are set here)

  bool is_valid(const model::Robot& robot, std::string* why) const;
};

struct ForceTrialResult {
  std::vector<double> time;     ///< [s]
  std::vector<double> f_ref;    ///< reference pressing force [N] (magnitude along the direction)
  std::vector<double> f_true;   ///< plant's contact force on the probe along it [N]
  std::vector<double> f_est;    ///< fed-back force along it [N] (estimator or sensor)
  /// At every force tick after the step: the estimator's force before its force calibration
  /// and the plant's contact force, both {0} [N], and the estimator's direction of motion.
  std::vector<Vec3> raw_estimate, true_force;
  std::vector<statics::MotionDirection> direction;
  double rise_time = 0.0;       ///< 10 % -> 90 % of the final true force [s] (inf: not reached)
  double overshoot = 0.0;       ///< (max true - final) / final after the step, >= 0
  double steady_true = 0.0;     ///< mean true force over the settle window [N]
  double steady_est = 0.0;      ///< mean fed-back force over the settle window [N]
  double sse = 0.0;             ///< |steady_true - force| [N]
  double estimate_error = 0.0;  ///< |steady_est - steady_true| [N]
  bool contact_lost = false;    ///< the probe left the block after the step
  int plant_failures = 0;       ///< plant steps that did not converge
};

/// Force calibration of the intrinsic estimator against the tip force sensor, as any force
/// sensor is calibrated (beyond the reference): at each calibration configuration the probe
/// presses a stiff calibration block along each direction with tip-sensor feedback, ramping the
/// force up to max_force; C, c0 of f = C f_est + c0 are fitted by least squares (ridge toward
/// C = I, c0 = 0) per direction of motion (a direction with fewer than 100 samples or 20 % of a
/// configuration's takes the other's fit), and filled into every node of the table, linearly
/// interpolated over theta between the calibration configurations (delta: the nearest one).
struct ForceCalibrationOptions {
  std::vector<double> thetas;  ///< [rad] calibration configurations; empty: 15, 25, ... 85 deg
  std::vector<double> deltas = {0.0};  ///< [rad]
  std::vector<Vec3> directions = {Vec3::UnitX(), -Vec3::UnitX(), Vec3::UnitY(), -Vec3::UnitY()};
  double max_force = 0.2;        ///< [N]
  double ramp_time = 1.2;        ///< [s]
  double hold_time = 0.6;        ///< [s]
  double block_stiffness = 1000.0;  ///< [N/m] calibration block
  double ridge = 1e-4;           ///< [N^2]
  ForceTrialOptions trial;       ///< template: psi0 (the other coordinates), plant, table, gains
  statics::UncertaintyGrid grid;
};

struct ForceCalibrationResult {
  statics::UncertaintyTable table;
  int trials = 0;
  int samples = 0;
  double rms_before = 0.0;  ///< [N] |f_est - f_true| over the samples, uncorrected
  double rms_after = 0.0;   ///< [N] after the fit
};

/// Runs the calibration; throws InputError for bad options.
ForceCalibrationResult calibrate_force_estimator(const model::Robot& robot,
                                                 const ForceCalibrationOptions& options,
                                                 std::uint64_t seed);

/// Runs one trial: homes the plant at q(psi0) + compensation, places the block where the true
/// probe touches it (plus approach_gap), engages hybrid control with a point contact along the
/// direction and steps the reference. Throws InputError for bad options.
ForceTrialResult run_force_trial(const model::Robot& robot, const ForceTrialOptions& options,
                                 std::uint64_t seed);

}  // namespace tendril::app
