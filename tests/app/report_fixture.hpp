#pragma once
// A test fixture that fills ReportData from the kinematics alone, so the report can be tested
// before the runner exists: bajo3seg follows the Ch. IV quintic (rest to rest, 5 s) from
// [72, 0, 72, 0, 72, 45] deg to [45, 45, 45, -45, 45, 45] deg past a sphere that segment 2
// strikes. Contacts are geometric (centreline within the sphere radius plus the tube radius),
// the force a linear spring on the penetration; an "estimated" contact trails the true one.
// Test code only: the real runner records the plant.

#include "tendril/app/report.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::testing {

struct DemoReportOptions {
  double duration = 5.0;         ///< [s] quintic time
  double frame_rate = 50.0;      ///< replay frames per second
  double sample_rate = 200.0;    ///< plot samples per second
  int samples_per_segment = 17;  ///< centreline points per segment
};

/// The quintic rest-to-rest blend s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, tau in [0, 1].
double quintic_blend(double tau);

/// Psi of the demo at time t [s] (clamped to [0, duration]).
VecX demo_psi(const model::Robot& robot, double t, double duration);

/// The sphere obstacle of the demo, placed so that segment 2 strikes it late in the motion.
app::ReportObstacle demo_sphere(const model::Robot& robot, double duration);

/// The whole report of the demo run. Throws InputError if the robot is not a 3-segment one.
app::ReportData make_demo_report(const model::Robot& robot, const DemoReportOptions& options = {});

}  // namespace tendril::testing
