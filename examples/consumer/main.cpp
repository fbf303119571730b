// Loads the bajo3seg preset from an installed Tendril and prints its tip pose at a bent
// configuration: the smallest program that uses the public headers and libraries.

#include <cstdio>
#include <numbers>

#include "tendril/kinematics/chain.hpp"
#include "tendril/model/loader.hpp"

int main() {
  const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
  tendril::kinematics::Workspace ws(robot);

  // Every segment bent to theta = 60 deg (Theta = -30 deg) in the plane delta = 0.
  tendril::VecX psi = robot.psi_home();
  for (int stage_index : robot.segment_stages()) {
    psi[robot.stage(stage_index).psi_offset] = std::numbers::pi / 3.0;
  }
  const tendril::Pose& tip = tendril::kinematics::forward_kinematics(robot, ws, psi);

  std::printf("robot %s: %d stages, %d configuration coordinates, %d actuators\n",
              robot.name().c_str(), robot.num_stages(), robot.num_psi(), robot.num_q());
  std::printf("tip p = [%.9f, %.9f, %.9f] m\n", tip.p.x(), tip.p.y(), tip.p.z());
  for (int r = 0; r < 3; ++r) {
    std::printf("%s [%+.9f, %+.9f, %+.9f]\n", r == 0 ? "tip R =" : "       ", tip.R(r, 0),
                tip.R(r, 1), tip.R(r, 2));
  }
  return 0;
}
