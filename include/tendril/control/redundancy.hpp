#pragma once
// Redundancy resolution (III.23-III.37) with configuration-space virtual fixtures
// (III.38-III.41): from a desired tip twist to configuration-space rates Psi_dot.
//
// Psi_dot = P (J P)^+_W t' + Psi_dot_fix + (I - J^+ J) Psi_dot_0, t' = S (t - J Psi_dot_fix)
// where J^+_W = W^-1 J^T (J W^-1 J^T + eps I)^-1 (III.24, III.27), S selects the task rows
// (all six, the five of III.30-III.31 in the tool frame, or the prioritised split of III.37),
// P = I - P_bar projects out the fixture's forbidden directions (III.38-III.39) and
// Psi_dot_fix = k_d P_bar u is the fixture's attraction (III.41). Solving with J P rather than
// projecting afterwards lets the remaining coordinates take over the task (the redundancy
// "adapts" to the fixture, Sec. III.4).

#include <string>
#include <vector>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::control {

enum class TaskMode {
  kFull,         ///< all six twist components (III.23-III.27)
  kFiveDof,      ///< tool-frame twist without roll about z (III.28-III.31)
  kPrioritized,  ///< tool-frame primary rows first, secondary in the null space (III.32-III.37)
};

struct RedundancyOptions {
  TaskMode mode = TaskMode::kFull;
  /// Singularity damping (III.25): eps = alpha exp(-xi (theta_0 - theta)) for the segment
  /// closest to straight once past theta_star, else eps_min.
  double alpha = 1e-3;
  double xi = 20.0;
  double theta_star = 1.4835298641951802;  ///< 85 deg
  double eps_min = 1e-10;                   ///< keeps the inverse finite at exact singularities
  /// Damping near any other singularity (numerical filtering, as in [70]): with l the smallest
  /// pivot of the LDL^T factorisation of J W^-1 J^T (an estimate of its smallest eigenvalue),
  /// eps >= max_damping (1 - l / pivot_threshold)^2 once l < pivot_threshold.
  /// max_damping is small on purpose: near an interior singularity the damped inverse passes
  /// sigma^2 / (sigma^2 + eps) of the task along the weak direction, and a large eps stalls
  /// Algorithm 2 just outside eps_p / eps_o (0.85 mm from [60, 0, 60, 90, 60] deg with 0.02);
  /// the actuator speeds stay bounded by integrate_rates' uniform scaling either way.
  double pivot_threshold = 0.05;
  double max_damping = 1e-4;
  /// Translational rows are divided by this length so the damped inverse mixes m and rad
  /// consistently (eps is then dimensionless).
  double length_scale = 0.05;
  /// Chan-Dubey joint-limit weights on the theta coordinates (VI.19 generalised to limits
  /// [theta_min, theta_max]); applied only while moving toward a limit.
  bool joint_limit_weights = false;
  double max_weight = 1e6;
  /// Static diagonal weights per Psi coordinate (VI.29 insertion weights go here); empty = 1.
  std::vector<double> weights;
  /// Prioritised mode: rows of the 5-row tool-frame task [vx vy vz wx wy] for each priority.
  std::vector<int> primary_rows = {2, 3, 4};
  std::vector<int> secondary_rows = {0, 1};

  bool is_valid(const model::Robot& robot, std::string* why) const;
};

/// A configuration-space virtual fixture: forbidden directions (columns of V_bar, n x k) and
/// an attraction rate Psi_dot_fix (n) along them (k_d P_bar u of III.41).
struct FixtureCommand {
  bool active = false;
  MatX V_bar;        ///< n x k_max; only the first k columns are used
  int k = 0;
  VecX psi_dot_fix;  ///< n
};

/// Sizes a fixture command for a robot (k_max forbidden directions).
FixtureCommand make_fixture_command(const model::Robot& robot, int k_max);

class RedundancyResolver {
 public:
  RedundancyResolver(const model::Robot& robot, RedundancyOptions options);

  /// Psi_dot (n) for the desired twist t_des [v; w] in {0}, given the tip Jacobian J_task
  /// (6 x n, in {0}), the tip rotation R_0T, the current psi and the last commanded rates
  /// (for the joint-limit weights). Optional fixture and null-space rates Psi_dot_0.
  /// Allocation-free. Result stored in the resolver; returns it.
  const VecX& solve(const Eigen::Ref<const VecX>& psi, const Mat6X& J_task, const Mat3& R_0T,
                    const Vec6& t_des, const FixtureCommand* fixture = nullptr,
                    const VecX* psi_dot_0 = nullptr);

  /// The damping used in the last solve (III.25).
  double last_damping() const { return eps_; }
  const RedundancyOptions& options() const { return options_; }

 private:
  void solve_rows(int k, const Eigen::Ref<const VecX>& rhs, VecX& out);
  void null_projector(int k);

  const model::Robot* robot_;
  RedundancyOptions options_;
  VecX w_inv_, w_static_inv_, psi_dot_, last_psi_dot_, tmp_n_, tmp_n2_, t_;
  Mat6X J_task_scaled_, J_rows_, J_rows2_, Q_;
  MatX P_, N_, tmp_nn_;
  Vec6 rhs_;
  double eps_ = 0.0;
};

/// Damping of III.25 for a configuration.
double singularity_damping(const model::Robot& robot, const Eigen::Ref<const VecX>& psi,
                           const RedundancyOptions& options);

}  // namespace tendril::control
