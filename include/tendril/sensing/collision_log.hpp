#pragma once
// Offline collision analysis of recorded data (`tendril analyze collision`): reads a CSV log
// of time, commanded Psi, tracker poses of the base and end disks and, optionally, load-cell
// forces (format: docs/analyze.md), and runs the online CollisionDetector on it sample by
// sample (the same code path as a live run).

#include <iosfwd>
#include <string>
#include <vector>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sensing/collision.hpp"

namespace tendril::sensing {

/// A parsed log. Poses are in the tracker frame M; quaternions are normalised on reading.
struct CollisionLog {
  std::string source;
  std::vector<double> t;                ///< [s], strictly increasing
  std::vector<VecX> psi;                ///< commanded Psi (n) per sample
  std::vector<Pose> base;               ///< base sensor per sample
  std::vector<std::vector<Pose>> end;   ///< per sample, per segment: end-disk sensor
  bool has_forces = false;              ///< load-cell columns present
  bool has_model_forces = false;        ///< model-force columns present
  std::vector<VecX> tau_lc, tau_model;  ///< per sample (m), when present
  double rate_hz = 0.0;                 ///< from the median time step
};

/// The column names a log for this robot uses, in the documented order.
std::vector<std::string> collision_log_columns(const model::Robot& robot, bool forces,
                                               bool model_forces);

/// Parses a CSV log. Throws InputError "<source>:<line>:<column>: <what>" naming the line and
/// column (1-based) at fault: unknown or missing columns, bad numbers, short rows, time not
/// increasing, degenerate quaternions.
CollisionLog read_collision_log(const model::Robot& robot, std::istream& in,
                                const std::string& source);

/// Writes a log in the documented format (17 significant digits; the header names columns).
void write_collision_log(const model::Robot& robot, const CollisionLog& log, std::ostream& out);

/// Reads a log file; throws InputError when it cannot be opened or is invalid.
CollisionLog read_collision_log_file(const model::Robot& robot, const std::string& path);

/// Summary of a series of values.
struct SeriesSummary {
  int samples = 0;
  double mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;
  double max_time = 0.0;  ///< instant of the maximum [s]
};

struct SegmentAnalysis {
  std::string name;
  SeriesSummary smd;        ///< mu_b over the enabled samples [m]
  SeriesSummary smd_raw;    ///< mu of IV.14 over the enabled samples [m]
  SeriesSummary epsilon;    ///< threshold over the enabled samples [m]
  SeriesSummary jfd;        ///< chi over the force samples [N m] (samples = 0 without forces)
  double enabled_from = 0.0, enabled_to = 0.0;  ///< first and last enabled instants [s]
  SegmentCollision collision;
  /// The series behind the summaries, for plots. Per filtered SMD sample: its instant (the
  /// filter's, lag removed) [s], mu_b and epsilon [m] (NaN while the gate is closed) and the
  /// CUSUM S. Per log row with load cells (CollisionLog::t): chi and xi [N m]; empty without.
  std::vector<double> smd_t, mu_b_series, epsilon_series, cusum_series;
  std::vector<double> chi_series, xi_series;
};

struct CollisionAnalysis {
  std::string robot;
  std::string source;
  int samples = 0;
  double rate_hz = 0.0;
  double zeta = 0.0;      ///< gate used [rad/s]
  double lag_s = 0.0;     ///< filter lag [s]
  std::vector<SegmentAnalysis> segments;
  std::vector<CollisionEvent> events;
  bool whole_arm = false;
};

/// Runs the detector over the log. options.smd.filter.rate_hz is replaced by the log's rate.
/// Psi_dot is the central difference of the commanded Psi (one-sided at the ends). Forces
/// feed the JFD when present; without model-force columns the statics layer's free-space
/// actuation forces are the model (statics::actuation_forces at the commanded Psi).
CollisionAnalysis analyze_collision_log(const model::Robot& robot, const CollisionLog& log,
                                        CollisionOptions options);

}  // namespace tendril::sensing
