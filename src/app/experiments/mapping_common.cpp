#include "experiments/mapping_common.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "tendril/kinematics/chain.hpp"
#include "tendril/model/error.hpp"
#include "tendril/sim/sensors.hpp"

namespace tendril::app::experiments {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kFaceX = 0.018;  // V.13
constexpr double kProbe = 0.005;  // Ch. V probe radius

// Start configuration: theta 72 deg, delta 0, insertion 20 mm (the probe centre about 7 mm
// from the axis, short of the phantom), and the tip there.
VecX start_psi(const model::Robot& robot) {
  VecX psi = robot.psi_home();
  psi[robot.psi_index("insertion")] = 0.020;
  psi[robot.psi_index("seg1.theta")] = 72.0 * kDeg;
  psi[robot.psi_index("seg1.delta")] = 0.0;
  return psi;
}

double tip_z(const model::Robot& robot, const VecX& psi) {
  kinematics::Workspace ws(robot);
  return kinematics::forward_kinematics(robot, ws, psi).p.z();
}

PalpationScanOptions scan_options(const model::Robot& robot, const sim::Obstacle& phantom,
                                  const ScanSetup& setup) {
  PalpationScanOptions o;
  o.source = setup.source;
  o.table = setup.table;
  o.hybrid.kp_force = setup.kp_force;
  o.hybrid.ki_force = setup.ki_force;
  o.psi0 = start_psi(robot);
  o.push_direction = Vec3::UnitX();
  o.probe_radius = kProbe;
  o.plant.obstacles = {phantom};
  return o;
}

std::vector<Vec3> raster_in_map(const Pose& X_WM, bool along_u, double length_u, double length_v, int lines) {
  // Waypoints on the plane of the phantom's base face (the normal part is not commanded).
  const Vec3 centre = X_WM.transform(Vec3(0.0, 0.0, 0.0));
  const Vec3 u = X_WM.R.col(0), v = X_WM.R.col(1);
  return along_u ? raster_path(centre, u, v, length_u, length_v, lines)
                 : raster_path(centre, v, u, length_v, length_u, lines);
}
}  // namespace

Pose phantom_frame(double z_centre) {
  Pose X;
  X.R.col(0) = Vec3::UnitZ();
  X.R.col(1) = Vec3::UnitY();
  X.R.col(2) = -Vec3::UnitX();
  X.p = Vec3(kFaceX, 0.0, z_centre);
  return X;
}

sim::Obstacle diamond_phantom(double z_centre) {
  sim::Obstacle o;
  o.kind = sim::ObstacleKind::kDiamondBlock;
  o.name = "diamond phantom";
  o.X_WT = phantom_frame(z_centre);
  o.size = Vec3(0.050, 0.040, 0.020);      // chosen
  o.diamond_diagonals = Vec2(0.030, 0.020); // chosen: 30 mm along z, 20 mm along y
  o.diamond_height = 0.005;                 // chosen
  o.diamond_top = 0.4;                      // chosen: a 12 x 8 mm plateau
  o.stiffness = 1000.0;                     // chosen: firm silicone, 1 N/mm
  return o;
}

sim::Obstacle tube_phantom(double z_centre, double tube_u) {
  sim::Obstacle o;
  o.kind = sim::ObstacleKind::kBlock;
  o.name = "block with stiff tube";
  o.X_WT = phantom_frame(z_centre);
  o.size = Vec3(0.050, 0.040, 0.020);       // chosen
  o.stiffness = 150.0;                      // V.21: 0.15 N/mm away from the tube
  o.inclusion_stiffness = 300.0;            // V.21: peak 0.3 N/mm
  o.inclusion_point_T = Vec3(tube_u, 0.0, -0.004);  // along world y (V.18), 4 mm deep (chosen)
  o.inclusion_axis_T = Vec3::UnitY();
  o.inclusion_width = 0.004;                // chosen: about the tube's depth
  return o;
}

