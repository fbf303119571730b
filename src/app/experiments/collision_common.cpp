#include "experiments/collision_common.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "collision_monitor.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/math/trajectory.hpp"
#include "tendril/model/error.hpp"
#include "tendril/sensing/synthetic.hpp"
#include "tendril/sim/plant.hpp"
#include "tendril/statics/actuation.hpp"
#include "tendril/statics/workspace.hpp"

namespace tendril::app::experiments {

VecX desired_psi(const CollisionTrialSpec& spec, double t) {
  VecX psi(spec.psi_from.size()), psi_dot(spec.psi_from.size());
  math::quintic(spec.psi_from, spec.psi_to, 0.0, spec.duration, t, psi, psi_dot);
  return psi;
}

double body_radius(const model::Robot& robot, int segment) {
  const model::Stage& st = robot.stage(robot.segment_stages()[static_cast<size_t>(segment)]);
  return st.segment.pitch_radius + st.segment.secondary.od;  // the plant's default
}

Vec3 body_point_W(const model::Robot& robot, const VecX& psi, int segment, double sigma) {
  kinematics::Workspace ws(robot);
  kinematics::forward_kinematics(robot, ws, psi);
  const int stage = robot.segment_stages()[static_cast<size_t>(segment)];
  const model::Stage& st = robot.stage(stage);
  const Pose X_BS = kinematics::segment_frame_at(st.segment.length, psi[st.psi_offset],
                                                 psi[st.psi_offset + 1], sigma);
  return robot.X_WB().transform((kinematics::stage_base_frame(robot, ws, stage) * X_BS).p);
}

bool sphere_in_path(const model::Robot& robot, const CollisionTrialSpec& spec, int segment,
                    double sigma, double t_c, double radius, sim::Obstacle& out) {
  const double h = 1e-3;
  const Vec3 p = body_point_W(robot, desired_psi(spec, t_c), segment, sigma);
  const Vec3 v = (body_point_W(robot, desired_psi(spec, t_c + h), segment, sigma) -
                  body_point_W(robot, desired_psi(spec, t_c - h), segment, sigma)) / (2.0 * h);
  if (v.norm() < 1e-4) return false;
  out = sim::Obstacle{};
  out.kind = sim::ObstacleKind::kSphere;
  out.name = "sphere";
  out.radius = radius;
  out.center = p + (radius + body_radius(robot, segment)) * v.normalized();
  out.stiffness = 0.0;
  return true;
}

bool rod_in_path(const model::Robot& robot, const CollisionTrialSpec& spec, int segment, double sigma,
                 double t_c, double radius, sim::Obstacle& out) {
  const double h = 1e-3;
  const double L = robot.stage(robot.segment_stages()[static_cast<size_t>(segment)]).segment.length;
  const VecX psi = desired_psi(spec, t_c);
  const Vec3 p = body_point_W(robot, psi, segment, sigma);
  const Vec3 v = (body_point_W(robot, desired_psi(spec, t_c + h), segment, sigma) -
                  body_point_W(robot, desired_psi(spec, t_c - h), segment, sigma)) / (2.0 * h);
  const double s0 = std::max(0.0, sigma - 1e-3), s1 = std::min(L, sigma + 1e-3);
  const Vec3 tangent = body_point_W(robot, psi, segment, s1) - body_point_W(robot, psi, segment, s0);
  const Vec3 axis = tangent.cross(v);
  if (v.norm() < 1e-4 || axis.norm() < 1e-12) return false;
  out = sim::Obstacle{};
  out.kind = sim::ObstacleKind::kCylinder;
  out.name = "rod";
  out.radius = radius;
  out.axis = axis.normalized();
  out.center = p + (radius + body_radius(robot, segment)) * v.normalized();
  out.stiffness = 0.0;
  return true;
}

double min_body_gap(const model::Robot& robot, const CollisionTrialSpec& spec, double t0, double t1,
                    int skip_segment, double skip_sigma, double skip) {
  double gap = std::numeric_limits<double>::infinity();
  kinematics::Workspace ws(robot);
  const int nseg = static_cast<int>(robot.segment_stages().size());
  for (double t = t0; t <= t1 + 1e-9; t += 0.02) {
    const VecX psi = desired_psi(spec, t);
    kinematics::forward_kinematics(robot, ws, psi);
    for (int k = 0; k < nseg; ++k) {
      const int stage = robot.segment_stages()[static_cast<size_t>(k)];
      const model::Stage& st = robot.stage(stage);
      const double L = st.segment.length;
      for (int i = 0; i <= 20; ++i) {
        const double s = L * i / 20.0;
        if (skip >= 0.0 && k == skip_segment && std::abs(s - skip_sigma) <= skip) continue;
        const Pose X_BS = kinematics::segment_frame_at(L, psi[st.psi_offset], psi[st.psi_offset + 1], s);
        const Vec3 p = robot.X_WB().transform((kinematics::stage_base_frame(robot, ws, stage) * X_BS).p);
        for (const sim::Obstacle& ob : spec.obstacles) {
          Vec3 n;
          gap = std::min(gap, sim::obstacle_gap(ob, p, body_radius(robot, k), n));
        }
      }
    }
  }
  return gap;
}

void perturbed_chapter4(std::mt19937_64& rng, double spread, VecX& from, VecX& to) {
  sensing::chapter4_trajectory(from, to);
  std::uniform_real_distribution<double> u(-spread, spread);
  for (Eigen::Index i = 0; i < from.size(); ++i) from[i] += u(rng);
  for (Eigen::Index i = 0; i < to.size(); ++i) to[i] += u(rng);
}

namespace {

double segment_length(const model::Robot& robot, int segment) {
  return robot.stage(robot.segment_stages()[static_cast<size_t>(segment)]).segment.length;
}

}  // namespace

double place_single_contact(const model::Robot& robot, std::mt19937_64& rng, int segment, double sigma,
                            double t_min, double t_max, CollisionTrialSpec& spec, TrialWindow window) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const bool whole = window == TrialWindow::kWholeMotion;
  const double L = segment_length(robot, segment);
  for (int attempt = 0; attempt < 50; ++attempt) {
    perturbed_chapter4(rng, 8.0 * 3.14159265358979323846 / 180.0, spec.psi_from, spec.psi_to);
    const double t_c = t_min + (t_max - t_min) * u(rng);
    const double s = sigma >= 0.0 ? sigma : L * (2.0 + 5.0 * u(rng)) / 7.0;
    sim::Obstacle ob;
    spec.obstacles.clear();
    if (!rod_in_path(robot, spec, segment, s, t_c, 0.002 + 0.003 * u(rng), ob)) continue;
    spec.obstacles = {ob};
    spec.t_begin = whole ? 0.0 : std::max(0.0, t_c - 1.3);
    spec.t_end = whole ? spec.duration + 0.5 : t_c + 1.2;
    // Nothing touches before t_c, and only the chosen part of the body shortly after.
    if (min_body_gap(robot, spec, spec.t_begin, t_c - 0.05, -1, 0.0, -1.0) > 0.0 &&
        min_body_gap(robot, spec, spec.t_begin, t_c + 0.4, segment, s, 0.2 * L) > 1e-3) {
      return t_c;
    }
  }
  throw std::runtime_error("collision trial: no rod placement found on segment " + std::to_string(segment + 1));
}

