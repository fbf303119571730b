#pragma once
// The loop runner: executes a scenario against a robot through the hal interface at several
// rates at once (joint loop, configuration feedback, tracker, force loop, master input),
// records every signal, computes metrics and checks, and writes the run folder.
//
// One tick (DESIGN.md "One control tick"), at the joint rate:
//   input (trajectory Psi_d(t), or master -> Alg. 1 -> Alg. 2 -> redundancy -> fixture ->
//   resolved rates) -> CSC correction at the configuration rate (III.1-III.8) -> q(Psi_cmd)
//   -> compensation -> hal write -> plant step -> hal read -> record.
// The tick allocates nothing; buffers are sized before the loop starts.

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "tendril/app/scenario.hpp"
#include "tendril/hal/robot_interface.hpp"
#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::app {

/// Ground truth of a simulated robot, for recording, metrics and the report only: it never
/// reaches a controller or an estimator.
struct PlantTruth {
  struct Contact {
    int segment = 0;         ///< index among the segments (0-based)
    double sigma = 0.0;      ///< arc length on that segment [m]
    Vec3 p_W = Vec3::Zero(); ///< contact point [m]
    Vec3 f_W = Vec3::Zero(); ///< force on the robot [N]
  };
  std::vector<Pose> X_W_segment_base;  ///< per segment: base disk frame
  std::vector<Pose> X_W_segment_end;   ///< per segment: end disk frame
  Pose X_W_tip;
  std::vector<std::vector<Vec3>> centrelines;  ///< per segment, base to end [m]
  std::vector<Contact> contacts;
  VecX line_force_robot;   ///< robot-side backbone forces [N] (m)
  bool converged = true;
  double residual = 0.0;
  Vec3 probe_force_W = Vec3::Zero();  ///< force of the obstacles on the probe sphere [N]
  double probe_gap = 0.0;             ///< smallest signed gap of the probe sphere [m] (inf: none)
};

/// A simulated robot as the runner sees it: the hal interface plus ground truth.
class Simulation {
 public:
  virtual ~Simulation() = default;
  virtual hal::RobotInterface& robot() = 0;
  /// Brings the robot to rest at joint positions q before the run starts (cold solve).
  virtual void initialize(const Eigen::Ref<const VecX>& q) = 0;
  /// Time-scheduled parts of the scenario (obstacles appearing, a tip weight) at time t.
  virtual void schedule(double t) = 0;
  /// Advances the simulated robot by dt after the commands were written.
  virtual void step(double dt) = 0;
  /// Ground truth of the last step; `out` keeps its sizes between calls.
  virtual void truth(PlantTruth& out) const = 0;
};

/// The simulation a scenario asks for (the plant of the `sim` layer with the scenario's
/// options, environment and sensors).
std::unique_ptr<Simulation> make_simulation(const model::Robot& robot, const Scenario& scenario);

struct RunOptions {
  std::filesystem::path out_dir;  ///< empty: runs/<scenario>-<time>
  bool quiet = false;             ///< no progress bar
  bool real_time = false;         ///< pace the loop on the wall clock
  bool write_report = true;
  bool write_files = true;        ///< false: metrics only (experiment sweeps)
};

struct CheckResult {
  std::string name;
  bool ok = false;
  double value = 0.0;
  double limit = 0.0;
};

struct RunResult {
  std::string scenario;
  std::uint64_t seed = 0;
  std::map<std::string, double> metrics;
  std::vector<CheckResult> checks;
  std::filesystem::path dir;       ///< the run folder (empty without files)
  double wall_time_s = 0.0;
  double simulated_time_s = 0.0;
  int overruns = 0;                ///< real-time ticks that missed their deadline
  double period_jitter_s = 0.0;    ///< real time: RMS deviation of the tick period
  std::vector<std::string> events;
  bool all_checks_ok() const;
};

/// Runs a scenario with its own simulation. Throws InputError for a scenario the robot cannot
/// run (bad sizes, unknown names); a failure during the run throws std::runtime_error, and no
/// half-written run folder is left behind either way.
RunResult run_scenario(const Scenario& scenario, const RunOptions& options);

/// Runs a scenario against a given simulation (tests, custom set-ups).
RunResult run_scenario(const Scenario& scenario, const model::Robot& robot, Simulation& sim,
                       const RunOptions& options);

/// summary.json text for a result (INTERFACES.md): scenario, seed, metrics, checks.
std::string summary_json(const RunResult& result);

}  // namespace tendril::app
