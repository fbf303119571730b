#pragma once
// The plant a scenario asks for (simulation.cpp), not installed: also used to calibrate the
// hybrid controller's force source on the same plant before a run (hybrid_loop.cpp).

#include "tendril/app/scenario.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sim/plant.hpp"

namespace tendril::app {

/// The robot the plant simulates: the scenario may change its lines (friction, backlash).
model::Robot plant_robot(const model::Robot& robot, const PlantSpec& spec);

/// The plant options of a scenario (statics, servos, sensors, obstacles).
sim::PlantOptions plant_options(const Scenario& scenario);

}  // namespace tendril::app
