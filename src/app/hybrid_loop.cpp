// Hybrid motion/force control in the runner (hybrid_loop.hpp, docs/scenarios.md, docs/hybrid.md).

#include "hybrid_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>

#include <yaml-cpp/yaml.h>

#include "simulation_options.hpp"
#include "tendril/app/experiment.hpp"
#include "tendril/app/force_control.hpp"
#include "tendril/app/palpation.hpp"
#include "tendril/model/error.hpp"

namespace tendril::app {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kGram = 9.80665e-3;   // [N] per gram-force
constexpr double kPi = 3.14159265358979323846;
constexpr double kEngageGrace = 0.3;   // [s] after engaging before contact loss counts

// The cache key of a calibration: everything the calibration depends on.
std::string calibration_key(const Scenario& sc, const VecX& psi0) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "robot" << YAML::Value << sc.robot;
  e << YAML::Key << "seed" << YAML::Value << std::to_string(sc.seed);
  Scenario plant_only;
  plant_only.robot = sc.robot;
  plant_only.plant = sc.plant;
  plant_only.rates = sc.rates;
  const HybridSpec& h = sc.controller.hybrid;
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s %d %d %.17g %.17g %.17g %.17g %.17g %.17g %.17g", h.table.c_str(),
                h.force_calibration ? 1 : 0, h.capstan_friction ? 1 : 0, h.direction_band, h.scan_delta_min, h.scan_delta_max, h.scan_sweep_time,
                h.direction.x(), h.direction.y(), h.direction.z());
  e << YAML::Key << "scan" << YAML::Value << std::string(buf);
  e << YAML::Key << "psi0" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (Eigen::Index i = 0; i < psi0.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", psi0[i]);
    e << std::string(buf);
  }
  e << YAML::EndSeq;
  e << YAML::EndMap;
  // The plant section of the resolved scenario (obstacles are not part of a free-space scan).
  return std::string(e.c_str()) + "\n" + scenario_to_yaml(plant_only);
}

// A deep copy (the force calibration table is held by unique_ptr).
std::shared_ptr<HybridCalibration> copy_of(const HybridCalibration& c) {
  auto out = std::make_shared<HybridCalibration>();
  out->tables = c.tables;
  if (c.force_calibration) out->force_calibration = std::make_unique<statics::UncertaintyTable>(*c.force_calibration);
  out->scan_samples = c.scan_samples;
  out->simulated_time = c.simulated_time;
  out->force_rms_before = c.force_rms_before;
  out->force_rms_after = c.force_rms_after;
  out->capstan = c.capstan;
  out->cached = c.cached;
  return out;
}

std::string gram_label(double newton) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g g", newton / kGram);
  return buf;
}

}  // namespace

std::shared_ptr<const HybridCalibration> hybrid_calibration(const Scenario& sc, const model::Robot& robot,
                                                            const VecX& psi0) {
  static std::mutex mutex;
  static std::map<std::string, std::shared_ptr<const HybridCalibration>> cache;
  const HybridSpec& h = sc.controller.hybrid;
  auto out = std::make_shared<HybridCalibration>();
  if (h.source != "intrinsic" || h.table != "scan") return out;
  const std::string key = calibration_key(sc, psi0);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end()) {
      auto hit = copy_of(*it->second);
      hit->cached = true;
      return hit;
    }
  }
  // Free space: no obstacles, no tip weight; the tip sensor of the calibration rig.
  Scenario free = sc;
  free.obstacles.clear();
  free.plant.tip_wrench.setZero();
  sim::PlantOptions po = plant_options(free);
  po.tip_force_torque = true;
  const model::Robot probot = plant_robot(robot, sc.plant);
  int index = 0;
  for (int st : robot.segment_stages()) {
    CalibrationScanOptions scan;
    scan.segment = robot.stage(st).name;
    scan.delta_min = h.scan_delta_min;
    scan.delta_max = h.scan_delta_max;
    scan.sweep_time = h.scan_sweep_time;
    scan.joint_rate = sc.rates.joint;
    scan.sample_rate = sc.rates.force;
    scan.psi_base = psi0;
    std::string why;
    if (!scan.is_valid(probot, &why)) throw InputError("controller.hybrid.source.scan: " + why);
    const CalibrationScanResult r = calibrate_uncertainty_table(probot, po, scan, derive_seed(sc.seed, 1000 + index));
    out->tables.push_back(r.table);
    out->scan_samples += r.samples;
    out->simulated_time += r.simulated_time;
    if (h.capstan_friction) {
      out->capstan.push_back(statics::identify_capstan_friction(
          probot, st, out->tables.back(), psi0, 0.05, r.configuration_samples > 0 ? &r.configuration : nullptr));
    }
    ++index;
  }
  if (h.force_calibration) {
    if (robot.num_segments() != 1) {
      throw InputError("controller.hybrid.source.force_calibration: needs a robot with one continuum segment");
    }
    ForceCalibrationOptions fco;
    for (int d = 15; d <= 75; d += 10) fco.thetas.push_back(d * kPi / 180.0);
    const model::Stage& st = robot.stage(robot.segment_stages().back());
    fco.deltas = {psi0[st.psi_offset + 1]};
    fco.directions = {h.direction};
    fco.trial.psi0 = psi0;
    fco.trial.table = &out->tables.front();
    fco.trial.plant = po;
    fco.trial.joint_rate = sc.rates.joint;
    fco.trial.force_rate = sc.rates.force;
    fco.trial.probe_radius = sc.plant.probe_radius;
    if (!out->capstan.empty()) fco.trial.capstan = out->capstan.front();
    fco.trial.sensing.direction_band = h.direction_band;
    const ForceCalibrationResult fc = calibrate_force_estimator(probot, fco, derive_seed(sc.seed, 2000));
    out->force_calibration = std::make_unique<statics::UncertaintyTable>(fc.table);
    out->force_rms_before = fc.rms_before;
    out->force_rms_after = fc.rms_after;
  }
  {
    const std::lock_guard<std::mutex> lock(mutex);
    cache[key] = copy_of(*out);
  }
  return out;
}

