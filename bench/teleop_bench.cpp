// Benchmarks of one telemanipulation tick of bajo3seg (name fixed by INTERFACES.md), the control
// layer alone (no runner, no plant): Algorithm 1 (desired pose from the master), Algorithm 2
// (tracking error, desired twist), forward kinematics and the task Jacobian, redundancy
// resolution with an active virtual fixture, resolved rates with limits (joint Jacobian),
// inverse position q(Psi) and the actuation compensation.
//
// control.bajo3seg.teleop_tick runs them at the rates of the runner's loop (docs/experiments.md):
// everything at 1 kHz except Algorithm 1 (master input, 125 Hz) and the actuation compensation
// (refreshed at the configuration rate, 125 Hz, held in between), i.e. one tick of eight does
// those two. control.bajo3seg.teleop_tick_every_part does all of them on every tick.

#include <benchmark/benchmark.h>

#include <cmath>

#include "bench_support.hpp"
#include "tendril/control/motion.hpp"
#include "tendril/control/redundancy.hpp"
#include "tendril/control/teleop.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/workspace.hpp"

namespace {

using namespace tendril;

class TeleopTick {
 public:
  TeleopTick()
      : robot_(model::builtin_robot("bajo3seg")),
        ws_(robot_),
        sws_(robot_),
        resolver_(robot_, control::RedundancyOptions{}),
        fixture_(control::make_fixture_command(robot_, 1)) {
    const double d = M_PI / 180.0;
    psi_ = VecX(6);
    psi_ << 60 * d, 0, 60 * d, 90 * d, 60 * d, 0;
    psi_next_ = psi_;
    q_ = VecX::Zero(robot_.num_q());
    epsilon_ = VecX::Zero(robot_.num_q());
    lambda_ = VecX::Zero(0);
    lo_ = robot_.psi_min();
    hi_ = robot_.psi_max();
    // A general configuration-space fixture: seg3.theta forbidden, attracted back at 0.
    fixture_.active = true;
    fixture_.k = 1;
    fixture_.V_bar.setZero();
    fixture_.V_bar(robot_.psi_index("seg3.theta"), 0) = 1.0;
    fixture_.psi_dot_fix.setZero();
    X_start_ = kinematics::forward_kinematics(robot_, ws_, psi_);
    master_.clutch = true;
    master_.X_mb_stylus = Pose{Mat3::Identity(), Vec3::Zero()};
    mapping_.update(master_, X_start_);  // engage
  }

  /// One tick k; Algorithm 1 and the compensation when `slow` (master / configuration rate).
  void tick(int k, bool slow) {
    const double dt = 1e-3;
    const Pose& X = kinematics::forward_kinematics(robot_, ws_, psi_);
    if (slow) {
      // The stylus moves on a 4 mm circle at 0.5 Hz with a small rotation.
      const double t = k * dt, w = M_PI;
      master_.X_mb_stylus.p = Vec3(0.004 * std::sin(w * t), 0.004 * (1.0 - std::cos(w * t)), 0.0);
      master_.X_mb_stylus.R = Eigen::AngleAxisd(0.1 * std::sin(w * t), Vec3::UnitX()).toRotationMatrix();
      X_des_ = mapping_.update(master_, X);  // Algorithm 1
    }
    const Mat6X& J = kinematics::task_jacobian(robot_, ws_);
    const control::TrackingError e = control::tracking_error(X_des_, X, false);
    const Vec6 twist = control::desired_twist(e, profile_);  // Algorithm 2
    const VecX& psi_dot = resolver_.solve(psi_, J, X.R, twist, &fixture_);
    const MatX& Jq = kinematics::joint_jacobian(robot_, ws_, psi_);
    control::integrate_rates(robot_, psi_, psi_dot, Jq, dt, lo_, hi_, limits_, psi_next_);
    psi_ = psi_next_;
    q_ = kinematics::inverse_position(robot_, ws_, psi_);
    if (slow) epsilon_ = statics::compensation(robot_, sws_, psi_, Vec6::Zero(), lambda_, {});
    q_ += epsilon_;
    benchmark::DoNotOptimize(q_.data());
  }

 private:
  model::Robot robot_;
  kinematics::Workspace ws_;
  statics::StaticsWorkspace sws_;
  control::MasterMapping mapping_;
  control::RedundancyResolver resolver_;
  control::FixtureCommand fixture_;
  control::TwistProfileOptions profile_;
  control::RateLimits limits_;
  control::MasterSample master_;
  Pose X_start_, X_des_;
  VecX psi_, psi_next_, q_, epsilon_, lambda_, lo_, hi_;
};

void run(benchmark::State& state, int slow_every) {
  TeleopTick tick;
  for (int k = 0; k < 16; ++k) tick.tick(k, true);  // warm: every buffer sized
  int k = 16;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    tick.tick(k, k % slow_every == 0);
    ++k;
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}

void control_bajo3seg_teleop_tick(benchmark::State& state) { run(state, 8); }
BENCHMARK(control_bajo3seg_teleop_tick)->Name("control.bajo3seg.teleop_tick");

void control_bajo3seg_teleop_tick_every_part(benchmark::State& state) { run(state, 1); }
BENCHMARK(control_bajo3seg_teleop_tick_every_part)->Name("control.bajo3seg.teleop_tick_every_part");

}  // namespace
