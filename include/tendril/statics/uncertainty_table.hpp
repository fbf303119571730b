#pragma once
// Look-up table of the actuation-force deviation lambda(theta, delta, direction of motion)
// of one segment (Bajo 2013, V.14: tau_sensed = tau_model + lambda). A regular grid over
// (theta, delta) -- by default 18 x 36 cells of 5 degrees over theta in [0, pi/2] and
// delta in [-pi/2, pi/2], as in the reference -- with bilinear interpolation, one table per
// direction of motion (footnote 2 of Ch. V: friction changes sign with the motion), built from
// recorded samples and saved to / loaded from a JSON file (format: docs/statics.md).

#include <string>
#include <vector>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::statics {

/// Direction of motion a table holds: bending (theta decreasing, from straight towards
/// theta = 0) or straightening (theta increasing or at rest).
enum class MotionDirection { kBending = 0, kStraightening = 1 };

/// The direction of motion for a theta rate [rad/s].
MotionDirection motion_direction(double theta_dot);

/// "bending" or "straightening".
const char* motion_direction_name(MotionDirection d);

struct UncertaintyGrid {
  double theta_min = 0.0;                  ///< [rad]
  double theta_max = 1.5707963267948966;   ///< [rad]
  int theta_cells = 18;
  double delta_min = -1.5707963267948966;  ///< [rad]
  double delta_max = 1.5707963267948966;   ///< [rad]
  int delta_cells = 36;

  bool is_valid(std::string* why) const;
  int theta_nodes() const { return theta_cells + 1; }
  int delta_nodes() const { return delta_cells + 1; }
};

class UncertaintyTable {
 public:
  /// An all-zero table over grid with num_values deviations per node (one per actuator of the
  /// segment). `segment` names the segment stage it belongs to (for files and checks).
  /// Throws InputError for an invalid grid or num_values < 1.
  UncertaintyTable(const UncertaintyGrid& grid, int num_values, std::string segment = "");

  const UncertaintyGrid& grid() const { return grid_; }
  int num_values() const { return num_values_; }
  const std::string& segment() const { return segment_; }

  /// Node (i over theta, j over delta) of a direction's table, num_values entries.
  Eigen::Map<const VecX> node(MotionDirection d, int i, int j) const;
  /// Total bilinear weight of the samples a node received up to the last finish_samples()
  /// (0: none, or a table loaded from a file).
  double node_weight(MotionDirection d, int i, int j) const;
  /// theta and delta of node (i, j) [rad].
  double node_theta(int i) const { return grid_.theta_min + (grid_.theta_max - grid_.theta_min) * i / grid_.theta_cells; }
  double node_delta(int j) const { return grid_.delta_min + (grid_.delta_max - grid_.delta_min) * j / grid_.delta_cells; }
  /// Sets a node; values has num_values entries. Throws InputError on a bad index or size.
  void set_node(MotionDirection d, int i, int j, const Eigen::Ref<const VecX>& values);

  /// Bilinear interpolation at (theta, delta); outside the grid the nearest edge value
  /// (clamped). out has num_values entries. No allocation.
  void lookup(MotionDirection d, double theta, double delta, Eigen::Ref<VecX> out) const;

  /// Accumulates a recorded deviation (tau_sensed - tau_model, num_values entries) at
  /// (theta, delta): it is spread over the four nodes of its cell with bilinear weights.
  void add_sample(MotionDirection d, double theta, double delta,
                  const Eigen::Ref<const VecX>& deviation);
  /// Replaces every node that received samples by their weighted mean; nodes without samples
  /// keep their value. Returns the number of nodes (over both directions) without samples.
  int finish_samples();

  /// Writes the table as JSON, atomically (a temporary file renamed over path). Throws
  /// InputError if the file cannot be written.
  void save(const std::string& path) const;
  /// Reads a table written by save(). Throws InputError naming the file and the field at fault.
  static UncertaintyTable load(const std::string& path);
  /// Parses the JSON text of a table; `source` names it in errors.
  static UncertaintyTable parse(const std::string& text, const std::string& source);
  /// The JSON text save() writes.
  std::string to_json() const;