namespace {

control::HybridOptions controller_options(const ControllerSpec& cs) {
  control::HybridOptions o;
  o.kp_force = cs.hybrid.kp_force;
  o.ki_force = cs.hybrid.ki_force;
  o.integral_limit = cs.hybrid.integral_limit;
  o.feed_forward_time_constant = cs.hybrid.feed_forward_time_constant;
  o.compensation = cs.compensation;
  return o;
}

}  // namespace

HybridLoop::HybridLoop(const Scenario& sc, const model::Robot& robot, hal::RobotInterface& hw, Recorder& rec,
                       double dt_force)
    : sc_(sc), h_(sc.controller.hybrid), robot_(robot), hw_(hw), dt_f_(dt_force),
      hc_(robot, controller_options(sc.controller)), ws_(robot), ws_ref_(robot) {
  const HybridSpec& h = h_;
  motion_ = h.motion == "trajectory" ? Motion::kTrajectory : h.motion == "hold" ? Motion::kHold : Motion::kRaster;
  retract_on_loss_ = h.on_contact_loss == "retract";
  if (h.force.empty()) throw InputError("controller.hybrid.force.setpoints: needs at least one set-point");
  if (!(h.direction.norm() > 0.0) || !h.direction.allFinite()) {
    throw InputError("controller.hybrid.contact.direction: must be a non-zero direction");
  }
  if (h.contact != "point" && h.contact != "line" && h.contact != "plane") {
    throw InputError("controller.hybrid.contact.type: '" + h.contact + "' is not one of point, line, plane");
  }
  if (h.source != "intrinsic" && h.source != "tip_sensor") {
    throw InputError("controller.hybrid.source.type: '" + h.source + "' is not one of intrinsic, tip_sensor");
  }
  if (h.motion != "hold" && h.motion != "trajectory" && h.motion != "raster") {
    throw InputError("controller.hybrid.motion.type: '" + h.motion + "' is not one of hold, trajectory, raster");
  }
  if (h.engage != "contact" && h.engage != "start") {
    throw InputError("controller.hybrid.engage.on: '" + h.engage + "' is not one of contact, start");
  }
  if (h.on_contact_loss != "hold" && h.on_contact_loss != "retract") {
    throw InputError("controller.hybrid.contact_loss.action: '" + h.on_contact_loss + "' is not one of hold, retract");
  }
  if (!(sc.plant.probe_radius > 0.0)) {
    throw InputError("controller.type: hybrid needs plant.probe_radius > 0 (the probe sphere that presses the surface)");
  }
  d_ = h.direction.normalized();
  contact_ = detail::pressing_contact(h.contact, d_, h.line);
  prior_ = control::contact_prior(contact_);
  R_WB_ = robot.X_WB().R;
  p_WB_ = robot.X_WB().p;
  seg_stage_ = robot.segment_stages().back();
  intrinsic_ = h.source == "intrinsic";
  if (!intrinsic_ && hw.ft_index() < 0) {
    throw InputError("controller.hybrid.source.type: tip_sensor needs plant.tip_force_sensor: true");
  }
  if (h.motion == "raster") {
    raster_.build(raster_path(h.raster_center, h.raster_along, h.raster_across, h.raster_length, h.raster_width,
                              h.raster_lines));
  }
  tau_ = VecX::Zero(robot.num_q());
  lambda_none_ = VecX();
  events_.reserve(256);

  c_ref_ = rec.add_column("force.desired", "N");
  c_sensed_ = rec.add_column("force.estimated", "N");
  c_true_ = rec.add_column("force.true", "N");
  c_engaged_ = rec.add_column("hybrid.engaged", "");
  c_target_ = rec.add_column("hybrid.target.x", "m");
  rec.add_column("hybrid.target.y", "m");
  rec.add_column("hybrid.target.z", "m");
  c_gap_ = rec.add_column("probe.gap", "m");
}

