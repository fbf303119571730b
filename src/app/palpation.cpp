// Force-regulated palpation scans on the simulated robot (include/tendril/app/palpation.hpp).

#include "tendril/app/palpation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hybrid_common.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/model/error.hpp"

namespace tendril::app {

namespace {

bool is_unit(const Vec3& a) { return std::abs(a.norm() - 1.0) < 1e-9; }

// The probe frame in the frame of the last segment's end disk: the tool offsets after it.
Pose probe_offset(const model::Robot& robot) {
  const int last = robot.segment_stages().back();
  Pose X;
  for (int i = last + 1; i < robot.num_stages(); ++i) {
    const model::Stage& st = robot.stage(i);
    if (st.type != model::StageType::kToolOffset) {
      throw InputError("palpation: only tool offsets may follow the last segment (stage '" + st.name + "')");
    }
    X = X * st.tool.X;
  }
  return X;
}

using detail::Polyline;

}  // namespace

std::vector<Vec3> raster_path(const Vec3& centre, const Vec3& a_in, const Vec3& b_in, double length_a,
                              double length_b, int lines) {
  if (lines < 1) throw InputError("raster path: needs at least one line");
  if (!(length_a > 0.0) || !(length_b >= 0.0) || !std::isfinite(length_a) || !std::isfinite(length_b)) {
    throw InputError("raster path: lengths must be positive and finite");
  }
  if (!centre.allFinite() || !(a_in.norm() > 0.0) || !(b_in.norm() > 0.0)) {
    throw InputError("raster path: centre and directions must be finite, directions non-zero");
  }
  const Vec3 a = a_in.normalized();
  const Vec3 b = (b_in - a * a.dot(b_in));
  if (!(b.norm() > 1e-9 * b_in.norm())) throw InputError("raster path: directions are parallel");
  const Vec3 bu = b.normalized();
  std::vector<Vec3> out;
  for (int l = 0; l < lines; ++l) {
    const double y = lines == 1 ? 0.0 : -0.5 * length_b + length_b * l / (lines - 1);
    const double x0 = (l % 2 == 0 ? -0.5 : 0.5) * length_a;
    out.push_back(centre + x0 * a + y * bu);
    out.push_back(centre - x0 * a + y * bu);
  }
  return out;
}

bool PalpationScanOptions::is_valid(const model::Robot& robot, std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = "palpation: " + w;
    return false;
  };
  if (psi0.size() != robot.num_psi() || !psi0.allFinite()) {
    return fail("psi0 must have " + std::to_string(robot.num_psi()) + " finite values");
  }
  if (!is_unit(push_direction)) return fail("push_direction must be a unit vector");
  if (!(force > 0.0) || !std::isfinite(force)) return fail("force must be positive");
  if (path.size() < 2) return fail("path needs at least two waypoints");
  for (const Vec3& p : path) {
    if (!p.allFinite()) return fail("path waypoints must be finite");
  }
  for (double v : {speed, approach_speed, transit_speed, max_approach_time, probe_radius, force_rate,
                   joint_rate, motion_gain}) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return fail("speeds, times, probe_radius, rates and motion_gain must be positive");
    }
  }
  if (!(engage_fraction > 0.0 && engage_fraction <= 1.0)) return fail("engage_fraction must be in (0, 1]");
  if (!(settle_time >= 0.0)) return fail("settle_time must be >= 0");
  const double ratio = joint_rate / force_rate;
  if (std::abs(ratio - std::round(ratio)) > 1e-9) return fail("force_rate must divide joint_rate");
  std::string w;
  if (!hybrid.is_valid(&w) || !sensing.is_valid(&w)) return fail(w);
  if (robot.segment_stages().size() != 1) return fail("scans need a robot with one continuum segment");
  return true;
}

