// Benchmark of one hybrid motion/force tick (name fixed by INTERFACES.md).

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "tendril/control/hybrid.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/statics/actuation.hpp"

namespace {

using namespace tendril;

// One force-loop tick of probe1seg pressing along x (Fig. V.2): the intrinsic wrench estimate
// from the load cells with the look-up table and the lines' capstan friction (V.14-V.20), the motion branch (V.6), the PI force
// branch through K_psi (V.7-V.8), the merge and resolved rates (V.9-V.10), and q(Psi) with the
// compensation of V.11-V.13.
// shape_iterations > 0: the estimator's lever of the tip force on the segment's loaded shape
// (statics::WrenchEstimateOptions::shape_iterations, 8 cells).
void hybrid_tick(benchmark::State& state, int shape_iterations) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  VecX psi(robot.num_psi());
  psi << 0.01, 1.0472, 0.0;  // insertion 10 mm, theta 60 deg, delta 0
  statics::StaticsWorkspace sws(robot);
  Vec6 w = Vec6::Zero();
  w[0] = -0.098;  // 10 g: the environment pushes back along -x
  const VecX tau = statics::actuation_forces(robot, sws, psi, w);
  statics::UncertaintyTable table(statics::UncertaintyGrid{}, 3, "seg1");
  control::IntrinsicSensingOptions so;
  so.direction_band = 0.0087;  // 0.5 deg, as the force-regulation experiment
  so.estimate.shape_iterations = shape_iterations;
  control::IntrinsicWrenchSensor sensor(robot, so, {&table});
  statics::CapstanFriction friction;  // the lines' friction on the load increment (as identified)
  friction.identified = true;
  friction.c0 = 0.107;
  friction.c1 = 0.070;
  sensor.set_capstan_friction({friction});
  control::HybridController hc(robot, control::HybridOptions{});
  hc.reset(psi);
  const control::ContactDescription contact = control::point_contact(Vec3(-1.0, 0.0, 0.0));
  hc.engage(contact);
  const statics::ContactPrior prior = control::contact_prior(contact);
  Vec6 t_des = Vec6::Zero();
  t_des[1] = 1e-3;  // sliding along y while pressing along x
  const VecX no_lambda;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    const Vec6& w_s = sensor.update(hc.psi(), hc.state().psi_dot, tau, prior);
    const VecX& q = hc.update(t_des, w, w_s, 0.005, no_lambda);
    benchmark::DoNotOptimize(q.data());
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
void control_probe1seg_hybrid_tick(benchmark::State& state) { hybrid_tick(state, 0); }
void control_probe1seg_hybrid_tick_loaded_lever(benchmark::State& state) { hybrid_tick(state, 2); }
BENCHMARK(control_probe1seg_hybrid_tick)->Name("control.probe1seg.hybrid_tick");
BENCHMARK(control_probe1seg_hybrid_tick_loaded_lever)->Name("control.probe1seg.hybrid_tick_loaded_lever");

}  // namespace