const VecX& HybridLoop::start(const VecX& psi0) {
  if (intrinsic_) {
    calibration_ = hybrid_calibration(sc_, robot_, psi0);
    std::vector<const statics::UncertaintyTable*> tables;
    for (const statics::UncertaintyTable& t : calibration_->tables) tables.push_back(&t);
    control::IntrinsicSensingOptions so;
    so.direction_band = h_.direction_band;
    sensor_ = std::make_unique<control::IntrinsicWrenchSensor>(robot_, so, tables);
    if (!calibration_->capstan.empty()) sensor_->set_capstan_friction(calibration_->capstan);
    sensor_->set_force_calibration(calibration_->force_calibration.get());
  }
  hc_.reset(psi0);
  anchor_ = kinematics::forward_kinematics(robot_, ws_, psi0).p;
  target_ = anchor_;
  phase_ = Phase::kApproach;
  if (h_.engage == "start") {
    hc_.engage(contact_);
    phase_ = Phase::kEngaged;
    t_engage_ = 0.0;
    t_phase_ = 0.0;
  }
  return hc_.joint_command(lambda_none_);
}

double HybridLoop::reference(double t) const {
  double level = 0.0;
  for (const ForceSetpoint& p : h_.force) {
    if (t < p.time) break;
    const double a = p.ramp > 0.0 ? std::min(1.0, (t - p.time) / p.ramp) : 1.0;
    level = level + a * (p.force - level);
  }
  return level;
}

void HybridLoop::event(double t, const char* what) {
  if (events_.size() < events_.capacity()) events_.push_back({t, what});
}

void HybridLoop::start_retract(double t, const Vec3& p, const char* what) {
  hc_.disengage();
  phase_ = Phase::kRetract;
  t_phase_ = t;
  anchor_ = p;
  target_ = anchor_;
  event(t, what);
}

