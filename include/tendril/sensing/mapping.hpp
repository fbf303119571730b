#pragma once
// Shape estimation and stiffness imaging from force-regulated scans (Bajo 2013, Ch. V,
// "Shape Estimation" and "Stiffness Imaging").
//
// A scan is a list of probe positions with the normal force sensed at each. Points are kept
// when the sensed force presses into the surface by at least a threshold (the reference keeps
// samples with F_x <= -0.05 N while hybrid control is engaged), averaged per cell of the scan
// plane (as Matlab's griddata averages repeated points), and a thin-plate spline h(u, v) is
// fitted through them (scattered-data interpolation; the reference interpolates linearly with
// griddata). Heights are in a map frame M whose x, y (u, v) span the scanned surface and whose
// z (h) points out of the surface, toward the robot.
//
// Stiffness imaging: scans of the same area at several regulated forces; at every grid node
// the surface height of each scan and the force sensed there give, with a linear spring
// model h = h0 - f / k, the local stiffness from the slope dh/df (least squares over the
// scans). The stiff inclusion shows as a ridge of the map: the line fitted (weighted total
// least squares) through the nodes above half the map's range.
//
//   std::vector<Vec4> pts = sensing::surface_points(scan, X_WM, ShapeOptions{});
//   sensing::ThinPlateSpline h(pts, 0.0);          // h(u, v) [m]
//   sensing::StiffnessMap map = sensing::stiffness_map(scans, grid, StiffnessOptions{});
//   sensing::Ridge ridge = sensing::find_ridge(map);

#include <string>
#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::sensing {

using Vec4 = Eigen::Vector4d;

/// One sample of a scan: probe centre, world frame [m], and the sensed normal force pressing
/// into the surface [N] (positive while pressing).
struct ScanPoint {
  Vec3 p_W = Vec3::Zero();
  double normal_force = 0.0;
};

struct ShapeOptions {
  double force_threshold = 0.05;  ///< [N] keep samples pressing with at least this force
  double cell_size = 0.5e-3;      ///< [m] samples in one (u, v) cell are averaged; 0: none
  int max_points = 2000;          ///< more averaged points than this is an InputError
  bool is_valid(std::string* why) const;
};

/// The kept and cell-averaged points of a scan in map coordinates: (u, v, h) [m] and the mean
/// sensed force f [N] as the 4th component. X_WM: pose of the map frame. Throws InputError for
/// invalid options, non-finite samples or too many points.
std::vector<Vec4> surface_points(const std::vector<ScanPoint>& scan, const Pose& X_WM,
                                 const ShapeOptions& options);

/// Thin-plate spline s(u, v) = a0 + a1 u + a2 v + sum_i w_i phi(|x - x_i|), phi(r) = r^2 log r,
/// through the points (u_i, v_i, value_i); smoothing lambda >= 0 relaxes the interpolation
/// ((K + lambda I) w + P a = values, P^T w = 0; distances in mm). Minimises the bending energy:
/// the smoothest surface through scattered data.
class ThinPlateSpline {
 public:
  /// Fits value = column `value_index` (2: height, 3: force) of points (u, v, h, f). Throws
  /// InputError for fewer than 3 points, all points on one line, non-finite values,
  /// duplicate (u, v) or smoothing < 0.
  ThinPlateSpline(const std::vector<Vec4>& points, double smoothing, int value_index = 2);

  /// The spline at (u, v) [m]. No allocation.
  double operator()(double u, double v) const;
  int num_centres() const { return static_cast<int>(centres_.cols()); }

 private:
  Eigen::Matrix<double, 2, Eigen::Dynamic> centres_;  // [mm]
  VecX w_;
  Vec3 a_ = Vec3::Zero();
};

/// A rectangular grid of nodes in the map plane: u0 + i du (i < nu), v0 + j dv (j < nv) [m].
struct MapGrid {
  double u0 = 0.0, v0 = 0.0, du = 1e-3, dv = 1e-3;
  int nu = 0, nv = 0;
  double u(int i) const { return u0 + i * du; }
  double v(int j) const { return v0 + j * dv; }
  bool is_valid(std::string* why) const;
};

/// Distance [m] from (u, v) to the nearest of the points (u_i, v_i) (coverage of a scan).
double distance_to_points(const std::vector<Vec4>& points, double u, double v);

/// One scan of a stiffness-imaging series: its averaged points (u, v, h, f).
struct ForceScan {
  std::vector<Vec4> points;
};

struct StiffnessOptions {
  double smoothing = 0.0;        ///< thin-plate-spline smoothing of each scan's h and f
  double max_stiffness = 1e4;    ///< [N/m] nodes whose slope says stiffer (or h grows with f)
  double min_force_span = 0.02;  ///< [N] a node needs this spread of force over the scans
  bool is_valid(std::string* why) const;
};

/// Stiffness map on a grid: per node (index i + nu j) the stiffness k [N/m] (NaN where the
/// force span is too small), the zero-force height h0 [m] and the RMS residual of the linear
/// spring fit [m].
struct StiffnessMap {
  MapGrid grid;
  VecX k, h0, fit_rms;
  double at(int i, int j) const { return k[i + grid.nu * j]; }
};

/// Fits every scan's height and force with thin-plate splines and the linear spring model
/// h = h0 - f / k at every node (least squares over the scans). Throws InputError for fewer
/// than two scans, invalid grid or options, or a scan the spline cannot fit.
StiffnessMap stiffness_map(const std::vector<ForceScan>& scans, const MapGrid& grid,
                           const StiffnessOptions& options);

/// The ridge of a stiffness map: the line through the nodes above half the map's range
/// (weighted by the excess stiffness), its stiffness and the background.
struct Ridge {
  Vec2 point = Vec2::Zero();      ///< a point on the ridge line (weighted centroid) [m]
  Vec2 direction = Vec2::UnitX(); ///< unit direction of the ridge line
  double peak = 0.0;              ///< mean stiffness of the nodes within one grid step [N/m]
  double background = 0.0;        ///< mean stiffness of the softest quarter of the nodes [N/m]
  double contrast = 0.0;          ///< peak / background
  int nodes = 0;                  ///< nodes above half range
};

/// Ridge detection on a stiffness map; throws InputError when fewer than 3 valid nodes or no
/// contrast at all.
Ridge find_ridge(const StiffnessMap& map);

/// Largest distance [m] from the ridge line to a given line (point p, unit direction d, map
/// plane) over the ridge's span across the grid (the ridge sampled where it crosses the grid).
double ridge_line_distance(const Ridge& ridge, const MapGrid& grid, const Vec2& p, const Vec2& d);

}  // namespace tendril::sensing
