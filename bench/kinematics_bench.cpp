// Benchmarks of the kinematics layer (names fixed by INTERFACES.md).

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/model/loader.hpp"

namespace {

using namespace tendril;

// Tip pose, task Jacobian and joint Jacobian of bajo3seg at a bent configuration.
void kinematics_bajo3seg_tip_and_jacobians(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  kinematics::Workspace ws(robot);
  VecX psi(robot.num_psi());
  psi << 1.2566, 0.0, 1.2566, 0.1, 1.2566, 0.7854;  // [72, 0, 72, ~6, 72, 45] deg
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    psi[1] += 1e-9;  // a new configuration every call
    const Pose& X = kinematics::forward_kinematics(robot, ws, psi);
    const Mat6X& J = kinematics::task_jacobian(robot, ws);
    const MatX& Jq = kinematics::joint_jacobian(robot, ws, psi);
    benchmark::DoNotOptimize(X.p.data());
    benchmark::DoNotOptimize(J.data());
    benchmark::DoNotOptimize(Jq.data());
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(kinematics_bajo3seg_tip_and_jacobians)->Name("kinematics.bajo3seg.tip_and_jacobians");

void kinematics_bajo3seg_inverse_position(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  kinematics::Workspace ws(robot);
  VecX psi(robot.num_psi());
  psi << 1.2566, 0.0, 1.2566, 0.1, 1.2566, 0.7854;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    psi[1] += 1e-9;
    benchmark::DoNotOptimize(kinematics::inverse_position(robot, ws, psi).data());
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(kinematics_bajo3seg_inverse_position)->Name("kinematics.bajo3seg.inverse_position");

}  // namespace