void HybridLoop::tick(double t, const VecX& psi_ref) {
  const HybridSpec& h = h_;
  const Pose& X = kinematics::forward_kinematics(robot_, ws_, hc_.psi());
  // Force source: the environment-on-robot wrench at the tip, {0}.
  if (intrinsic_) {
    hw_.joint_efforts(tau_);
    tau_ = -tau_;  // tension-positive load cells -> push-positive actuation forces (docs/hybrid.md)
    w_s_ = sensor_->update(hc_.psi(), hc_.state().psi_dot, tau_, prior_);
  } else {
    w_s_ = detail::tip_sensor_wrench(hw_, R_WB_, ws_.X_0[static_cast<size_t>(seg_stage_)].p, X.p);
  }
  f_sensed_ = -w_s_.head<3>().dot(d_);
  f_ref_ = reference(t);

  // The motion target before the state machine moves it: the trajectory's tip (motion
  // trajectory) and its rate as the feed-forward.
  Vec3 v_ff = Vec3::Zero();
  Vec3 base = anchor_;
  if (motion_ == Motion::kTrajectory) {
    const Vec3 p_ref = kinematics::forward_kinematics(robot_, ws_ref_, psi_ref).p;
    if (have_last_ref_) v_ff = (p_ref - last_ref_tip_) / dt_f_;
    last_ref_tip_ = p_ref;
    have_last_ref_ = true;
    base = p_ref;
  }

  switch (phase_) {
    case Phase::kApproach:
      if (f_sensed_ >= h.engage_threshold) {
        hc_.engage(contact_);
        phase_ = Phase::kEngaged;
        t_engage_ = t;
        t_phase_ = t;
        anchor_ = X.p;
        low_time_ = 0.0;
        event(t, "hybrid control engaged (contact sensed)");
        target_ = motion_ == Motion::kTrajectory ? base : anchor_;
      } else if (t > h.max_approach_time) {
        phase_ = Phase::kHold;
        anchor_ = X.p;
        target_ = anchor_;
        event(t, "no contact sensed: approach stopped");
      } else {
        approach_ += h.approach_speed * dt_f_;
        target_ = (motion_ == Motion::kTrajectory ? base : anchor_) + approach_ * d_;
        v_ff += h.approach_speed * d_;
      }
      break;
    case Phase::kEngaged: {
      if (t >= h.disengage_time) {
        start_retract(t, X.p, "hybrid control disengaged");
        break;
      }
      // Contact loss: the sensed force below the threshold for loss_time.
      if (t - t_engage_ > kEngageGrace && f_sensed_ < h.loss_threshold) {
        low_time_ += dt_f_;
        if (low_time_ >= h.loss_time && !paused_) {
          ++loss_detected_;
          if (retract_on_loss_) {
            start_retract(t, X.p, "contact lost (sensed): retracting");
            break;
          }
          paused_ = true;
          event(t, "contact lost (sensed): motion held");
        }
      } else {
        low_time_ = 0.0;
        if (paused_ && f_sensed_ >= h.engage_threshold) {
          paused_ = false;
          event(t, "contact regained: motion resumed");
        }
      }
      if (motion_ == Motion::kHold) {
        target_ = anchor_;
      } else if (motion_ == Motion::kTrajectory) {
        if (paused_) {
          v_ff.setZero();
        } else {
          target_ = base;
        }
      } else if (!paused_ && !path_done_ && t - t_phase_ >= h.settle_time) {
        // Raster: transit from the touch point to the path start, then the path.
        const double lead = (raster_.p.front() - anchor_).norm();
        const double v = s_path_ < lead ? h.transit_speed : h.speed;
        s_path_ += v * dt_f_;
        Vec3 p, dir;
        if (s_path_ < lead) {
          dir = (raster_.p.front() - anchor_) / lead;
          p = anchor_ + s_path_ * dir;
        } else if (s_path_ - lead < raster_.length()) {
          raster_.at(s_path_ - lead, p, dir);
        } else {
          raster_.at(raster_.length(), p, dir);
          dir.setZero();
          path_done_ = true;
          event(t, "raster completed");
        }
        target_ = p;
        v_ff = v * dir;
      }
      break;
    }
    case Phase::kRetract: {
      const double s = std::min(h.retract_speed * (t - t_phase_), h.retract_distance);
      target_ = anchor_ - s * d_;
      if (s < h.retract_distance) v_ff = -h.retract_speed * d_;
      break;
    }
    case Phase::kHold:
      break;
  }
  t_des_.setZero();
  t_des_.head<3>() = v_ff + h.motion_gain * (target_ - X.p);
  w_ref_.setZero();
  if (hc_.engaged()) w_ref_.head<3>() = -f_ref_ * d_;
  hc_.update(t_des_, w_ref_, w_s_, dt_f_, lambda_none_);
}

void HybridLoop::record(double* row, const PlantTruth& truth) const {
  row[c_ref_] = hc_.engaged() ? f_ref_ : 0.0;
  row[c_sensed_] = f_sensed_;
  row[c_true_] = -(R_WB_.transpose() * truth.probe_force_W).dot(d_);
  row[c_engaged_] = hc_.engaged() ? 1.0 : 0.0;
  const Vec3 target_W = R_WB_ * target_ + p_WB_;
  for (int i = 0; i < 3; ++i) row[c_target_ + i] = target_W[i];
  row[c_gap_] = truth.probe_gap;
}

