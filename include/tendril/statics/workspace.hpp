#pragma once
// The statics workspace: everything the statics algorithms (energy.hpp, actuation.hpp,
// wrench.hpp) write, sized once from a Robot, plus the per-segment energy model derived from it.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "tendril/kinematics/chain.hpp"
#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::statics {

/// A backbone as it crosses one segment: bending stiffness and where it runs.
struct CrossingBackbone {
  double EI = 0.0;      ///< E I [N m^2]
  double radius = 0.0;  ///< pitch radius r [m]
  double angle = 0.0;   ///< angular position phi in the disks [rad]
  double cos_angle = 1.0, sin_angle = 0.0;
};

/// An actuator whose q changes with a segment's bend: row of J_joint and the pitch radius
/// and angle of the actuator's first backbone (or wrist drive line) crossing the segment.
struct SegmentDriver {
  int row = 0;
  double radius = 0.0;
  double angle = 0.0;
  double cos_angle = 1.0, sin_angle = 0.0;
};

/// A constant entry of J_joint (insertion, planar stage, wrist r_w).
struct ConstantJointEntry {
  int row = 0, col = 0;
  double value = 0.0;
};

/// Per segment stage: its primary and every secondary backbone crossing it.
struct SegmentEnergyModel {
  int stage = 0;
  int theta_index = 0;     ///< index of theta in Psi (delta is theta_index + 1)
  double length = 0.0;     ///< L [m]
  double EI_primary = 0.0; ///< [N m^2]
  /// Bending and torsional stiffness of the whole cross-section (primary and every secondary
  /// backbone crossing the segment), for the shape under a tip load (wrench.hpp) [N m^2].
  double EI_total = 0.0, GJ_total = 0.0;
  /// A passive segment is held by its environment (its shape is measured, Ch. VI): its
  /// generalised forces are not balanced by the actuators nor seen by the load cells.
  bool passive = false;
  std::vector<CrossingBackbone> backbones;  ///< secondary backbones that carry energy
  std::vector<SegmentDriver> drivers;       ///< actuators whose q depends on this segment
};

/// Result of one estimate, stored in the workspace.
struct WrenchEstimate {
  Vec6 w = Vec6::Zero();   ///< estimated tip wrench [f; m] in {0} [N, N m]
  Vec6 w_sensed = Vec6::Zero();  ///< the part seen by the load cells alone (min-norm, V.15 first term)
  int sensed_rank = 0;     ///< number of wrench directions the load cells see
  /// Columns [0, sensed_rank): orthonormal sensed directions in scaled coordinates [f; m / l_c];
  /// columns [sensed_rank, 6): the directions they do not see.
  Mat6 directions = Mat6::Identity();
  Vec6 singular_values = Vec6::Zero();  ///< of the sensed map, scaled coordinates, descending
  int unresolved_count = 0;  ///< directions neither sensed nor fixed by the prior
  /// Columns [0, unresolved_count): those directions (scaled coordinates, orthonormal); their
  /// components of w are set to zero.
  Mat6 unresolved = Mat6::Zero();
  std::array<bool, 6> axis_sensed{}; ///< f_x ... m_z seen by the load cells alone
  std::array<bool, 6> axis_determined{};  ///< f_x ... m_z determined (sensed or from the prior)
  int force_sensed_rank = 0;  ///< for a pure tip force (no moment): force directions sensed
  /// Columns [0, force_sensed_rank): sensed force directions; the rest: unsensed (unit, {0}).
  Mat3 force_directions = Mat3::Identity();
  double length_scale = 0.0;  ///< l_c used [m]
};

/// Scratch of the wrench estimator (wrench.hpp): fixed maximum sizes, no heap.
inline constexpr int kMaxSensedCoordinates = 12;  ///< six segments
using SensedMap = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxSensedCoordinates>;
using SensedVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxSensedCoordinates, 1>;

/// Shape of a segment under a tip wrench beyond constant curvature (loaded_task_columns,
/// wrench.hpp): a body-frame curvature per cell and the centreline frames at the cell ends and
/// midpoints, {0}.
inline constexpr int kMaxShapeCells = 32;
struct LoadedSegmentShape {
  std::array<Vec3, kMaxShapeCells> u{};
  std::array<Pose, kMaxShapeCells + 1> node{};
  std::array<Pose, kMaxShapeCells> mid{};
  Vec3 du_theta = Vec3::Zero(), du_delta = Vec3::Zero();  ///< d u_cc / d theta, d delta [1/m]
};

/// Everything the statics algorithms write. Sized once from a Robot; holds its own
/// kinematics workspace (without contacts: the statics model is the unconstrained one).
class StaticsWorkspace {
 public:
  explicit StaticsWorkspace(const model::Robot& robot);

  std::uint64_t robot_id = 0;
  kinematics::Workspace kin;
  std::vector<SegmentEnergyModel> segments;
  std::vector<ConstantJointEntry> joint_constants;

  double energy = 0.0;  ///< U [J]
  VecX grad_U;          ///< n: dU/dPsi
  MatX hessian_U;       ///< n x n: H_psi
  VecX grad_scaled;     ///< n: grad_U with each segment's delta entry divided by Theta
  MatX grad_scaled_jacobian;  ///< n x n: d grad_scaled / dPsi
  VecX tau;             ///< m: actuation forces [N] (push positive; actuation.hpp)
  VecX generalized_force;  ///< n: J_task^T w of the last actuation_forces call
  MatX J_tau_psi;       ///< m x n: dtau/dPsi in free space (II.57-II.58)
  VecX epsilon;         ///< m: joint compensation [m]
  MatX J_epsilon;       ///< m x n: d epsilon / dPsi
  VecX compliance;      ///< m: actuation compliance 1/K_a per actuator [m/N]
  VecX K_a;             ///< m: actuation stiffness (diagonal of K_a) [N/m]
  MatX K_psi;           ///< n x n: configuration-space stiffness
  MatX J_joint_scaled;  ///< m x n: J_joint with each segment's delta column divided by Theta
  VecX rhs_scaled;      ///< n: grad_U - J_task^T w, delta rows divided by Theta
  MatX J_task_scaled;   ///< 6 x n: J_task with each segment's delta column divided by Theta
  MatX normal;          ///< n x n: Cholesky factor of J_joint_scaled^T J_joint_scaled
  VecX y;               ///< n: normal^{-1} rhs_scaled
  bool used_fallback = false;  ///< rank-deficient J_joint: least-squares tau via COD
  Eigen::CompleteOrthogonalDecomposition<MatX> cod;
  MatX scratch_nm;      ///< n x m
  MatX scratch_nn;      ///< n x n
  VecX scratch_n, scratch_n2;  ///< n
  VecX scratch_m;       ///< m
  SensedMap A_sensed;   ///< 6 x s: J_task columns of the segment coordinates, scaled rows
  SensedVector f_sensed;  ///< s: generalised force of the segment coordinates
  Eigen::JacobiSVD<SensedMap> svd;
  WrenchEstimate wrench;
  std::vector<LoadedSegmentShape> shape;  ///< per segment model (loaded_task_columns)
  Pose shape_tip;                         ///< tip frame of the loaded shape, {0}
  SensedMap A_loaded;                     ///< 6 x s: loaded lever columns, unscaled rows
};

/// Throws std::logic_error if sws was not built for robot.
void check_workspace(const model::Robot& robot, const StaticsWorkspace& sws);

}  // namespace tendril::statics