bool add_contact(const model::Robot& robot, std::mt19937_64& rng, int segment, double sigma, double t_c,
                 CollisionTrialSpec& spec) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::vector<sim::Obstacle> before = spec.obstacles;
  for (int attempt = 0; attempt < 10; ++attempt) {
    sim::Obstacle ob;
    if (!rod_in_path(robot, spec, segment, sigma, t_c, 0.002 + 0.003 * u(rng), ob)) return false;
    CollisionTrialSpec only = spec;
    only.obstacles = {ob};
    if (min_body_gap(robot, only, spec.t_begin, t_c - 0.05, -1, 0.0, -1.0) > 0.0) {
      spec.obstacles.push_back(ob);
      return true;
    }
    spec.obstacles = before;
  }
  return false;
}

bool add_contact_on_plant(const model::Robot& robot, std::mt19937_64& rng, int segment, double sigma,
                          double t_c, CollisionTrialSpec& spec) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int stage = robot.segment_stages()[static_cast<size_t>(segment)];
  // The plant's centreline with the obstacles so far, every 10 ms until just after t_c.
  struct Frame {
    double t;
    std::vector<Vec3> p;
  };
  std::vector<Frame> frames;
  std::vector<double> node_sigma;  // arc length within the node's segment (-1: another segment)
  std::vector<double> node_radius;  // the body radius of the node's segment
  CollisionTrialSpec pre = spec;
  pre.t_end = t_c + 0.03;
  pre.detector.locate_contacts = false;
  pre.detector.combination = sensing::DetectorCombination::kSmd;
  double next = pre.t_begin;
  run_collision_trial(robot, pre, [&](double t, const sim::StaticsResult& eq) {
    if (node_sigma.empty()) {
      double s0 = -1.0;
      node_sigma.assign(eq.nodes.size(), -1.0);
      node_radius.assign(eq.nodes.size(), 0.0);
      for (size_t j = 0; j < eq.nodes.size(); ++j) {
        node_radius[j] = body_radius(robot, robot.stage(eq.node_stage[j]).segment_index);
        if (eq.node_stage[j] != stage) continue;
        if (s0 < 0.0) s0 = eq.node_s[j];
        node_sigma[j] = eq.node_s[j] - s0;
      }
    }
    if (t + 1e-9 < next) return;
    next += 0.01;
    Frame f{t, {}};
    f.p.reserve(eq.nodes.size());
    for (const Pose& X : eq.nodes) f.p.push_back(X.p);
    frames.push_back(std::move(f));
  });
  if (frames.size() < 3 || node_sigma.empty()) return false;
  // The point at sigma by linear interpolation between the segment's nodes.
  auto point = [&](const Frame& f, double s) {
    size_t lo = 0, hi = 0;
    bool have_lo = false;
    for (size_t j = 0; j < node_sigma.size(); ++j) {
      if (node_sigma[j] < 0.0) continue;
      if (node_sigma[j] <= s) { lo = j; have_lo = true; }
      hi = j;
      if (node_sigma[j] >= s) break;
    }
    if (!have_lo) lo = hi;
    const double a = node_sigma[hi] > node_sigma[lo] ? (s - node_sigma[lo]) / (node_sigma[hi] - node_sigma[lo]) : 0.0;
    return Vec3(f.p[lo] + std::clamp(a, 0.0, 1.0) * (f.p[hi] - f.p[lo]));
  };
  size_t i = 1;
  while (i + 1 < frames.size() && frames[i].t < t_c) ++i;
  if (i + 1 >= frames.size()) i = frames.size() - 2;
  const Frame& f0 = frames[i - 1];
  const Frame& f1 = frames[i];
  const Frame& f2 = frames[i + 1];
  const double L = robot.stage(stage).segment.length;
  const Vec3 p = point(f1, sigma);
  const Vec3 v = (point(f2, sigma) - point(f0, sigma)) / (f2.t - f0.t);
  const Vec3 tangent = point(f1, std::min(L, sigma + 1e-3)) - point(f1, std::max(0.0, sigma - 1e-3));
  const Vec3 axis = tangent.cross(v);
  if (v.norm() < 1e-4 || axis.norm() < 1e-12) return false;
  for (int attempt = 0; attempt < 10; ++attempt) {
    sim::Obstacle ob;
    ob.kind = sim::ObstacleKind::kCylinder;
    ob.name = "rod";
    ob.radius = 0.002 + 0.003 * u(rng);
    ob.axis = axis.normalized();
    ob.center = p + (ob.radius + body_radius(robot, segment)) * v.normalized();
    ob.stiffness = 0.0;
    // Clear of the plant's body (every node, with its segment's radius) until t_c - 0.05 s.
    double gap = std::numeric_limits<double>::infinity();
    for (const Frame& f : frames) {
      if (f.t > t_c - 0.05) break;
      for (size_t j = 0; j < f.p.size(); ++j) {
        Vec3 n;
        gap = std::min(gap, sim::obstacle_gap(ob, f.p[j], node_radius[j], n));
      }
    }
    if (gap > 0.0) {
      spec.obstacles.push_back(ob);
      return true;
    }
  }
  return false;
}

