#pragma once
// One collision trial without files: a collision scenario (built-in or loaded) run on the plant
// with its online detector (sensing.collision), optionally with other obstacles, another seed
// or other detector options, returning per segment what the plant did (ground truth) and what
// the detector found. The building block of Monte-Carlo experiments (collision-stats,
// contact-estimation); `tendril run` of the same scenario gives the same numbers.
//
//   app::CollisionTrialOptions o;
//   o.seed = app::derive_seed(seed, trial);
//   o.obstacles = {sphere};                    // replaces the scenario's obstacles
//   const app::CollisionTrialResult r = app::run_collision_trial(
//       app::resolve_scenario("collision-seg2"), o);
//   r.segments[1].detected, r.segments[1].latency_s, r.segments[1].estimate.sigma ...

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tendril/app/scenario.hpp"
#include "tendril/sensing/collision.hpp"

namespace tendril::app {

/// The detector options of a scenario's sensing.collision section, as `tendril run` builds them
/// (the tracker error model from plant.tracker, the filter rate from rates.tracker); what
/// `tendril analyze collision --scenario` runs on a log. Throws InputError for options the
/// detector rejects.
sensing::CollisionOptions scenario_detector_options(const Scenario& scenario);

struct CollisionTrialOptions {
  std::optional<std::uint64_t> seed;               ///< replaces the scenario's seed
  std::optional<std::vector<ObstacleSpec>> obstacles;  ///< replaces its obstacles (empty: free motion)
  std::optional<double> duration;                  ///< replaces its duration [s]
  /// Replaces the detector options the scenario's sensing.collision section gives (thresholds,
  /// filter, Q, reaction, combination); the tracker model and rates stay the scenario's unless
  /// set here. Detection is enabled whatever the scenario says.
  std::optional<sensing::CollisionOptions> detector;
};

/// One segment after a trial. Times are run times [s]; NaN where there is no value.
struct CollisionTrialSegment {
  std::string name;
  // Plant (ground truth)
  bool contact = false;          ///< the plant touched this segment during the run
  double contact_time = 0.0;     ///< first touch
  double sigma_true = 0.0;       ///< arc length of the first touch [m]
  int disk_true = -1;            ///< nearest disk of sigma_true (0 = base disk)
  int impacts = 0;               ///< onsets of contact (at the record rate)
  // Detector
  bool smd_detected = false, jfd_detected = false;
  double smd_time = 0.0, jfd_time = 0.0;
  int smd_detections = 0;        ///< with rearm_s > 0, every detection counts
  bool detected = false;         ///< the combined detector fired
  double detect_time = 0.0;
  double latency_s = 0.0;        ///< detect_time - contact_time (NaN unless both, in that order)
  sensing::SegmentRole role = sensing::SegmentRole::kFree;
  bool located = false;          ///< estimate.valid
  sensing::ContactEstimate estimate;  ///< Algorithm 5 (mean SMD per guessed disk, sigma, std)
  double max_ratio_free = 0.0;   ///< largest mu_b / epsilon away from any contact
};

struct CollisionTrialResult {
  std::uint64_t seed = 0;
  std::vector<CollisionTrialSegment> segments;  ///< chain order
  bool any_contact = false;
  double first_contact_time = 0.0;  ///< [s] (NaN without contact)
  int false_alarms = 0;             ///< SMD detections with no plant contact in the second before
  bool whole_arm = false;
  std::vector<sensing::CollisionEvent> events;
  std::map<std::string, double> metrics;  ///< every metric of the run (docs/experiments.md)
  double wall_time_s = 0.0;
};

/// Runs the trial. Throws InputError for a scenario or obstacle the robot or plant cannot run,
/// std::runtime_error for a failure during the run. Deterministic in (scenario, options).
CollisionTrialResult run_collision_trial(const Scenario& scenario,
                                         const CollisionTrialOptions& options = {});

}  // namespace tendril::app
