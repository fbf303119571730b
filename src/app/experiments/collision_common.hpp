#pragma once
// Shared parts of the collision experiments (collision-stats, contact-estimation): one
// collision trial on the plant with the sensing layer's CollisionDetector fed from the plant's
// tracker, trajectories around the Ch. IV motion, and obstacles placed in the path of a chosen
// point of the body. Allocates; not for a control tick.

#include <cstdint>
#include <functional>
#include <initializer_list>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "tendril/app/experiment.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sensing/collision.hpp"
#include "tendril/sim/environment.hpp"
#include "tendril/sim/sensors.hpp"
#include "tendril/sim/statics.hpp"

namespace tendril::app::experiments {

/// One trial: a rest-to-rest quintic Psi_d(t) from psi_from to psi_to over [0, duration] under
/// joint control with actuation compensation, run on the plant from t_begin (the plant first
/// settles at Psi_d(t_begin)) to t_end, the detector fed at the tracker rate.
struct CollisionTrialSpec {
  VecX psi_from, psi_to;
  double duration = 5.0;     ///< of the quintic [s]
  double t_begin = 0.0;      ///< [s]
  double t_end = 5.5;        ///< [s]
  double settle_s = 0.3;     ///< plant settling at Psi_d(t_begin) before the trial [s]
  std::vector<sim::Obstacle> obstacles;
  sim::TrackerOptions tracker;
  std::uint64_t seed = 1;    ///< plant noise (the tracker's installation is tracker.installation_seed)
  sensing::CollisionOptions detector;
  double force_rate = 200.0;  ///< load-cell samples to the JFD [Hz] (when the combination uses it)
};

struct CollisionTrialOutcome {
  struct Segment {
    bool touched = false;         ///< the plant reported a body contact on the segment
    double contact_time = 0.0;    ///< first contact [s]
    double contact_sigma = 0.0;   ///< its arc length [m]
    double max_contact_force = 0.0;  ///< largest normal force of an obstacle on the segment [N]
    sensing::SegmentCollision detection;
    double max_ratio = 0.0;       ///< largest mu_b / epsilon over the enabled samples
    double max_cusum = 0.0;       ///< largest CUSUM S of the SMD
    double max_jfd_ratio = 0.0;   ///< largest chi / xi of the JFD (when it is fed)
    /// Largest d / threshold of the displacement test where it was tested (NaN where it does not run).
    double max_displacement_ratio = std::numeric_limits<double>::quiet_NaN();
  };
  std::vector<Segment> segments;
  std::vector<sensing::CollisionEvent> events;
  int first_touched = -1;         ///< segment touched first (-1: none)
  double first_contact_time = 0.0;
  int plant_failures = 0;         ///< plant steps whose equilibrium did not converge
  /// The first of them [s] (infinity: none). While the plant's statics do not converge it reports
  /// no contact, so a contact trial whose plant failed before its first reported contact has no
  /// known touch instant.
  double first_failure_time = std::numeric_limits<double>::infinity();
};

/// The plant's statics failed to converge before the first reported contact of any of
/// `segments` (or one of them was never touched): while the statics do not converge the plant
/// reports no contact, so that touch instant is unknown (collision-stats leaves such contact
/// trials out: trials_invalid.plant_failure).
inline bool plant_failed_before_contact(const CollisionTrialOutcome& o, std::initializer_list<int> segments) {
  if (o.plant_failures == 0) return false;
  for (int k : segments) {
    const CollisionTrialOutcome::Segment& s = o.segments.at(static_cast<size_t>(k));
    if (!s.touched || o.first_failure_time <= s.contact_time) return true;
  }
  return false;
}

/// Called after every plant step with the instant and the equilibrium (ground truth).
using PlantObserver = std::function<void(double t, const sim::StaticsResult& eq)>;

/// Runs one trial on a copy of the plant of `robot`; the JFD is fed only when
/// spec.detector.combination uses it. `observer` (optional) sees every plant step.
CollisionTrialOutcome run_collision_trial(const model::Robot& robot, const CollisionTrialSpec& spec,
                                          const PlantObserver& observer = {});

/// Psi_d(t) of the spec's quintic.
VecX desired_psi(const CollisionTrialSpec& spec, double t);

/// World position of the centreline of segment `segment` at arc length sigma for psi (the
/// constant-curvature model) and the plant's body radius of that segment.
Vec3 body_point_W(const model::Robot& robot, const VecX& psi, int segment, double sigma);
double body_radius(const model::Robot& robot, int segment);

/// A rigid sphere of `radius` that the body at (segment, sigma) meets at time t_c moving along
/// the spec's Psi_d, touching head-on. Returns false when the point does not move at t_c.
bool sphere_in_path(const model::Robot& robot, const CollisionTrialSpec& spec, int segment,
                    double sigma, double t_c, double radius, sim::Obstacle& out);

/// A rigid rod (infinite cylinder of `radius`, the reference's obstacle) across the path of the
/// body at (segment, sigma) at time t_c: its axis is normal to the segment's tangent there and to
/// the point's velocity, and the body meets it head-on. False when the point does not move.
bool rod_in_path(const model::Robot& robot, const CollisionTrialSpec& spec, int segment, double sigma,
                 double t_c, double radius, sim::Obstacle& out);

/// Smallest gap between the obstacles and the body over [t0, t1] along Psi_d, skipping the
/// point (segment, sigma) within `skip` of arc length (skip < 0: skip nothing) [m].
double min_body_gap(const model::Robot& robot, const CollisionTrialSpec& spec, double t0, double t1,
                    int skip_segment, double skip_sigma, double skip);

/// The Ch. IV trajectory of bajo3seg with both end points moved by up to `spread` [rad] per
/// coordinate (uniform), drawn from rng.
void perturbed_chapter4(std::mt19937_64& rng, double spread, VecX& from, VecX& to);

/// The run window of a contact trial.
enum class TrialWindow {
  kAroundContact,  ///< from 1.3 s before the planned contact to 1.2 s after it
  kWholeMotion,    ///< the whole quintic and 0.5 s after, as the free-motion trials (Ch. IV)
};

/// Sets up spec for a single contact: the perturbed Ch. IV trajectory (spread 8 deg), a rod
/// (radius 2-5 mm) in the path of (segment, sigma) at a time in [t_min, t_max] (uniform)
/// clear of the rest of the body from the window's start, and the run window (`window`).
/// sigma < 0 draws it uniformly from disk 2 to the end disk. Returns the planned contact
/// time. Throws std::runtime_error when no placement is found.
double place_single_contact(const model::Robot& robot, std::mt19937_64& rng, int segment, double sigma,
                            double t_min, double t_max, CollisionTrialSpec& spec,
                            TrialWindow window = TrialWindow::kAroundContact);

/// Adds a second rod in the path of (segment, sigma) at t_c, clear of the body elsewhere
/// until then; false when none is found in a few draws.
bool add_contact(const model::Robot& robot, std::mt19937_64& rng, int segment, double sigma, double t_c,
                 CollisionTrialSpec& spec);

/// Adds a second rod in the path of (segment, sigma) at t_c on the plant's body as the
/// obstacles already in spec leave it (a pre-run of the plant with them: after the first rod
/// blocks the chain the body no longer follows Psi_d, so a rod placed on the model's path is
/// touched elsewhere or not at all). The rod's axis is normal to the plant centreline's tangent
/// there and to the point's velocity; it must clear the plant's body until t_c - 0.05 s. False
/// when the point does not move or no radius in a few draws clears.
bool add_contact_on_plant(const model::Robot& robot, std::mt19937_64& rng, int segment, double sigma,
                          double t_c, CollisionTrialSpec& spec);

/// Tracker options from the experiment's `--set` overrides, read as those of a bajo3seg
/// scenario (`plant.tracker.*`, SI units; with `detector_keys` also `sensing.collision.*`;
/// other keys are rejected), with a random installation.
sim::TrackerOptions tracker_from_overrides(const ExperimentOptions& options, bool detector_keys = false);

/// The detector's options from the same overrides: those of a bajo3seg scenario's
/// `sensing.collision` section (collision_options(), as the runner's monitor), whose tracker
/// error model follows `plant.tracker.*`. Throws InputError naming a bad key or value.
sensing::CollisionOptions detector_from_overrides(const ExperimentOptions& options);

/// The detector's error model of the tracker (SmdOptions::tracker: IV.15 gate, adaptive
/// threshold) for the plant's tracker options: the detector knows its sensor's jitter and bias.
sensing::TrackerErrorModel tracker_error_model(const sim::TrackerOptions& tracker);

/// Median and a quantile (linear interpolation) of values (NaN when empty).
double quantile(std::vector<double> values, double q);

}  // namespace tendril::app::experiments