namespace {

// The scenario every collision trial's tracker and detector come from, before the overrides: the
// built-in collision scenarios' base, collision-free (scenarios/collision-free.yaml), whose
// detector is the one measured on collision-stats (docs/collision-experiments.md): Algorithm 5
// with the elastic contact model on segments 1 and 2, both models on segment 3, d0 left out of
// the estimate and the instant the earlier of the SMD's onset and the foot of the JFD's ramp.
// Its resolved text is in SI units, so the overrides are too. Only its tracker and detector are
// used (the trial harness has its own motion and obstacles).
constexpr const char* kCollisionTrialBase = "collision-free";

// The collision-trial scenario (collision-free) with the experiment's overrides, which must be plant.tracker.*
// (and sensing.collision.* with detector_keys).
Scenario trial_scenario(const ExperimentOptions& options, bool detector_keys) {
  for (const std::string& o : options.overrides) {
    if (o.rfind("plant.tracker.", 0) != 0 && !(detector_keys && o.rfind("sensing.collision.", 0) == 0)) {
      throw InputError("--set " + o + ": this experiment takes only plant.tracker.*" +
                       std::string(detector_keys ? " and sensing.collision.*" : "") +
                       " overrides (SI units)");
    }
  }
  return load_scenario_yaml(resolve_scenario(kCollisionTrialBase).text, "collision trial", ".", options.overrides);
}

// The plant's tracker of a collision-trial scenario (which must have one).
sim::TrackerOptions trial_tracker(const Scenario& sc) {
  const TrackerSpec& t = sc.plant.tracker;
  if (!t.enabled) throw InputError("--set plant.tracker.enabled: the collision experiments need the tracker");
  sim::TrackerOptions o;
  o.rate = sc.rates.tracker;
  o.jitter_rms_position = t.jitter_position_rms;
  o.jitter_rms_angle = t.jitter_angle_rms;
  o.total_rms_position = std::hypot(t.bias_position_rms, t.jitter_position_rms);
  o.total_rms_angle = std::hypot(t.bias_angle_rms, t.jitter_angle_rms);
  o.latency = t.latency;
  o.dropout_probability = t.dropout_rate;
  o.five_dof = t.five_dof;
  return o;
}

}  // namespace

