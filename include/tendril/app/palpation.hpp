#pragma once
// Force-regulated scans of a soft phantom on the simulated robot (Bajo 2013, Ch. V, "Shape
// Estimation" and "Stiffness Imaging"): the probe approaches the surface under full motion
// control, hybrid motion/force control (control/hybrid.hpp) engages once the sensed force
// reaches a fraction of the reference, and the tip then follows a raster path in the plane
// tangent to the pressing direction while the force branch regulates the pressing force. The
// probe position is measured by the EM tracker on the end disk (plus the model's tool offset)
// and the force by the intrinsic wrench estimator (or the tip force sensor). Used by the
// `shape-estimation` and `stiffness-imaging` experiments (docs/mapping.md).
//
// The plant's ground truth (true probe centre, true contact force) is recorded beside each
// sample for scoring only; it never reaches the controller.

#include <cstdint>
#include <string>
#include <vector>

#include "tendril/control/hybrid.hpp"
#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sensing/mapping.hpp"
#include "tendril/sim/plant.hpp"
#include "tendril/statics/uncertainty_table.hpp"

namespace tendril::app {

/// A boustrophedon (raster) path over a rectangle of the plane through `centre` spanned by the
/// unit directions `a` (lines run along it) and `b` (the step between lines) [m], {0}: lines of
/// length `length_a`, `lines` of them spread over `length_b`. Throws InputError for fewer than
/// 1 line, non-positive sizes or parallel directions.
std::vector<Vec3> raster_path(const Vec3& centre, const Vec3& a, const Vec3& b, double length_a,
                              double length_b, int lines);

struct PalpationScanOptions {
  VecX psi0;                            ///< commanded start configuration (n), off the surface
  Vec3 push_direction = Vec3::UnitX();  ///< direction the probe presses along ({0}, unit)
  double force = 0.1;                   ///< regulated pressing force [N] (reference -0.1 N in x)
  std::vector<Vec3> path;               ///< tip waypoints ({0}); only tangent motion is commanded
  double speed = 0.004;                 ///< [m/s] along the path
  double approach_speed = 0.003;        ///< [m/s] along push_direction before engaging
  double engage_fraction = 0.5;         ///< engage at this fraction of `force` (sensed)
  double settle_time = 1.0;             ///< [s] after engaging before the path starts
  double transit_speed = 0.006;         ///< [m/s] from the touch point to the path start
  double max_approach_time = 10.0;      ///< [s] without touching: InputError-free failure
  double probe_radius = 0.005;          ///< [m] (Ch. V probe)
  control::WrenchSource source = control::WrenchSource::kEstimator;
  const statics::UncertaintyTable* table = nullptr;  ///< V.14 table of the segment, may be null
  control::HybridOptions hybrid;
  control::IntrinsicSensingOptions sensing;
  double force_rate = 200.0;            ///< [Hz] force loop
  double joint_rate = 1000.0;           ///< [Hz] plant step
  double motion_gain = 2.0;             ///< [1/s] on the tangent path error
  sim::PlantOptions plant;              ///< the phantom goes into plant.obstacles

  bool is_valid(const model::Robot& robot, std::string* why) const;
};

struct PalpationScanResult {
  /// Tracker samples while hybrid control is engaged on the path: measured probe centre and
  /// sensed normal force (pressing positive).
  std::vector<sensing::ScanPoint> samples;
  std::vector<Vec3> true_position;      ///< the true probe centre at each sample [m]
  std::vector<double> true_force;       ///< the plant's pressing force at each sample [N]
  bool touched = false;                 ///< the approach reached the engage force
  int lost_contact_samples = 0;         ///< engaged samples with no true contact force
  double min_true_force = 0.0;          ///< smallest true pressing force while engaged [N]
  double mean_true_force = 0.0;         ///< [N] while engaged on the path
  double mean_sensed_force = 0.0;       ///< [N] while engaged on the path
  double simulated_time = 0.0;          ///< [s]
  int plant_failures = 0;               ///< plant steps that did not converge
  int rejected_commands = 0;            ///< joint commands the hal rejected (held instead)
};

/// Runs one scan. Throws InputError for invalid options.
PalpationScanResult run_palpation_scan(const model::Robot& robot, const PalpationScanOptions& options,
                                       std::uint64_t seed);

}  // namespace tendril::app