double probe_surface_height(const sim::Obstacle& phantom, const Pose& X_WM, double radius, double u, double v) {
  // The gap grows with h (the probe lifts off along the face normal): bisection.
  double lo = -0.01, hi = 0.05;
  Vec3 n;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double g = sim::obstacle_gap(phantom, X_WM.transform(Vec3(u, v, mid)), radius, n);
    (g < 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

ShapeStudy run_shape_study(const model::Robot& robot, const ShapeStudyOptions& so) {
  ShapeStudy st;
  const double zc = tip_z(robot, start_psi(robot));
  const sim::Obstacle phantom = diamond_phantom(zc);
  const Pose X_WM = phantom_frame(zc);
  PalpationScanOptions o = scan_options(robot, phantom, so.setup);
  o.force = so.force;
  o.speed = so.speed;
  o.path = raster_in_map(X_WM, false, so.length_u, so.length_v, so.lines);
  st.scan = run_palpation_scan(robot, o, so.seed);

  sensing::ShapeOptions sh;
  sh.force_threshold = so.keep_force;
  sh.cell_size = so.cell;
  st.points = sensing::surface_points(st.scan.samples, X_WM, sh);
  if (st.points.size() < 3) {
    throw std::runtime_error("shape-estimation: the scan kept " + std::to_string(st.points.size()) +
                             " points (no contact?)");
  }
  const sensing::ThinPlateSpline estimate(st.points, 0.0);

  // Ground truth as the reference took it: the same tracker reading a probe that touches the
  // surface without force (the tracker's bias field, no jitter), interpolated the same way.
  const sim::TrackerBiasField bias(o.plant.tracker);
  std::vector<sensing::Vec4> truth_pts;
  const Pose X_MW = X_WM.inverse();
  for (double u = -0.5 * so.length_u - 2e-3; u <= 0.5 * so.length_u + 2e-3 + 1e-12; u += 1e-3) {
    for (double v = -0.5 * so.length_v - 2e-3; v <= 0.5 * so.length_v + 2e-3 + 1e-12; v += 1e-3) {
      const double h = probe_surface_height(phantom, X_WM, kProbe, u, v);
      const Vec3 p = X_WM.transform(Vec3(u, v, h));
      Vec3 dp, dr;
      bias.evaluate(p, dp, dr);
      const Vec3 q = X_MW.transform(p + dp);
      truth_pts.emplace_back(q.x(), q.y(), q.z(), 0.0);
    }
  }
  const sensing::ThinPlateSpline truth(truth_pts, 0.0);

  sensing::MapGrid& g = st.grid;
  g.u0 = -0.5 * so.length_u;
  g.v0 = -0.5 * so.length_v;
  g.du = g.dv = so.grid_step;
  g.nu = static_cast<int>(std::floor(so.length_u / so.grid_step + 1e-9)) + 1;
  g.nv = static_cast<int>(std::floor(so.length_v / so.grid_step + 1e-9)) + 1;
  const int nn = g.nu * g.nv;
  st.estimate = VecX::Constant(nn, kNaN);
  st.truth_tracked = VecX::Constant(nn, kNaN);
  st.truth_geometric = VecX::Constant(nn, kNaN);
  double s2 = 0.0, s2g = 0.0;
  for (int j = 0; j < g.nv; ++j) {
    for (int i = 0; i < g.nu; ++i) {
      const double u = g.u(i), v = g.v(j);
      if (sensing::distance_to_points(st.points, u, v) > so.coverage) continue;
      const int idx = i + g.nu * j;
      st.estimate[idx] = estimate(u, v);
      st.truth_tracked[idx] = truth(u, v);
      st.truth_geometric[idx] = probe_surface_height(phantom, X_WM, kProbe, u, v);
      const double e = st.estimate[idx] - st.truth_tracked[idx];
      const double eg = st.estimate[idx] - st.truth_geometric[idx];
      s2 += e * e;
      s2g += eg * eg;
      st.max_error = std::max(st.max_error, std::abs(e));
      st.max_error_geometric = std::max(st.max_error_geometric, std::abs(eg));
      ++st.covered_nodes;
    }
  }
  if (st.covered_nodes > 0) {
    st.rms_error = std::sqrt(s2 / st.covered_nodes);
    st.rms_error_geometric = std::sqrt(s2g / st.covered_nodes);
  }
  return st;
}

StiffnessStudy run_stiffness_study(const model::Robot& robot, const StiffnessStudyOptions& so) {
  StiffnessStudy st;
  if (so.forces_g.size() < 2) throw InputError("stiffness-imaging: needs at least two scan forces");
  const double zc = tip_z(robot, start_psi(robot));
  const sim::Obstacle phantom = tube_phantom(zc, so.tube_u);
  const Pose X_WM = phantom_frame(zc);
  st.tube_u = so.tube_u;
  std::vector<sensing::ForceScan> scans;
  sensing::ShapeOptions sh;
  sh.cell_size = so.cell;
  for (size_t s = 0; s < so.forces_g.size(); ++s) {
    PalpationScanOptions o = scan_options(robot, phantom, so.setup);
    o.force = so.forces_g[s] * 9.80665e-3;
    o.speed = so.speed;
    o.path = raster_in_map(X_WM, true, so.length_u, so.length_v, so.lines);
    st.scans.push_back(run_palpation_scan(robot, o, so.seed + s));
    sh.force_threshold = 0.5 * o.force;
    sensing::ForceScan fs;
    fs.points = sensing::surface_points(st.scans.back().samples, X_WM, sh);
    if (fs.points.size() < 3) {
      throw std::runtime_error("stiffness-imaging: scan " + std::to_string(s + 1) + " kept too few points");
    }
    scans.push_back(std::move(fs));
  }
  sensing::MapGrid g;
  // The map over the scanned rectangle less a margin of one averaging cell.
  g.u0 = -0.5 * so.length_u + so.cell;
  g.v0 = -0.5 * so.length_v + so.cell;
  g.du = g.dv = so.grid_step;
  g.nu = static_cast<int>(std::floor((so.length_u - 2 * so.cell) / so.grid_step + 1e-9)) + 1;
  g.nv = static_cast<int>(std::floor((so.length_v - 2 * so.cell) / so.grid_step + 1e-9)) + 1;
  sensing::StiffnessOptions opt;
  opt.smoothing = so.smoothing;
  st.map = sensing::stiffness_map(scans, g, opt);
  st.ridge = sensing::find_ridge(st.map);
  st.inclusion_error_geometric = sensing::ridge_line_distance(st.ridge, g, Vec2(so.tube_u, 0.0), Vec2::UnitY());
  // The tube axis as the tracker sees it (its bias field at the surface above the axis): the
  // map is built in tracker coordinates.
  {
    const sim::TrackerBiasField bias(sim::PlantOptions{}.tracker);
    const Pose X_MW = X_WM.inverse();
    std::vector<Vec2> axis_pts;
    for (double v = g.v0; v <= g.v(g.nv - 1) + 1e-12; v += 1e-3) {
      const double h = probe_surface_height(phantom, X_WM, kProbe, so.tube_u, v);
      const Vec3 p = X_WM.transform(Vec3(so.tube_u, v, h));
      Vec3 dp, dr;
      bias.evaluate(p, dp, dr);
      axis_pts.push_back(X_MW.transform(p + dp).head<2>());
    }
    Vec2 c = Vec2::Zero();
    for (const Vec2& q : axis_pts) c += q;
    c /= static_cast<double>(axis_pts.size());
    Mat2 C = Mat2::Zero();
    for (const Vec2& q : axis_pts) C += (q - c) * (q - c).transpose();
    Eigen::SelfAdjointEigenSolver<Mat2> es(C);
    st.tracked_axis_point = c;
    st.tracked_axis_direction = es.eigenvectors().col(1).normalized();
  }
  st.inclusion_error = sensing::ridge_line_distance(st.ridge, g, st.tracked_axis_point, st.tracked_axis_direction);
  st.true_peak = phantom.inclusion_stiffness;
  st.true_background = phantom.stiffness;
  return st;
}

}  // namespace tendril::app::experiments
