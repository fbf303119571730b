#pragma once
// Resolved rates with limits (III.42), the resectoscope virtual fixture (Algorithm 3, III.43)
// and the configuration-space controller (III.1-III.8).

#include <cstdint>
#include <string>

#include "tendril/control/redundancy.hpp"
#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::control {

struct RateLimits {
  double q_dot_max = 0.01;     ///< largest actuator speed [m/s] (backbones, insertion, stages)
  double psi_dot_max = 3.0;    ///< largest configuration rate [rad/s or m/s]

  bool is_valid(std::string* why) const;
};

enum RateStatus : std::uint32_t {
  kRateOk = 0,
  kRateScaled = 1u << 0,     ///< speeds scaled down uniformly to respect the limits
  kRateClamped = 1u << 1,    ///< a coordinate was held at a configuration limit
  kRateRejected = 1u << 2,   ///< non-finite input: psi held where it was
};

/// Psi_next = Psi + dt Psi_dot (III.42). The step is first scaled uniformly (direction kept) so
/// that |J_joint Psi_dot| <= q_dot_max and |Psi_dot| <= psi_dot_max, then each coordinate is
/// clamped to [lo, hi]. Non-finite rates are rejected and Psi is held. Returns RateStatus bits.
std::uint32_t integrate_rates(const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& psi_dot,
                              const MatX& J_joint, double dt, const Eigen::Ref<const VecX>& lo,
                              const Eigen::Ref<const VecX>& hi, const RateLimits& limits,
                              VecX& psi_next);

/// integrate_rates for a robot: the same, and a segment whose theta would pass its straight
/// limit theta_max = theta_0 crosses straight instead of stopping there. (theta, delta) and
/// (2 theta_0 - theta, delta + pi) are the same shape with the same joint values q (II.4), so
/// theta is reflected and delta turned by pi; without this the resolved rates stall at
/// straight whenever the task asks for bending on the other side. Allocation-free.
std::uint32_t integrate_rates(const model::Robot& robot, const Eigen::Ref<const VecX>& psi,
                              const Eigen::Ref<const VecX>& psi_dot, const MatX& J_joint, double dt,
                              const Eigen::Ref<const VecX>& lo, const Eigen::Ref<const VecX>& hi,
                              const RateLimits& limits, VecX& psi_next);

/// Algorithm 3 for a segment retracting into an access tube (the resectoscope of `turbt`).
struct ResectoscopeFixtureOptions {
  std::string segment = "seg1";        ///< the segment that enters the tube
  std::string insertion = "insertion"; ///< its insertion coordinate; <= 0 means partly inside
  double theta_min = 0.0;              ///< theta_min of III.43 [rad]
  double k_d = 20.0;                   ///< attraction gain of III.41 [1/s]

  bool is_valid(const model::Robot& robot, std::string* why) const;
};

class ResectoscopeFixture {
 public:
  ResectoscopeFixture(const model::Robot& robot, ResectoscopeFixtureOptions options);

  /// theta_1,safe = theta_min + (theta_0 - theta_min) |q_ins| / L_1 for q_ins <= 0 (III.43),
  /// theta_0 once fully inside, theta_min outside.
  double safe_angle(double q_ins) const;

  /// Fills the fixture command for the current psi and desired rates: while the segment is
  /// partly inside, theta_1 is a forbidden direction (III.40) with attraction
  /// k_d (theta_safe - theta_1) plus the rate at which theta_safe rises (so it is not left
  /// behind). Also raises lo[theta_1] to theta_safe at the next insertion value, so the
  /// resolved-rate integrator enforces the bound exactly.
  void update(const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& psi_dot_des,
              double dt, FixtureCommand& fixture, VecX& lo) const;

  int theta_index() const { return theta_; }
  int insertion_index() const { return ins_; }

 private:
  ResectoscopeFixtureOptions options_;
  int theta_ = 0, ins_ = 0;
  double length_ = 0.0;
};

/// The configuration-space controller (III.1-III.8) closed on measured segment configurations:
/// Psi_cmd integrates Psi_dot_d + K_p e + K_d e_dot with e = Psi_d - Psi_measured (III.1),
/// and the joint loop then tracks q(Psi_cmd) (III.3/III.8 integrated in configuration space).
struct CscOptions {
  double kp = 4.0;              ///< [1/s]
  double kd = 0.0;              ///< [-]
  double max_correction = 0.5;  ///< anti-windup bound on |Psi_cmd - Psi_d| per coordinate
  double derivative_filter = 0.05;  ///< time constant of the e_dot low-pass [s]

  bool is_valid(std::string* why) const;
};

class ConfigurationSpaceController {
 public:
  struct State {
    VecX psi_cmd;
    VecX e_prev;
    VecX e_dot;
    bool initialized = false;
  };

  ConfigurationSpaceController(const model::Robot& robot, CscOptions options);

  /// Advances by dt with the desired configuration and rate and the measured configuration;
  /// `measured` marks the coordinates that have a measurement (segments from a tracker). The
  /// others follow Psi_d open loop. Returns Psi_cmd.
  const VecX& update(const Eigen::Ref<const VecX>& psi_d, const Eigen::Ref<const VecX>& psi_dot_d,
                     const Eigen::Ref<const VecX>& psi_measured,
                     const Eigen::Ref<const Eigen::Matrix<bool, Eigen::Dynamic, 1>>& measured, double dt);

  /// Between measurements: advance open loop by the desired rate (keeps the correction).
  const VecX& feed_forward(const Eigen::Ref<const VecX>& psi_d);

  void reset(const Eigen::Ref<const VecX>& psi);
  const State& state() const { return state_; }
  void set_state(const State& s) { state_ = s; }

 private:
  const model::Robot* robot_;
  CscOptions options_;
  State state_;
  VecX correction_;
};

}  // namespace tendril::control
