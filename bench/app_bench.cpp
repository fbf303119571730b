// Benchmark of the runner's own work per 1 kHz tick (name fixed by INTERFACES.md): input,
// feedback, q(Psi), compensation, hal commands, recording and replay capture, with a plant
// that does nothing, so the plant's cost is excluded.

#include <benchmark/benchmark.h>

#include "bench_support.hpp"
#include "tendril/app/loop.hpp"
#include "tendril/model/loader.hpp"

namespace {

using namespace tendril;

class NullSimulation final : public app::Simulation, public hal::RobotInterface {
 public:
  explicit NullSimulation(const model::Robot& robot) : robot_(robot), q_(VecX::Zero(robot.num_q())) {
    declare_joints(robot.q_names());
    declare_tracker("tracker.base", false);
    for (int s : robot.segment_stages()) declare_tracker("tracker." + robot.stage(s).name, false);
  }
  hal::RobotInterface& robot() override { return *this; }
  void initialize(const Eigen::Ref<const VecX>& q) override { q_ = q; }
  void schedule(double) override {}
  void step(double) override {}
  void truth(app::PlantTruth& out) const override {
    const size_t nseg = static_cast<size_t>(robot_.num_segments());
    out.X_W_segment_base.resize(nseg);
    out.X_W_segment_end.resize(nseg);
    out.centrelines.resize(nseg);
    for (auto& c : out.centrelines) c.resize(17);
  }
  void read(double time, double) override {
    for (int j = 0; j < num_joints(); ++j) mutable_state().set(joint_state_index(j), q_[j]);
    for (size_t k = 0; k < trackers().size(); ++k) set_tracker_state(static_cast<int>(k), Pose{}, true, time);
  }
  void write(double, double) override { position_commands(q_); }

 private:
  const model::Robot& robot_;
  VecX q_;
};

// The default scenario's loop (bajo3seg, Ch. IV quintic) with the configuration-space
// controller and compensation on: the heaviest non-teleoperation tick.
void app_runner_tick_overhead(benchmark::State& state) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  app::Scenario sc = app::resolve_scenario("default");
  sc.obstacles.clear();
  sc.controller.type = "csc";
  sc.controller.compensation = true;
  sc.duration = 10.0;
  NullSimulation sim(robot);
  app::Loop loop(sc, robot, sim);
  int k = 0;
  const std::uint64_t before = testing::allocation_count();
  for (auto _ : state) {
    loop.tick(k);
    if (++k == loop.num_ticks()) {  // keep recording: start the buffers over
      k = 0;
      loop.rewind();
    }
  }
  bench::report_allocations(state, testing::allocation_count() - before);
}
BENCHMARK(app_runner_tick_overhead)->Name("app.runner.tick_overhead");

}  // namespace
