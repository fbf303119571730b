// Scenario files describe the soft phantoms of Ch. V (block, diamond block, embedded tube,
// Hunt-Crossley law) and the probe; they round-trip through scenario_to_yaml and reach the plant.

#include <gtest/gtest.h>

#include <string>

#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {
namespace {

const char* kPhantoms = R"(
name: phantoms
robot: probe1seg
units: mm
angles: deg
duration: 0.05
environment:
  obstacles:
    - {type: diamond_block, name: diamond, center: [18, 0, 50], rpy: [0, -90, 0], size: [50, 40, 20],
       diamond: {diagonal_x: 30, diagonal_y: 20, height: 5, top: 0.4}, stiffness: 1000}
    - {type: block, name: tube, center: [18, 0, 90], rpy: [0, -90, 0], size: [50, 40, 20], stiffness: 150,
       law: hunt_crossley, exponent: 1.5,
       inclusion: {stiffness: 300, point: [1.5, 0, -4], axis: [0, 1, 0], width: 4}}
plant: {probe_radius: 5}
)";

std::string error_of(const std::string& yaml) {
  try {
    load_scenario_yaml(yaml, "phantoms.yaml", ".");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(SoftScenario, PhantomsLoadInSiUnitsAndRoundTrip) {
  const Scenario s = load_scenario_yaml(kPhantoms, "phantoms.yaml", ".");
  ASSERT_EQ(s.obstacles.size(), 2u);
  const ObstacleSpec& d = s.obstacles[0];
  EXPECT_EQ(d.type, "diamond_block");
  EXPECT_NEAR(d.size.x(), 0.05, 1e-15);
  EXPECT_NEAR(d.diamond_diagonals.y(), 0.02, 1e-15);
  EXPECT_NEAR(d.diamond_height, 0.005, 1e-15);
  EXPECT_NEAR(d.rpy.y(), -0.5 * 3.14159265358979323846, 1e-12);
  const ObstacleSpec& t = s.obstacles[1];
  EXPECT_EQ(t.law, "hunt_crossley");
  EXPECT_NEAR(t.inclusion_stiffness, 300.0, 1e-12);
  EXPECT_NEAR(t.inclusion_point.x(), 0.0015, 1e-15);
  EXPECT_NEAR(t.inclusion_width, 0.004, 1e-15);
  EXPECT_NEAR(s.plant.probe_radius, 0.005, 1e-15);
  const Scenario again = load_scenario_yaml(scenario_to_yaml(s), "again.yaml", ".");
  EXPECT_EQ(scenario_to_yaml(again), scenario_to_yaml(s));
  EXPECT_EQ(again.obstacles[1].inclusion_axis, t.inclusion_axis);
  EXPECT_EQ(again.obstacles[0].diamond_top, d.diamond_top);
}

TEST(SoftScenario, ThePlantBuildsThePhantomsAndTheProbe) {
  const Scenario s = load_scenario_yaml(kPhantoms, "phantoms.yaml", ".");
  const model::Robot robot = model::resolve_robot(s.robot);
  std::unique_ptr<Simulation> sim = make_simulation(robot, s);
  sim->initialize(VecX::Zero(robot.num_q()));
  PlantTruth truth;
  sim->truth(truth);
  EXPECT_TRUE(truth.converged);
}

TEST(SoftScenario, BadPhantomsNameTheFieldAndRule) {
  std::string y = kPhantoms;
  const std::string big = std::string(y).replace(y.find("diagonal_x: 30"), 14, "diagonal_x: 60");
  EXPECT_NE(error_of(big).find("must fit on the top face"), std::string::npos) << error_of(big);
  const std::string law = std::string(y).replace(y.find("hunt_crossley"), 13, "hertzian");
  EXPECT_NE(error_of(law).find("law"), std::string::npos) << error_of(law);
  const std::string tilt = std::string(y).replace(y.find("axis: [0, 1, 0]"), 15, "axis: [0, 0, 1]");
  EXPECT_NE(error_of(tilt).find("parallel to the top face"), std::string::npos) << error_of(tilt);
  const std::string nosize = std::string(y).replace(y.find("size: [50, 40, 20],\n       diamond"), 20, "");
  EXPECT_NE(error_of(nosize).find("size"), std::string::npos) << error_of(nosize);
}

}  // namespace
}  // namespace tendril::app