void HybridLoop::metrics(const Recorder& rec, std::map<std::string, double>& M) const {
  const int rows = rec.rows();
  const int c_t = rec.column("t"), c_tip = rec.column("tip_true.x");
  auto at = [&](int r, int c) { return rec.at(r, c); };
  // Engagement and true contact loss while engaged (after a grace period).
  double t_eng = kNaN, engaged_time = 0.0;
  int lost = 0;
  bool in_loss = false;
  for (int r = 0; r < rows; ++r) {
    const bool eng = at(r, c_engaged_) > 0.5;
    if (!eng) {
      in_loss = false;
      continue;
    }
    if (std::isnan(t_eng)) t_eng = at(r, c_t);
    if (r > 0) engaged_time += at(r, c_t) - at(r - 1, c_t);
    if (at(r, c_t) - t_eng < kEngageGrace) continue;
    const bool no_contact = !(at(r, c_true_) > 0.0);
    if (no_contact && !in_loss) ++lost;
    in_loss = no_contact;
  }
  M["force.engaged"] = std::isnan(t_eng) ? 0.0 : 1.0;
  M["force.engage_time_s"] = t_eng;
  M["force.engaged_time_s"] = engaged_time;
  M["force.contact_lost"] = lost;
  M["force.contact_loss_detected"] = loss_detected_;
  if (calibration_) {
    M["calibration.samples"] = calibration_->scan_samples;
    M["calibration.simulated_time_s"] = calibration_->simulated_time;
    if (!calibration_->capstan.empty()) {
      M["friction.identified"] = calibration_->capstan.front().identified ? 1.0 : 0.0;
      M["friction.c0"] = calibration_->capstan.front().c0;
      M["friction.c1_per_rad"] = calibration_->capstan.front().c1;
    }
    if (calibration_->force_calibration) {
      M["force_calibration.rms_before_g"] = calibration_->force_rms_before / kGram;
      M["force_calibration.rms_after_g"] = calibration_->force_rms_after / kGram;
    }
  }

  // Force steps: each set-point from the time it applies while engaged to the next one (or the
  // end of engagement). Steady state: the mean over the last settle_window of the window.
  if (!std::isnan(t_eng) && rows > 1) {
    double t_end_eng = at(rows - 1, c_t);
    for (int r = rows - 1; r >= 0; --r) {
      if (at(r, c_engaged_) > 0.5) {
        t_end_eng = at(r, c_t);
        break;
      }
    }
    double max_rise = 0.0, max_over = 0.0, max_sse = 0.0, max_est = 0.0;
    int steps = 0;
    for (size_t i = 0; i < h_.force.size(); ++i) {
      const double t0 = std::max(h_.force[i].time, t_eng);
      const double t1 = i + 1 < h_.force.size() ? std::min(h_.force[i + 1].time, t_end_eng) : t_end_eng;
      if (!(t1 - t0 > h_.settle_window)) continue;
      double prev = 0.0, fin = 0.0, est = 0.0, ref = 0.0;
      int n_prev = 0, n_fin = 0;
      for (int r = 0; r < rows; ++r) {
        const double tr = at(r, c_t);
        if (tr >= t0 - 0.1 && tr < t0) {
          prev += at(r, c_true_);
          ++n_prev;
        }
        if (tr >= t1 - h_.settle_window && tr < t1) {
          fin += at(r, c_true_);
          est += at(r, c_sensed_);
          ref += at(r, c_ref_);
          ++n_fin;
        }
      }
      if (n_fin == 0) continue;
      prev = n_prev ? prev / n_prev : 0.0;
      fin /= n_fin;
      est /= n_fin;
      ref /= n_fin;
      const double delta = fin - prev;
      double rise = kNaN, over = 0.0;
      if (std::abs(delta) > 1e-4) {
        const double sgn = delta > 0.0 ? 1.0 : -1.0;
        double t10 = kInf, t90 = kInf, peak = 0.0;
        for (int r = 0; r < rows; ++r) {
          const double tr = at(r, c_t);
          if (tr < t0 || tr >= t1) continue;
          const double u = sgn * (at(r, c_true_) - prev);
          if (t10 == kInf && u >= 0.1 * std::abs(delta)) t10 = tr;
          if (t90 == kInf && u >= 0.9 * std::abs(delta)) t90 = tr;
          peak = std::max(peak, u);
        }
        rise = (t10 < kInf && t90 < kInf) ? t90 - t10 : kInf;
        over = std::max(0.0, (peak - std::abs(delta)) / std::abs(delta));
        max_rise = std::max(max_rise, rise);
        max_over = std::max(max_over, over);
      }
      const double sse = std::abs(fin - ref), e_est = std::abs(est - fin);
      max_sse = std::max(max_sse, sse);
      max_est = std::max(max_est, e_est);
      ++steps;
      const std::string p = "force.step" + std::to_string(steps) + ".";
      M[p + "time_s"] = t0;
      M[p + "desired_g"] = ref / kGram;
      M[p + "steady_g"] = fin / kGram;
      M[p + "rise_time_s"] = rise;
      M[p + "overshoot"] = over;
      M[p + "sse_g"] = sse / kGram;
      M[p + "estimate_error_g"] = e_est / kGram;
    }
    M["force.steps"] = steps;
    if (steps > 0) {
      M["force.sse_g"] = max_sse / kGram;
      M["force.estimate_error_g"] = max_est / kGram;
      M["force.rise_time_s"] = max_rise;
      M["force.overshoot"] = max_over;
    }
  }

  // Motion along the free directions: the true tip against the target, the component along the
  // pressing direction removed, while engaged (and past the grace period).
  if (c_tip >= 0 && !std::isnan(t_eng)) {
    const Vec3 d_W = R_WB_ * d_;
    double sum = 0.0, mx = 0.0;
    int cnt = 0;
    for (int r = 0; r < rows; ++r) {
      if (!(at(r, c_engaged_) > 0.5) || at(r, c_t) - t_eng < kEngageGrace) continue;
      Vec3 e;
      for (int i = 0; i < 3; ++i) e[i] = at(r, c_target_ + i) - at(r, c_tip + i);
      if (!e.allFinite()) continue;
      e -= e.dot(d_W) * d_W;
      sum += e.squaredNorm();
      mx = std::max(mx, e.norm());
      ++cnt;
    }
    if (cnt > 0) {
      M["motion.tangent_error_mm.rms"] = std::sqrt(sum / cnt) * 1e3;
      M["motion.tangent_error_mm.max"] = mx * 1e3;
    }
  }
  if (h_.motion == "raster") M["motion.raster_completed"] = path_done_ ? 1.0 : 0.0;
}