PalpationScanResult run_palpation_scan(const model::Robot& robot, const PalpationScanOptions& o,
                                       std::uint64_t seed) {
  std::string why;
  if (!o.is_valid(robot, &why)) throw InputError(why);
  const Pose X_disk_probe = probe_offset(robot);
  sim::PlantOptions po = o.plant;
  po.statics.probe_radius = o.probe_radius;
  po.tip_force_torque = o.source == control::WrenchSource::kSensor || po.tip_force_torque;
  sim::Plant plant(robot, po, seed);
  int tracker = -1;
  const std::string tracker_name = "tracker." + robot.stage(robot.segment_stages().back()).name;
  for (size_t k = 0; k < plant.trackers().size(); ++k) {
    if (plant.trackers()[k].name == tracker_name) tracker = static_cast<int>(k);
  }
  if (tracker < 0) throw InputError("palpation: the plant has no tracker on the end disk (" + tracker_name + ")");

  control::HybridController hc(robot, o.hybrid);
  std::vector<const statics::UncertaintyTable*> tables;
  if (o.table) tables.push_back(o.table);
  control::IntrinsicWrenchSensor sensor(robot, o.sensing, tables);
  kinematics::Workspace ws(robot);
  const int m = robot.num_q();
  const VecX no_lambda = VecX::Zero(m);

  hc.reset(o.psi0);
  VecX q_cmd = hc.joint_command(no_lambda);
  const double dt = 1.0 / o.joint_rate;
  // Homing, as the runner's simulation does: drive to q and settle (not part of the scan).
  plant.set_position_commands(q_cmd);
  const int settle_ticks = static_cast<int>(std::lround(1.5 / dt));
  for (int k = 0; k < settle_ticks; ++k) {
    plant.write(-1.5 + k * dt, dt);
    plant.step(dt);
  }

  const int force_div = static_cast<int>(std::lround(o.joint_rate / o.force_rate));
  const int record_div = std::max(1, static_cast<int>(std::lround(o.joint_rate / po.tracker.rate)));
  const double dt_force = force_div * dt;
  const Vec3 push = o.push_direction;
  const control::ContactDescription contact = detail::pressing_contact("point", push, Vec3::UnitZ());
  statics::ContactPrior prior = control::contact_prior(contact);
  Vec6 w_ref = Vec6::Zero();
  Vec6 w_sensed = Vec6::Zero();
  Vec6 t_des = Vec6::Zero();
  VecX tau(m);
  double f_sensed = 0.0;

  enum class Phase { kApproach, kSettle, kScan, kDone };
  Phase phase = Phase::kApproach;
  Polyline route;
  double t_phase = 0.0;
  PalpationScanResult res;
  res.min_true_force = std::numeric_limits<double>::infinity();
  double sum_true = 0.0, sum_sensed = 0.0;
  int n_engaged = 0;
  const double path_length = [&] {
    double L = 0.0;
    for (size_t i = 1; i < o.path.size(); ++i) L += (o.path[i] - o.path[i - 1]).norm();
    return L;
  }();
  const double max_time = o.max_approach_time + o.settle_time + 60.0 + 3.0 * path_length / o.speed;
  const int max_ticks = static_cast<int>(max_time / dt);

  for (int k = 0; k < max_ticks && phase != Phase::kDone; ++k) {
    const double t = k * dt;
    plant.read(t, dt);
    if (k % force_div == 0) {
      const Pose& X_tip = kinematics::forward_kinematics(robot, ws, hc.psi());
      if (o.source == control::WrenchSource::kEstimator) {
        plant.joint_efforts(tau);
        tau = -tau;  // tension-positive load cells -> push-positive actuation forces (statics)
        w_sensed = sensor.update(hc.psi(), hc.state().psi_dot, tau, prior);
      } else {
        const Mat3 R_disk = X_tip.R * X_disk_probe.R.transpose();
        const Vec3 p_disk = X_tip.p - R_disk * X_disk_probe.p;
        w_sensed = detail::tip_sensor_wrench(plant, robot.X_WB().R, p_disk, X_tip.p);
      }
      f_sensed = -w_sensed.head<3>().dot(push);
      t_des.setZero();
      switch (phase) {
        case Phase::kApproach:
          t_des.head<3>() = o.approach_speed * push;
          if (f_sensed >= o.engage_fraction * o.force) {
            hc.engage(contact);
            res.touched = true;
            phase = Phase::kSettle;
            t_phase = t;
            // Route: from where the tip is (tangent plane) to the path start, then the path.
            std::vector<Vec3> pts;
            pts.push_back(X_tip.p);
            pts.insert(pts.end(), o.path.begin(), o.path.end());
            route.build(pts);
          } else if (t > o.max_approach_time) {
            phase = Phase::kDone;
          }
          break;
        case Phase::kSettle:
          if (t - t_phase >= o.settle_time) {
            phase = Phase::kScan;
            t_phase = t;
          }
          break;
        case Phase::kScan: {
          // Transit to the path start, then the path, at their speeds.
          const double lead = route.s.size() > 1 ? route.s[1] : 0.0;
          const double el = t - t_phase;
          const double s = el * o.transit_speed < lead ? el * o.transit_speed
                                                        : lead + (el - lead / o.transit_speed) * o.speed;
          if (s >= route.length()) {
            phase = Phase::kDone;
            break;
          }
          Vec3 p_path, dir;
          route.at(s, p_path, dir);
          const double v = s < lead ? o.transit_speed : o.speed;
          t_des.head<3>() = v * dir + o.motion_gain * (p_path - X_tip.p);
          break;
        }
        case Phase::kDone: break;
      }
      w_ref.setZero();
      if (hc.engaged()) w_ref.head<3>() = -o.force * push;
      const VecX& lambda = o.source == control::WrenchSource::kEstimator ? sensor.lambda() : no_lambda;
      const VecX& q = hc.update(t_des, w_ref, w_sensed, dt_force, lambda);
      try {
        plant.set_position_commands(q);
      } catch (const InputError&) {
        ++res.rejected_commands;  // outside the joint limits: the last safe setpoints stay
      }
    }
    plant.write(t, dt);
    plant.step(dt);
    if (!plant.equilibrium().converged) ++res.plant_failures;
    if (phase == Phase::kScan && k % record_div == 0) {
      Pose X_WS;
      const bool valid = plant.tracker_pose(tracker, X_WS);
      const sim::StaticsResult& eq = plant.equilibrium();
      const double f_true = -eq.probe_force_W.dot(push);
      res.min_true_force = std::min(res.min_true_force, f_true);
      if (!(f_true > 0.0)) ++res.lost_contact_samples;
      sum_true += f_true;
      sum_sensed += f_sensed;
      ++n_engaged;
      if (valid) {
        res.samples.push_back({(X_WS * X_disk_probe).p, f_sensed});
        res.true_position.push_back(eq.tip.p);
        res.true_force.push_back(f_true);
      }
    }
    res.simulated_time = t + dt;
  }
  if (n_engaged > 0) {
    res.mean_true_force = sum_true / n_engaged;
    res.mean_sensed_force = sum_sensed / n_engaged;
  } else {
    res.min_true_force = 0.0;
  }
  return res;
}

}  // namespace tendril::app
