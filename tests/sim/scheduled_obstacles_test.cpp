// Obstacles of a scenario that appear and disappear at their times, through the runner's
// Simulation interface (src/app/simulation.cpp): absent before `appear`, moved in without
// penetration, released at `disappear`.

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {
namespace {

TEST(ScheduledObstacles, SphereAppearsWithoutPenetrationAndDisappearsAtItsTimes) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const model::SegmentParams& s2 = robot.stage(1).segment;
  const double rho = s2.pitch_radius + s2.secondary.od;
  const double R = 0.005;
  // 1 mm into the straight body at the middle of segment 2 (world frame = base frame here).
  const Vec3 c = robot.X_WB().transform(Vec3(rho + R - 0.001, 0.0, robot.stage(0).segment.length + 0.5 * s2.length));
  std::ostringstream yaml;
  yaml.precision(17);
  yaml << "name: scheduled\nrobot: bajo3seg\nduration: 0.3\nseed: 5\n"
       << "environment:\n  obstacles:\n    - {type: sphere, name: ball, center: [" << c.x() << ", " << c.y()
       << ", " << c.z() << "], radius: " << R << ", appear: 0.1, disappear: 0.2}\n";
  const Scenario sc = load_scenario_yaml(yaml.str(), "scheduled.yaml", ".");
  std::unique_ptr<Simulation> sim = make_simulation(robot, sc);
  sim->initialize(VecX::Zero(robot.num_q()));
  PlantTruth truth;
  const double dt = 1e-3;
  double worst = 0.0;  // penetration into the full sphere once it stands at its place
  int contacts_before = 0, contacts_during = 0, contacts_after = 0;
  for (int k = 0; k <= 300; ++k) {
    const double t = k * dt;
    sim->schedule(t);
    sim->step(dt);
    sim->truth(truth);
    ASSERT_TRUE(truth.converged) << "t = " << t;
    const size_t nc = truth.contacts.size();
    if (t < 0.1) contacts_before += static_cast<int>(nc);
    if (t >= 0.16 && t < 0.2) {
      contacts_during += nc > 0 ? 1 : 0;
      for (const auto& line : truth.centrelines) {
        for (const Vec3& p : line) worst = std::max(worst, R + rho - (p - c).norm());
      }
    }
    if (t >= 0.21) contacts_after += static_cast<int>(nc);
  }
  EXPECT_EQ(contacts_before, 0);
  EXPECT_EQ(contacts_during, 40);  // in contact from 60 ms after appearing until it disappears
  EXPECT_LE(worst, 1e-6);
  EXPECT_EQ(contacts_after, 0);
}

}  // namespace
}  // namespace tendril::app