void HybridLoop::report(const Recorder& rec, ReportData& data) const {
  {
    char buf[96];
    std::snprintf(buf, sizeof buf, ", pressing along [%.3g, %.3g, %.3g]", d_.x(), d_.y(), d_.z());
    data.facts.push_back({"contact", h_.contact + buf});
  }
  std::string src = h_.source;
  if (intrinsic_) src += std::string(" (") + (h_.table == "scan" ? "scanned V.14 tables" : "no table") +
                         (h_.force_calibration ? ", force-calibrated" : "") + ")";
  data.facts.push_back({"force source", src});
  std::string profile;
  for (const ForceSetpoint& p : h_.force) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%s at %.3g s", profile.empty() ? "" : ", ", gram_label(p.force).c_str(), p.time);
    profile += buf;
  }
  data.facts.push_back({"force set-points", profile});
  const std::vector<double> time = rec.column_values(rec.column("t"));
  auto series = [&](int col, double scale, const std::string& name, const std::string& unit) {
    return rec.series(col, scale, name, unit);
  };
  {
    ReportPlot p;
    p.id = "force";
    p.title = "Pressing force (desired, estimated, true)";
    p.y_label = "force";
    p.time = time;
    p.series.push_back(series(c_ref_, 1.0 / kGram, "desired", "g"));
    p.series.push_back(series(c_sensed_, 1.0 / kGram, h_.source == "intrinsic" ? "estimated (intrinsic)" : "measured (tip sensor)", "g"));
    p.series.push_back(series(c_true_, 1.0 / kGram, "true (plant)", "g"));
    data.plots.insert(data.plots.begin(), std::move(p));
  }
  const int c_tip = rec.column("tip_true.x");
  if (c_tip >= 0) {
    ReportPlot p;
    p.id = "motion-error";
    p.title = "Tip error along the free directions (target - true)";
    p.y_label = "distance";
    p.time = time;
    ReportSeries s;
    s.name = "|tangent error|";
    s.unit = "mm";
    const Vec3 d_W = R_WB_ * d_;
    for (int r = 0; r < rec.rows(); ++r) {
      Vec3 e;
      for (int i = 0; i < 3; ++i) e[i] = rec.at(r, c_target_ + i) - rec.at(r, c_tip + i);
      e -= e.dot(d_W) * d_W;
      s.values.push_back(rec.at(r, c_engaged_) > 0.5 ? e.norm() * 1e3 : kNaN);
    }
    p.series.push_back(std::move(s));
    data.plots.insert(data.plots.begin() + 1, std::move(p));
  }
}

}  // namespace tendril::app
