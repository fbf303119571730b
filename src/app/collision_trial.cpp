#include "tendril/app/collision_trial.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "collision_monitor.hpp"
#include "tendril/app/loop.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {

sensing::CollisionOptions scenario_detector_options(const Scenario& scenario) {
  return collision_options(scenario);
}

CollisionTrialResult run_collision_trial(const Scenario& scenario_in,
                                         const CollisionTrialOptions& options) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  const auto start = std::chrono::steady_clock::now();
  Scenario sc = scenario_in;
  if (options.seed) sc.seed = *options.seed;
  if (options.obstacles) sc.obstacles = *options.obstacles;
  if (options.duration) {
    if (!(*options.duration > 0.0)) throw InputError("collision trial: duration must be positive");
    sc.duration = *options.duration;
  }
  sc.sensing.collision.enabled = true;
  const model::Robot robot = model::resolve_robot(sc.robot);
  std::unique_ptr<Simulation> sim = make_simulation(robot, sc);
  Loop loop(sc, robot, *sim, options.detector ? &*options.detector : nullptr);
  for (int k = 0; k < loop.num_ticks(); ++k) loop.tick(k);
  const RunResult run = loop.finish();

  CollisionTrialResult out;
  out.seed = sc.seed;
  out.metrics = run.metrics;
  auto metric = [&](const std::string& key) {
    const auto it = run.metrics.find(key);
    return it == run.metrics.end() ? kNaN : it->second;
  };
  const sensing::CollisionDetector& det = loop.collision()->detector();
  out.first_contact_time = kNaN;
  for (int s = 0; s < robot.num_segments(); ++s) {
    const model::Stage& st = robot.stage(robot.segment_stages()[static_cast<size_t>(s)]);
    const sensing::SegmentCollision& c = det.segments()[static_cast<size_t>(s)];
    CollisionTrialSegment g;
    g.name = st.name;
    g.contact_time = metric("contact.true_time_s." + g.name);
    g.contact = std::isfinite(g.contact_time);
    g.sigma_true = metric("contact.sigma_true_m." + g.name);
    if (g.contact) {
      const int intervals = std::max(1, st.segment.disks - 1);
      g.disk_true = static_cast<int>(std::lround(g.sigma_true / st.segment.length * intervals));
      if (!(out.first_contact_time <= g.contact_time)) out.first_contact_time = g.contact_time;
    }
    g.impacts = static_cast<int>(metric("contact.impacts." + g.name));
    g.smd_detected = c.smd_detected;
    g.smd_time = c.smd_detected ? metric("smd.detect_time_s." + g.name) : kNaN;  // the first
    g.jfd_detected = c.jfd_detected;
    g.jfd_time = c.jfd_detected ? c.jfd_time : kNaN;
    const double nd = metric("smd.detections." + g.name);
    g.smd_detections = std::isfinite(nd) ? static_cast<int>(nd) : 0;
    g.detected = c.collision;
    g.detect_time = c.collision ? c.time : kNaN;
    g.latency_s = g.detected && g.contact && g.detect_time >= g.contact_time
                      ? g.detect_time - g.contact_time
                      : kNaN;
    g.role = c.role;
    g.located = c.located && c.estimate.valid;
    g.estimate = c.estimate;
    const double mr = metric("smd.max_ratio_free." + g.name);
    g.max_ratio_free = std::isfinite(mr) ? mr : 0.0;
    out.segments.push_back(std::move(g));
  }
  out.any_contact = std::isfinite(out.first_contact_time);
  const double fa = metric("smd.false_alarms");
  out.false_alarms = std::isfinite(fa) ? static_cast<int>(fa) : 0;
  out.whole_arm = det.whole_arm();
  out.events = det.events();
  out.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

}  // namespace tendril::app