sim::TrackerOptions tracker_from_overrides(const ExperimentOptions& options, bool detector_keys) {
  return trial_tracker(trial_scenario(options, detector_keys));
}

sensing::CollisionOptions detector_from_overrides(const ExperimentOptions& options) {
  const Scenario sc = trial_scenario(options, true);
  trial_tracker(sc);  // the tracker's checks: the detector needs it
  return collision_options(sc);
}

sensing::TrackerErrorModel tracker_error_model(const sim::TrackerOptions& tracker) {
  sensing::TrackerErrorModel m;
  m.jitter_position = tracker.jitter_rms_position;
  m.jitter_angle = tracker.jitter_rms_angle;
  m.bias_position = tracker.bias_rms_position();
  m.bias_angle = tracker.bias_rms_angle();
  return m;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double x = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<size_t>(std::floor(x));
  const size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (x - static_cast<double>(i)) * (v[j] - v[i]);
}

CollisionTrialOutcome run_collision_trial(const model::Robot& robot, const CollisionTrialSpec& spec,
                                          const PlantObserver& observer) {
  sim::PlantOptions po;
  po.tracker = spec.tracker;
  po.obstacles = spec.obstacles;
  po.tip_force_torque = false;
  sim::Plant plant(robot, po, spec.seed);
  kinematics::Workspace ws(robot);
  statics::StaticsWorkspace sws(robot);
  sensing::CollisionDetector det(robot, spec.detector);
  const int nseg = static_cast<int>(robot.segment_stages().size());
  const int n = robot.num_psi();
  const double dt = 1.0 / po.servo.rate;
  const int div = std::max(1, static_cast<int>(std::lround(po.servo.rate / po.tracker.rate)));
  const bool feed_jfd = spec.detector.combination != sensing::DetectorCombination::kSmd;
  const int div_force = std::max(1, static_cast<int>(std::lround(po.servo.rate / spec.force_rate)));
  VecX effort = VecX::Zero(robot.num_q());

  VecX psi(n), psi_dot(n);
  VecX eps = VecX::Zero(robot.num_q());
  auto command = [&](double t, bool refresh) {
    math::quintic(spec.psi_from, spec.psi_to, 0.0, spec.duration, t, psi, psi_dot);
    VecX q = kinematics::inverse_position(robot, ws, psi);
    if (refresh) eps = statics::compensation(robot, sws, psi, Vec6::Zero(), VecX(), {});
    q += eps;
    plant.set_position_commands(q);
  };
  // Settle at the start configuration (the plant starts straight).
  command(spec.t_begin, true);
  const int settle = std::max(1, static_cast<int>(std::lround(spec.settle_s / dt / div))) * div;
  for (int k = 0; k < settle; ++k) {
    plant.write(0.0, dt);
    plant.step(dt);
  }

  CollisionTrialOutcome out;
  out.segments.resize(static_cast<size_t>(nseg));
  std::vector<Pose> X_MB(static_cast<size_t>(nseg)), X_MG(static_cast<size_t>(nseg));
  std::vector<Pose> sensors(static_cast<size_t>(nseg + 1));
  const int ticks = static_cast<int>(std::lround((spec.t_end - spec.t_begin) / dt));
  for (int k = 0; k < ticks; ++k) {
    const double t = spec.t_begin + k * dt;
    command(t, k % div == 0);
    plant.write(t, dt);
    plant.step(dt);
    plant.read(t + dt, dt);
    const sim::StaticsResult& eq = plant.equilibrium();
    if (!eq.converged) {
      if (out.plant_failures == 0) out.first_failure_time = t + dt;
      ++out.plant_failures;
    }
    if (observer) observer(t + dt, eq);
    for (const sim::ContactResult& c : eq.contacts) {
      if (c.stage < 0) continue;
      const int s = robot.stage(c.stage).segment_index;
      CollisionTrialOutcome::Segment& seg = out.segments[static_cast<size_t>(s)];
      seg.max_contact_force = std::max(seg.max_contact_force, c.normal_force);
      if (seg.touched) continue;
      seg.touched = true;
      seg.contact_time = t + dt;
      seg.contact_sigma = c.sigma;
      if (out.first_touched < 0) {
        out.first_touched = s;
        out.first_contact_time = t + dt;
      }
    }
    if (feed_jfd && (k + 1) % div_force == 0) {
      // A load-cell sample (as the runner's collision monitor: tension positive on the hal,
      // push positive in the statics layer), with the command and model forces of its instant.
      math::quintic(spec.psi_from, spec.psi_to, 0.0, spec.duration, t + dt, psi, psi_dot);
      plant.joint_efforts(effort);
      effort = -effort;
      const MatX& J = kinematics::joint_jacobian(robot, ws, psi);
      const VecX& tau_model = statics::actuation_forces(robot, sws, psi, Vec6::Zero());
      det.update_forces(t + dt, psi, psi_dot, J, effort, tau_model);
      for (int s = 0; s < nseg; ++s) {
        const sensing::JfdSegment& j = det.jfd().state().segments[static_cast<size_t>(s)];
        if (j.xi > 0.0) {
          double& r = out.segments[static_cast<size_t>(s)].max_jfd_ratio;
          r = std::max(r, j.chi / j.xi);
        }
      }
    }
    if ((k + 1) % div != 0) continue;
    // A tracker sample: the command of its instant, base and end disk readings per segment.
    const double ts = t + dt;
    math::quintic(spec.psi_from, spec.psi_to, 0.0, spec.duration, ts, psi, psi_dot);
    bool ok = true;
    for (int j = 0; j <= nseg; ++j) ok = plant.tracker_pose(j, sensors[static_cast<size_t>(j)]) && ok;
    if (!ok) continue;
    for (int s = 0; s < nseg; ++s) {
      X_MB[static_cast<size_t>(s)] = sensors[static_cast<size_t>(s)];
      X_MG[static_cast<size_t>(s)] = sensors[static_cast<size_t>(s + 1)];
    }
    det.update_tracker(ts, psi, psi_dot, X_MB, X_MG);
    for (int s = 0; s < nseg; ++s) {
      const sensing::SmdSample& m = det.smd(s).last();
      if (m.valid && m.enabled && m.epsilon > 0.0) {
        double& r = out.segments[static_cast<size_t>(s)].max_ratio;
        r = std::max(r, m.mu_b / m.epsilon);
      }
      double& c = out.segments[static_cast<size_t>(s)].max_cusum;
      c = std::max(c, m.cusum);
      if (const sensing::DisplacementDrift* d = det.displacement(s)) {
        double& r = out.segments[static_cast<size_t>(s)].max_displacement_ratio;
        const sensing::DisplacementSample& ds = d->state().last;
        const double v = ds.tested ? ds.d / d->threshold() : 0.0;
        r = std::isnan(r) ? v : std::max(r, v);
      }
    }
  }
  det.finish(spec.t_end);
  for (int s = 0; s < nseg; ++s) out.segments[static_cast<size_t>(s)].detection = det.segments()[static_cast<size_t>(s)];
  out.events = det.events();
  return out;
}

}  // namespace tendril::app::experiments
