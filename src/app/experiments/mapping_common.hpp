#pragma once
// The Ch. V mapping studies behind the `shape-estimation` and `stiffness-imaging` experiments:
// the phantoms, their placement in front of probe1seg, the scans and the reconstruction and
// scoring (docs/mapping.md).

#include <cstdint>
#include <vector>

#include "tendril/app/palpation.hpp"
#include "tendril/sensing/mapping.hpp"
#include "tendril/sim/environment.hpp"

namespace tendril::app::experiments {

/// Pose of the phantoms' top face: its normal along -x toward the robot, 18 mm from the base
/// (V.13: "the base plane ... approximately 18 mm from the origin along x"); the face's x axis
/// along world z (insertion), y along world y; centred at z = z_centre. This is also the map
/// frame M (u = world z - z_centre, v = world y, h = 18 mm - world x).
Pose phantom_frame(double z_centre);

/// The diamond phantom (V.13): a silicone block with a diamond extrusion (numbers chosen, see
/// docs/mapping.md). The block with the stiff tube (V.18): k 150 N/m, 300 N/m over the tube.
sim::Obstacle diamond_phantom(double z_centre);
sim::Obstacle tube_phantom(double z_centre, double tube_u);

/// Height [m] of the probe centre touching the obstacle at (u, v) of the map frame, zero force.
double probe_surface_height(const sim::Obstacle& phantom, const Pose& X_WM, double radius, double u, double v);

/// How the scans sense and regulate force: the intrinsic estimator with the Ch. V look-up
/// table (or none), or the tip force sensor; the force branch's PI gains (V.7), raised from the
/// controller's defaults so the probe follows the phantom's 30-40 degree slopes at scan speed.
struct ScanSetup {
  control::WrenchSource source = control::WrenchSource::kEstimator;
  const statics::UncertaintyTable* table = nullptr;
  double kp_force = 20.0;  ///< [1/s]
  double ki_force = 20.0;  ///< [1/s^2]
};

struct ShapeStudyOptions {
  int lines = 14;                 ///< raster lines (along world y), spread over the scan length
  double length_u = 0.034;        ///< [m] scan extent along world z
  double length_v = 0.024;        ///< [m] extent of each line along world y
  double speed = 0.005;           ///< [m/s]
  double force = 0.1;             ///< [N] (reference: -0.1 N in x)
  double keep_force = 0.05;       ///< [N] (reference: points kept at F_x <= -0.05 N)
  double cell = 0.75e-3;          ///< [m] averaging cells
  double grid_step = 0.5e-3;      ///< [m] error map
  double coverage = 1.0e-3;       ///< [m] grid nodes this close to a kept point are scored
  ScanSetup setup;
  std::uint64_t seed = 1;
};

struct ShapeStudy {
  PalpationScanResult scan;
  std::vector<sensing::Vec4> points;   ///< kept, averaged (u, v, h, f)
  sensing::MapGrid grid;
  VecX estimate, truth_tracked, truth_geometric;  ///< heights at grid nodes [m] (NaN: not covered)
  double rms_error = 0.0, max_error = 0.0;        ///< against the tracked ground truth [m]
  double rms_error_geometric = 0.0, max_error_geometric = 0.0;  ///< against the geometry [m]
  int covered_nodes = 0;
};

/// Scans the diamond phantom under force regulation and reconstructs it.
ShapeStudy run_shape_study(const model::Robot& robot, const ShapeStudyOptions& options);

struct StiffnessStudyOptions {
  std::vector<double> forces_g = {5, 10, 15, 20, 25};  ///< the reference's five scans [g]
  int lines = 8;
  double length_u = 0.024;        ///< [m] along world z, across the tube
  double length_v = 0.016;        ///< [m] along world y, along the tube
  double speed = 0.003;
  double cell = 1.0e-3;
  double grid_step = 0.5e-3;
  double smoothing = 2.0;
  double tube_u = 0.0015;         ///< tube axis position in the map frame [m] (chosen)
  ScanSetup setup;
  std::uint64_t seed = 1;
};

struct StiffnessStudy {
  std::vector<PalpationScanResult> scans;
  sensing::StiffnessMap map;
  sensing::Ridge ridge;
  double inclusion_error = 0.0;   ///< [m] ridge to the true tube axis as the tracker sees it
  double inclusion_error_geometric = 0.0;  ///< [m] ridge to the true tube axis (geometry)
  Vec2 tracked_axis_point = Vec2::Zero(), tracked_axis_direction = Vec2::UnitY();  ///< map frame
  double true_peak = 0.0, true_background = 0.0;  ///< [N/m]
  double tube_u = 0.0;
};

StiffnessStudy run_stiffness_study(const model::Robot& robot, const StiffnessStudyOptions& options);

}  // namespace tendril::app::experiments