 private:
  size_t index(MotionDirection d, int i, int j) const;
  UncertaintyGrid grid_;
  int num_values_ = 0;
  std::string segment_;
  std::vector<double> values_;   ///< [direction][i][j][k]
  std::vector<double> sum_;      ///< sample accumulation, same layout
  std::vector<double> weight_;   ///< [direction][i][j]
  std::vector<double> sampled_;  ///< weight of the finished samples, [direction][i][j]
};

/// Adds a sample of a segment stage from a whole-robot record: psi (n), theta_dot of that
/// segment and the deviation tau_sensed - tau_model (m); the stage's actuator slice is used.
void add_robot_sample(const model::Robot& robot, int stage, UncertaintyTable& table,
                      const Eigen::Ref<const VecX>& psi, double theta_dot,
                      const Eigen::Ref<const VecX>& tau_deviation);

/// Capstan friction of a segment's actuation lines (Bajo 2013, Ch. V footnote 2; plant-model.md
/// section 3): a line bent through phi carries tau_act = tau_robot e^{+-mu phi} at the load cell,
/// + while the actuator drives the line (it moves the way its force acts), - while the robot
/// drives it back. The exponent kappa = mu phi of a segment's lines is modelled as
///   kappa(Theta) = c0 + c1 |Theta|,
/// c0 the friction of the routing outside the robot (mu times its wrap angle) and c1 that of the
/// disk holes (mu per radian of the segment's bend Theta = pi/2 - theta).
struct CapstanFriction {
  bool identified = false;
  double c0 = 0.0;   ///< [-]
  double c1 = 0.0;   ///< [1/rad]
  int nodes = 0;     ///< node-line pairs the fit used (both directions counted once)
  double rms = 0.0;  ///< fit residual of the robot-side forces without their internal load [N]
  double exponent(double theta) const;  ///< kappa at the segment's theta [rad]
};

/// Identifies the capstan friction of a segment from its two direction tables (the Ch. V
/// free-space scan, V.14; derivation: docs/hybrid.md). At a node the lines of direction d carry
///   tau_d,i = tau_model,i(Psi_d) + lambda_d,i = e^{s_d,i kappa} (tau_model,i(Psi_d') + p_d),
/// tau_model the free-space actuation forces (V.11, w = 0, minimum norm: no internal load),
/// Psi_d' the configuration the plant reached in direction d (the command plus the lag the
/// scan's trackers recorded in `configuration`, 2 values per node: tracked - commanded theta,
/// delta; null: no lag), p_d the internal load of the lines (the null space of J_joint^T, the
/// same on every line; it is not the same in the two directions) and s_d,i = +1 for a line the
/// actuator drives in d (the direction with the larger |tau_d,i|), -1 in the other. c0, c1 of
/// kappa(Theta) = c0 + c1 |Theta'| are fitted by Gauss-Newton on the residuals
/// e^{-s kappa} tau_d,i - tau_model,i(Psi_d') - p_d with p_d eliminated (its least-squares
/// value), over the nodes sampled in both directions and the lines whose two forces have the
/// same sign and |tau_s + tau_b| >= min_force (at least two lines per node and direction).
/// psi_base: the other coordinates (empty: home). Throws InputError for a stage that is not the
/// table's segment, a configuration table of another grid or size, or fewer than 3 node-line
/// pairs.
CapstanFriction identify_capstan_friction(const model::Robot& robot, int stage,
                                          const UncertaintyTable& table,
                                          const Eigen::Ref<const VecX>& psi_base = VecX(),
                                          double min_force = 0.05,
                                          const UncertaintyTable* configuration = nullptr);

/// Writes the table's lambda for a segment stage at psi into that stage's slice of lambda (m);
/// other entries are left alone. No allocation.
void lookup_robot(const model::Robot& robot, int stage, const UncertaintyTable& table,
                  const Eigen::Ref<const VecX>& psi, double theta_dot, Eigen::Ref<VecX> lambda);

}  // namespace tendril::statics
