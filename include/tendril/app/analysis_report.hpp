#pragma once
// The report of an offline collision analysis (`tendril analyze collision --out DIR`): the
// robot replayed at the log's commanded Psi with the estimated contacts, per segment the SMD
// (mu_b against epsilon) and, with load cells, the JFD (chi against xi) with the detector's
// events, and a table of the detections. docs/analyze.md.
//
//   const sensing::CollisionLog log = sensing::read_collision_log_file(robot, "trial.csv");
//   const sensing::CollisionAnalysis a = sensing::analyze_collision_log(robot, log, options);
//   app::write_report(app::collision_analysis_report(robot, log, a), "analysis/");

#include "tendril/app/report.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sensing/collision_log.hpp"

namespace tendril::app {

/// The report data of an analysis of `log` (the same robot). frame_rate: replay frames per
/// second of log time (the log's rows nearest to it). Throws InputError for frame_rate <= 0.
ReportData collision_analysis_report(const model::Robot& robot, const sensing::CollisionLog& log,
                                     const sensing::CollisionAnalysis& analysis, double frame_rate = 25.0);

}  // namespace tendril::app
