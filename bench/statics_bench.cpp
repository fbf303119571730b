// Benchmarks of the statics layer (names fixed by INTERFACES.md).

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/energy.hpp"
#include "tendril/statics/wrench.hpp"

namespace {

using namespace tendril;

// grad U, H_psi and the actuation forces tau under a tip wrench (V.11) of bajo3seg, including
// the kinematics they need (tip pose, task and joint Jacobians).
void statics_bajo3seg_gradient_hessian_tau(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  statics::StaticsWorkspace sws(robot);
  VecX psi(robot.num_psi());
  psi << 1.2566, 0.0, 1.2566, 0.1, 1.2566, 0.7854;  // [72, 0, 72, ~6, 72, 45] deg
  Vec6 w;
  w << 0.05, -0.02, 0.01, 0.0, 0.001, 0.0;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    psi[1] += 1e-9;  // a new configuration every call
    const VecX& tau = statics::actuation_forces(robot, sws, psi, w);
    benchmark::DoNotOptimize(tau.data());
    benchmark::DoNotOptimize(sws.hessian_U.data());
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(statics_bajo3seg_gradient_hessian_tau)->Name("statics.bajo3seg.gradient_hessian_tau");

// One intrinsic wrench estimate of probe1seg from its load cells with a point-contact prior
// (V.15-V.20), kinematics and grad U included.
void statics_probe1seg_wrench_estimate(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  statics::StaticsWorkspace sws(robot);
  VecX psi(robot.num_psi());
  psi << 0.01, 1.0472, 0.0;  // insertion 10 mm, theta 60 deg, delta 0
  Vec6 w = Vec6::Zero();
  w[0] = 0.098;  // 10 g along x
  const VecX tau = statics::actuation_forces(robot, sws, psi, w);
  const VecX lambda = VecX::Zero(robot.num_q());
  statics::ContactPrior prior;
  prior.active = true;
  prior.n_n = Vec3::UnitX();
  prior.n_t = Vec3::UnitY();
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    psi[2] += 1e-9;
    const statics::WrenchEstimate& e = statics::estimate_wrench(robot, sws, psi, tau, lambda, prior);
    benchmark::DoNotOptimize(e.w.data());
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(statics_probe1seg_wrench_estimate)->Name("statics.probe1seg.wrench_estimate");

// Configuration-space stiffness of bajo3seg (V.44 corrected), forces included.
void statics_bajo3seg_stiffness(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  statics::StaticsWorkspace sws(robot);
  VecX psi(robot.num_psi());
  psi << 1.2566, 0.0, 1.2566, 0.1, 1.2566, 0.7854;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    psi[1] += 1e-9;
    benchmark::DoNotOptimize(statics::configuration_stiffness(robot, sws, psi, Vec6::Zero()).data());
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(statics_bajo3seg_stiffness)->Name("statics.bajo3seg.stiffness");

// Free-space compensation and its rate Jacobian (II.41-II.58) of bajo3seg.
void statics_bajo3seg_compensation_jacobian(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  statics::StaticsWorkspace sws(robot);
  VecX psi(robot.num_psi());
  psi << 1.2566, 0.0, 1.2566, 0.1, 1.2566, 0.7854;
  const statics::CompensationOptions opt;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    psi[1] += 1e-9;
    benchmark::DoNotOptimize(statics::compensation_jacobian(robot, sws, psi, opt).data());
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(statics_bajo3seg_compensation_jacobian)->Name("statics.bajo3seg.compensation_jacobian");

}  // namespace
