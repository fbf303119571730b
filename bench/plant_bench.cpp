// Benchmarks of the plant (sim layer); names fixed by INTERFACES.md.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "bench_support.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/sim/plant.hpp"
#include "tendril/sim/statics.hpp"

namespace {

using namespace tendril;

struct Bajo3Fixture {
  model::Robot robot = model::builtin_robot("bajo3seg");
  kinematics::Workspace ws{robot};
  VecX psi = VecX(6);
  VecX q0;
  std::vector<sim::Obstacle> sphere = std::vector<sim::Obstacle>(1);

  Bajo3Fixture() {
    psi << 1.2566, 0.0, 1.2566, 0.1, 1.2566, 0.7854;  // [72, 0, 72, ~6, 72, 45] deg
    q0 = kinematics::inverse_position(robot, ws, psi);
    // A rigid sphere 2.5 mm into the CC shape of segment 2 at 60 % of its length, on its inner
    // side (the plant bends less than CC: about 0.9 mm into the plant's shape).
    kinematics::forward_kinematics(robot, ws, psi);
    const model::SegmentParams& s2 = robot.stage(1).segment;
    const Pose X = kinematics::stage_base_frame(robot, ws, 1) *
                   kinematics::segment_frame_at(s2.length, psi[2], psi[3], 0.6 * s2.length);
    const Vec3 n = X.R * Vec3(std::cos(psi[3]), -std::sin(psi[3]), 0.0);
    sphere[0].kind = sim::ObstacleKind::kSphere;
    sphere[0].radius = 0.005;
    sphere[0].center = X.p + (s2.pitch_radius + s2.secondary.od + 0.005 - 0.0025) * n;
  }
};

void warm_solve(benchmark::State& state, bool contact) {
  Bajo3Fixture f;
  sim::StaticsSolver solver(f.robot);
  sim::StaticsInput in = solver.make_input();
  in.q = f.q0;
  if (contact) in.obstacles = &f.sphere;
  solver.solve(in);
  int k = 0;
  double residual = 0.0, evaluations = 0.0, jacobians = 0.0;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    // Teleoperation-sized steps: about 1 um per call on every actuator.
    const double s = 2e-5 * std::sin(0.05 * ++k);
    for (int a = 0; a < 9; ++a) in.q[a] = f.q0[a] + s * (1.0 + 0.1 * a);
    const sim::StaticsResult& r = solver.solve(in);
    residual = std::max(residual, r.residual);
    evaluations += r.evaluations;
    jacobians += r.jacobians;
    benchmark::DoNotOptimize(r.tip.p.data());
  }
  bench::report_allocations(state, testing::allocation_count() - before);
  state.counters["max_residual"] = residual;
  state.counters["evaluations"] = evaluations / std::max<double>(1.0, k);
  state.counters["jacobians"] = jacobians / std::max<double>(1.0, k);
  state.counters["contacts"] = static_cast<double>(solver.result().contacts.size());
}

void plant_bajo3seg_warm_solve(benchmark::State& state) { warm_solve(state, false); }
BENCHMARK(plant_bajo3seg_warm_solve)->Name("plant.bajo3seg.warm_solve");

void plant_bajo3seg_warm_solve_contact(benchmark::State& state) { warm_solve(state, true); }
BENCHMARK(plant_bajo3seg_warm_solve_contact)->Name("plant.bajo3seg.warm_solve_contact");

void plant_bajo3seg_cold_solve(benchmark::State& state) {
  Bajo3Fixture f;
  sim::StaticsSolver solver(f.robot);
  sim::StaticsInput in = solver.make_input();
  in.q = f.q0;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    const sim::StaticsResult& r = solver.solve_cold(in);
    benchmark::DoNotOptimize(r.tip.p.data());
  }
  bench::report_allocations(state, testing::allocation_count() - before);
  state.counters["iterations"] = solver.result().iterations;
  state.counters["evaluations"] = solver.result().evaluations;
}
BENCHMARK(plant_bajo3seg_cold_solve)->Name("plant.bajo3seg.cold_solve");

// 10 s of closed-loop simulation at 1 kHz, plant solved every tick: a 0.5 Hz sinusoid on
// every actuator through the hal cycle. Reports the real-time factor (simulated / wall time).
void plant_bajo3seg_closed_loop_10s(benchmark::State& state) {
  Bajo3Fixture f;
  double factor = 0.0, evaluations = 0.0;
  for (auto _ : state) {
    sim::Plant plant(f.robot, sim::PlantOptions{}, 1);
    evaluations = 0.0;
    VecX q = f.q0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < 10000; ++k) {
      const double t = k * 1e-3;
      plant.read(t, 1e-3);
      for (int a = 0; a < 9; ++a) q[a] = f.q0[a] * (0.5 + 0.5 * std::sin(3.14159265358979 * t));
      plant.set_position_commands(q);
      plant.write(t, 1e-3);
      plant.step(1e-3);
      evaluations += plant.equilibrium().evaluations;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    factor = 10.0 / wall;
    benchmark::DoNotOptimize(plant.equilibrium().tip.p.data());
  }
  state.counters["real_time_factor"] = factor;
  state.counters["evaluations_per_tick"] = evaluations / 10000.0;
}
BENCHMARK(plant_bajo3seg_closed_loop_10s)
    ->Name("plant.bajo3seg.closed_loop_10s")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);

}  // namespace
