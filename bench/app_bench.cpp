// Benchmark of the runner's own work per 1 kHz tick (name fixed by INTERFACES.md): input,
// feedback, q(Psi), compensation, hal commands, recording and replay capture, with a plant
// that does nothing, so the plant's cost is excluded.

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "tendril/app/loop.hpp"
#include "tendril/model/loader.hpp"
#include "../tests/support/null_simulation.hpp"

namespace {

using namespace tendril;

// Ticks the scenario's loop over a plant that does nothing, starting the buffers over at the
// end of the run (recording stays on), and reports the heap allocations per tick.
void tick_loop(benchmark::State& state, const app::Scenario& sc, const model::Robot& robot) {
  test::NullSimulation sim(robot);
  app::Loop loop(sc, robot, sim);
  int k = 0;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    loop.tick(k);
    if (++k == loop.num_ticks()) {
      k = 0;
      loop.rewind();
    }
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}

// The default scenario's loop (bajo3seg, Ch. IV quintic) with the configuration-space
// controller and compensation on: the heaviest non-teleoperation tick.
void runner_tick_overhead(benchmark::State& state, bool collision) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  app::Scenario sc = app::resolve_scenario("default");
  sc.obstacles.clear();
  sc.controller.type = "csc";
  sc.controller.compensation = true;
  sc.duration = 10.0;
  sc.sensing.collision.enabled = collision;
  tick_loop(state, sc, robot);
}
// Without and with the online collision detector (sensing.collision: the SMD of every segment at
// each tracker sample, 1 in 8 ticks; NullSimulation's static tracker makes it detect early on).
void app_runner_tick_overhead(benchmark::State& state) { runner_tick_overhead(state, false); }
void app_runner_tick_overhead_collision(benchmark::State& state) { runner_tick_overhead(state, true); }
BENCHMARK(app_runner_tick_overhead)->Name("app.runner.tick_overhead");
BENCHMARK(app_runner_tick_overhead_collision)->Name("app.runner.tick_overhead_collision");

// The force-step scenario's loop (probe1seg, controller.type hybrid) engaged from the start with
// the intrinsic estimator (no table: the table look-up is a bilinear interpolation): one 1 kHz
// tick, the hybrid update (estimate, both branches, merge, resolved rates, compensation) on
// one tick in five (force rate 200 Hz), recording and replay capture; plant excluded.
void app_runner_tick_overhead_hybrid(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("probe1seg");
  app::Scenario sc = app::resolve_scenario(
      "force-step", {"controller.hybrid.source.type=intrinsic", "controller.hybrid.source.table=none",
                     "controller.hybrid.engage.on=start", "controller.hybrid.engage.threshold=",
                     "controller.hybrid.engage.approach_speed=", "controller.hybrid.engage.max_approach_time=",
                     "plant.tip_force_sensor=false", "duration=10"});
  tick_loop(state, sc, robot);
}
BENCHMARK(app_runner_tick_overhead_hybrid)->Name("app.runner.tick_overhead_hybrid");

}  // namespace
