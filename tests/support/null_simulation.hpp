#pragma once
// A simulation that costs nothing and allocates nothing: joints sit at their setpoints, the
// shape is fixed. For tests and benchmarks that measure the runner's own work.

#include <string>

#include "tendril/app/runner.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::test {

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

}  // namespace tendril::test
