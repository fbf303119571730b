#include "tendril/app/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "control_metrics.hpp"
#include "app_util.hpp"
#include "collision_monitor.hpp"
#include "hybrid_loop.hpp"
#include "tendril/app/loop.hpp"
#include "tendril/app/report.hpp"
#include "tendril/kinematics/from_pose.hpp"
#include "tendril/math/so3.hpp"
#include "tendril/math/trajectory.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/statics/actuation.hpp"

namespace tendril::app {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kRad2Deg = 180.0 / M_PI;

int divisor(double base, double rate, const char* field) {
  const double d = base / rate;
  const long r = std::lround(d);
  if (!(rate > 0.0) || r < 1 || std::abs(d - static_cast<double>(r)) > 1e-9 * d) {
    throw InputError(std::string("rates.") + field + ": must divide the joint rate " +
                     std::to_string(base) + " Hz (got " + std::to_string(rate) + ")");
  }
  return static_cast<int>(r);
}


using detail::check_passes;
using detail::is_angle_coordinate;
using detail::shortest;
using detail::timestamp;
using detail::write_text;

}  // namespace

// ---- Recorder ----------------------------------------------------------------------------

int Recorder::add_column(const std::string& name, const std::string& unit) {
  names_.push_back(name);
  units_.push_back(unit);
  return static_cast<int>(names_.size()) - 1;
}

void Recorder::reserve_rows(int rows) {
  capacity_ = rows;
  data_.assign(static_cast<size_t>(rows) * names_.size(), kNaN);
}

double* Recorder::new_row() {
  if (rows_ >= capacity_) return nullptr;
  return data_.data() + static_cast<size_t>(rows_++) * names_.size();
}

int Recorder::column(const std::string& name) const {
  for (size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<double> Recorder::column_values(int col, double scale) const {
  std::vector<double> v(static_cast<size_t>(rows_));
  for (int r = 0; r < rows_; ++r) v[static_cast<size_t>(r)] = at(r, col) * scale;
  return v;
}

ReportSeries Recorder::series(int col, double scale, const std::string& name, const std::string& unit) const {
  return ReportSeries{name, unit, column_values(col, scale)};
}

std::string Recorder::csv() const {
  std::string out;
  out.reserve(static_cast<size_t>(rows_ + 1) * names_.size() * 12);
  for (size_t c = 0; c < names_.size(); ++c) {
    if (c) out += ',';
    out += names_[c];
  }
  out += '\n';
  for (int r = 0; r < rows_; ++r) {
    for (size_t c = 0; c < names_.size(); ++c) {
      if (c) out += ',';
      out += shortest(at(r, static_cast<int>(c)));
    }
    out += '\n';
  }
  return out;
}

// ---- Loop --------------------------------------------------------------------------------

Loop::Loop(const Scenario& sc, const model::Robot& robot, Simulation& sim,
           const sensing::CollisionOptions* collision_options)
    : sc_(sc), robot_(robot), sim_(sim), hw_(sim.robot()), ws_(robot), ws_meas_(robot) {
  n_ = robot.num_psi();
  m_ = robot.num_q();
  nseg_ = robot.num_segments();
  if (hw_.num_joints() != m_) {
    throw InputError("robot '" + robot.name() + "': the simulation has " + std::to_string(hw_.num_joints()) +
                     " joints, the model " + std::to_string(m_));
  }
  const Rates& r = sc.rates;
  if (!(r.joint > 0.0)) throw InputError("rates.joint: must be positive");
  dt_ = 1.0 / r.joint;
  div_config_ = divisor(r.joint, r.config, "config");
  div_tracker_ = divisor(r.joint, r.tracker, "tracker");
  div_master_ = divisor(r.joint, r.master, "master");
  div_record_ = divisor(r.joint, r.record, "record");
  div_replay_ = divisor(r.joint, r.replay, "replay");
  div_force_ = divisor(r.joint, r.force, "force");
  if (!(sc.duration > 0.0)) throw InputError("duration: must be positive");
  num_ticks_ = static_cast<int>(std::llround(sc.duration * r.joint));

  psi_d_ = robot.psi_home();
  psi_dot_d_ = VecX::Zero(n_);
  psi_cmd_ = psi_d_;
  psi_meas_ = VecX::Constant(n_, kNaN);
  psi_true_ = VecX::Constant(n_, kNaN);
  q_cmd_ = VecX::Zero(m_);
  q_meas_ = VecX::Zero(m_);
  effort_ = VecX::Zero(m_);
  lambda_ = VecX::Zero(0);
  lo_ = robot.psi_min();
  hi_ = robot.psi_max();
  psi_next_ = VecX::Zero(n_);
  psi_dot_cmd_ = VecX::Zero(n_);
  q_prev_ = VecX::Zero(m_);
  measured_ = Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(n_, false);

  const TrajectorySpec& tr = sc.trajectory;
  auto check_size = [&](const VecX& v, const char* field) {
    if (v.size() != 0 && v.size() != n_) {
      throw InputError(std::string("trajectory.") + field + ": robot '" + robot.name() + "' has " +
                       std::to_string(n_) + " configuration coordinates, got " + std::to_string(v.size()));
    }
  };
  check_size(tr.from, "from");
  check_size(tr.to, "to");
  if (tr.type != "hold" && tr.type != "quintic" && tr.type != "sinusoid" && tr.type != "waypoints") {
    throw InputError("trajectory.type: '" + tr.type + "' is not one of hold, quintic, sinusoid, waypoints");
  }
  for (const VecX& w : tr.waypoints) check_size(w, "waypoints");
  if (tr.type == "waypoints" && (tr.from.size() == 0 || tr.waypoints.empty())) {
    throw InputError("trajectory: waypoints need from and at least one waypoint");
  }
  if (tr.type == "quintic" && (tr.from.size() == 0 || tr.to.size() == 0)) {
    throw InputError("trajectory: a quintic needs from and to");
  }
  if (tr.type == "sinusoid") sinusoid_index_ = robot.psi_index(tr.coordinate);  // throws if unknown

  const ControllerSpec& cs = sc.controller;
  if (cs.compensation && cs.type != "hybrid") sws_ = std::make_unique<statics::StaticsWorkspace>(robot);
  if (cs.type == "csc") {
    csc_ = std::make_unique<control::ConfigurationSpaceController>(robot, control::CscOptions{.kp = cs.csc_kp, .kd = cs.csc_kd});
  } else if (cs.type == "teleop") {
    control::MasterMappingOptions mo;
    mo.scale = sc.master.scale;
    mo.R_0mb = sc.master.R_0mb;
    mo.R_t = sc.master.R_t;
    mo.rotation_frame = sc.master.rotation_frame == "base" ? control::RotationFrame::kBase : control::RotationFrame::kTool;
    mo.fixed_orientation = sc.master.fixed_orientation;
    std::string why;
    if (!mo.is_valid(&why)) throw InputError("master: " + why);
    mapping_ = std::make_unique<control::MasterMapping>(mo);
    control::RedundancyOptions ro;
    ro.mode = cs.task == "five_dof" ? control::TaskMode::kFiveDof
              : cs.task == "prioritized" ? control::TaskMode::kPrioritized : control::TaskMode::kFull;
    ro.joint_limit_weights = cs.joint_limit_weights;
    if (!ro.is_valid(robot, &why)) throw InputError("controller.teleop: " + why);
    resolver_ = std::make_unique<control::RedundancyResolver>(robot, ro);
    profile_ = {cs.v_max, cs.v_min, cs.eps_p, cs.lambda_p, cs.omega_max, cs.omega_min, cs.eps_o, cs.lambda_o,
                ro.mode != control::TaskMode::kFull};
    if (!profile_.is_valid(&why)) throw InputError("controller.teleop: " + why);
    limits_.q_dot_max = cs.q_dot_max;
    fixture_cmd_ = control::make_fixture_command(robot, 1);
    if (cs.fixture == "resectoscope") {
      control::ResectoscopeFixtureOptions fo;
      fo.k_d = cs.fixture_kd;
      fixture_ = std::make_unique<control::ResectoscopeFixture>(robot, fo);
    } else if (cs.fixture != "none") {
      throw InputError("controller.fixture.type: '" + cs.fixture + "' is not one of none, resectoscope");
    }
  } else if (cs.type != "joint" && cs.type != "hybrid") {
    throw InputError("controller.type: '" + cs.type + "' is not one of joint, csc, teleop, hybrid");
  }

  // Trackers: "tracker.base" and "tracker.<segment>" at each segment's end disk.
  tracker_of_segment_.assign(static_cast<size_t>(nseg_), -1);
  for (size_t k = 0; k < hw_.trackers().size(); ++k) {
    const std::string& nm = hw_.trackers()[k].name;
    if (nm == "tracker.base") tracker_base_ = static_cast<int>(k);
    for (int s = 0; s < nseg_; ++s) {
      if (nm == "tracker." + robot.stage(robot.segment_stages()[static_cast<size_t>(s)]).name) {
        tracker_of_segment_[static_cast<size_t>(s)] = static_cast<int>(k);
      }
    }
  }
  if (csc_) {
    for (int s = 0; s < nseg_; ++s) {
      if (tracker_of_segment_[static_cast<size_t>(s)] < 0) {
        throw InputError("controller.type: csc needs a tracker at the end disk of " +
                         robot.stage(robot.segment_stages()[static_cast<size_t>(s)]).name);
      }
    }
  }

  // Columns of the time series.
  c_t_ = rec_.add_column("t", "s");

  // Initial configuration and rest state.
  input_tick(0, 0.0);
  psi_cmd_ = psi_d_;
  if (csc_) csc_->reset(psi_d_);
  q_cmd_ = kinematics::inverse_position(robot, ws_, psi_cmd_);
  epsilon_ = VecX::Zero(m_);
  if (sws_) {
    epsilon_ = statics::compensation(robot, *sws_, psi_cmd_, Vec6::Zero(), lambda_, {});
    q_cmd_ += epsilon_;
  }
  if (cs.type == "hybrid") {
    // The hybrid controller adds its own compensation (V.12-V.13) to q(Psi); the intrinsic
    // source's calibration scan runs here, before the run, on the scenario's plant.
    hybrid_ = std::make_unique<HybridLoop>(sc, robot, hw_, rec_, dt_ * div_force_);
    psi_ref_ = psi_d_;
    q_cmd_ = hybrid_->start(psi_d_);
  }
  sim_.schedule(0.0);
  sim_.initialize(q_cmd_);
  hw_.read(0.0, dt_);
  if (master_ == nullptr && cs.type == "teleop") {
    kinematics::forward_kinematics(robot, ws_, psi_d_);
    if (sc.master.type == "csv") {
      master_ = make_csv_master(sc.master.file);
    } else if (sc.master.type == "targets") {
      master_ = scripted_master(sc.master.targets, sc.master.hold, ws_.tip, mapping_->options());
    } else {
      throw InputError("master.type: telemanipulation needs a master (csv or targets)");
    }
    X_des_ = ws_.tip;
  }

  auto add_vec = [&](const std::string& prefix, const std::vector<std::string>& names, bool psi) {
    int first = -1;
    for (size_t i = 0; i < names.size(); ++i) {
      const int c = rec_.add_column(prefix + "." + names[i], psi ? (is_angle_coordinate(names[i]) ? "rad" : "m") : "m");
      if (first < 0) first = c;
    }
    return first;
  };
  c_psi_d_ = add_vec("psi_des", robot.psi_names(), true);
  c_psi_cmd_ = add_vec("psi_cmd", robot.psi_names(), true);
  c_psi_true_ = add_vec("psi_true", robot.psi_names(), true);
  c_psi_meas_ = add_vec("psi_meas", robot.psi_names(), true);
  c_q_cmd_ = add_vec("q_cmd", robot.q_names(), false);
  c_q_meas_ = add_vec("q_meas", robot.q_names(), false);
  c_effort_ = rec_.add_column("effort." + robot.q_names()[0], "N");
  for (int i = 1; i < m_; ++i) rec_.add_column("effort." + robot.q_names()[static_cast<size_t>(i)], "N");
  c_tip_true_ = rec_.add_column("tip_true.x", "m");
  rec_.add_column("tip_true.y", "m");
  rec_.add_column("tip_true.z", "m");
  c_tip_des_ = rec_.add_column("tip_des.x", "m");
  rec_.add_column("tip_des.y", "m");
  rec_.add_column("tip_des.z", "m");
  c_ori_err_ = rec_.add_column("tip.orientation_error", "rad");
  c_contact_ = rec_.add_column("contacts", "");
  c_residual_ = rec_.add_column("plant.residual", "");
  if (sc.sensing.collision.enabled) {
    collision_ = std::make_unique<CollisionMonitor>(sc, robot, hw_, rec_, collision_options);
  }
  rec_.reserve_rows(num_ticks_ / div_record_ + 2);

  // Replay buffers.
  sim_.truth(truth_);
  points_per_segment_.clear();
  points_per_frame_ = 0;
  for (const auto& cl : truth_.centrelines) {
    points_per_segment_.push_back(static_cast<int>(cl.size()));
    points_per_frame_ += static_cast<int>(cl.size());
  }
  const int max_frames = num_ticks_ / div_replay_ + 2;
  frame_time_.assign(static_cast<size_t>(max_frames), 0.0);
  frame_points_.assign(static_cast<size_t>(max_frames) * static_cast<size_t>(points_per_frame_), Vec3::Zero());
  frame_target_.assign(static_cast<size_t>(max_frames), Pose{});
  frame_has_target_.assign(static_cast<size_t>(max_frames), false);
  frame_contacts_.reserve(static_cast<size_t>(max_frames) * static_cast<size_t>(4 + nseg_));
  events_.reserve(4096);
  first_contact_time_.assign(static_cast<size_t>(nseg_), kNaN);
  first_contact_sigma_.assign(static_cast<size_t>(nseg_), kNaN);

  record(0.0);
  capture_frame(0.0);
}

Loop::~Loop() = default;

void Loop::rewind() {
  rec_.clear_rows();
  frames_ = 0;
  frame_contacts_.clear();
  events_.clear();
}

void Loop::event(double t, const char* what, int segment) {
  if (events_.size() < events_.capacity()) events_.push_back({t, what, segment});
}

void Loop::input_tick(int k, double t) {
  const TrajectorySpec& tr = sc_.trajectory;
  if (mapping_) {
    if (k == 0 && !master_) {  // set-up: start at the trajectory's configuration, if given
      if (tr.from.size() == n_) psi_d_ = tr.from;
      return;
    }
    if (k % div_master_ == 0) {
      master_sample_ = master_->sample(t);
      kinematics::forward_kinematics(robot_, ws_, psi_d_);
      X_des_ = mapping_->update(master_sample_, ws_.tip);  // Algorithm 1
    }
    const Pose& X = kinematics::forward_kinematics(robot_, ws_, psi_d_);
    const Mat6X& J = kinematics::task_jacobian(robot_, ws_);
    const control::TrackingError e = control::tracking_error(X_des_, X, profile_.five_dof);
    teleop_model_error_ = {e.p_e.norm(), e.zeta, std::abs(X.R.col(2).dot(e.p_e)),
                           std::acos(std::clamp(X.R.col(2).dot(X_des_.R.col(2)), -1.0, 1.0))};
    const Vec6 twist = control::desired_twist(e, profile_);  // Algorithm 2
    lo_ = robot_.psi_min();
    hi_ = robot_.psi_max();
    const control::FixtureCommand* fix = nullptr;
    if (fixture_) {
      fixture_->update(psi_d_, psi_dot_d_, dt_, fixture_cmd_, lo_);  // Algorithm 3
      fix = &fixture_cmd_;
    }
    const VecX& psi_dot = resolver_->solve(psi_d_, J, X.R, twist, fix);
    const MatX& Jq = kinematics::joint_jacobian(robot_, ws_, psi_d_);
    const std::uint32_t st = control::integrate_rates(robot_, psi_d_, psi_dot, Jq, dt_, lo_, hi_, limits_, psi_next_);
    if (st & control::kRateRejected) {
      ++rate_rejections_;
      event(t, "rates rejected (non-finite)", -1);
    }
    psi_dot_d_ = (psi_next_ - psi_d_) / dt_;
    psi_d_ = psi_next_;
    if (fixture_) {
      const double safe = fixture_->safe_angle(psi_d_[fixture_->insertion_index()]);
      vf_violation_max_ = std::max(vf_violation_max_, safe - psi_d_[fixture_->theta_index()]);
    }
    return;
  }
  if (tr.from.size() == n_) psi_d_ = tr.from;
  psi_dot_d_.setZero();
  if (tr.type == "quintic") {
    math::quintic(tr.from, tr.to, tr.start, tr.duration, t, psi_d_, psi_dot_d_);
  } else if (tr.type == "waypoints") {
    // One rest-to-rest quintic of `duration` per waypoint, from the previous one.
    const double u = (t - tr.start) / tr.duration;
    const int nw = static_cast<int>(tr.waypoints.size());
    const int i = std::clamp(static_cast<int>(std::floor(u)), 0, nw - 1);
    const VecX& a = i == 0 ? tr.from : tr.waypoints[static_cast<size_t>(i - 1)];
    math::quintic(a, tr.waypoints[static_cast<size_t>(i)], tr.start + i * tr.duration, tr.duration, t, psi_d_,
                  psi_dot_d_);
  } else if (tr.type == "sinusoid" && t >= tr.start) {
    const int c = sinusoid_index_;
    const double w = 2.0 * M_PI * tr.frequency;
    psi_d_[c] += tr.amplitude * std::sin(w * (t - tr.start));
    psi_dot_d_[c] = tr.amplitude * w * std::cos(w * (t - tr.start));
  }
}

void Loop::measure_configuration() {
  measured_.setConstant(false);
  Pose X_base, X_end;
  for (int s = 0; s < nseg_; ++s) {
    const int te = tracker_of_segment_[static_cast<size_t>(s)];
    const int tb = s == 0 ? tracker_base_ : tracker_of_segment_[static_cast<size_t>(s - 1)];
    if (te < 0 || tb < 0) continue;
    if (!hw_.tracker_pose(tb, X_base) || !hw_.tracker_pose(te, X_end)) continue;
    const kinematics::SegmentConfiguration c = kinematics::configuration_from_poses(X_base, X_end);
    const int j = robot_.stage(robot_.segment_stages()[static_cast<size_t>(s)]).psi_offset;
    psi_meas_[j] = c.theta;
    measured_[j] = true;
    if (c.delta_defined) {
      psi_meas_[j + 1] = psi_d_[j + 1] + std::remainder(c.delta - psi_d_[j + 1], 2.0 * M_PI);
      measured_[j + 1] = true;
    }
  }
}

void Loop::tick(int k) {
  const double t = k * dt_;
  sim_.schedule(t);
  if (hybrid_) psi_d_ = psi_ref_;
  input_tick(k, t);
  if (hybrid_) {
    // Hybrid motion/force control at the force rate; the joint command is held in between.
    psi_ref_ = psi_d_;
    if (k % div_force_ == 0) hybrid_->tick(t, psi_ref_);
    psi_cmd_ = hybrid_->psi();
    psi_d_ = psi_cmd_;
    psi_dot_cmd_.setZero();
    q_cmd_ = hybrid_->q_des();
    if (k % div_tracker_ == 0) measure_configuration();
  } else if (csc_) {
    if (k % div_config_ == 0) {
      measure_configuration();
      psi_cmd_ = csc_->update(psi_d_, psi_dot_d_, psi_meas_, measured_, dt_ * div_config_);
    } else {
      psi_cmd_ = csc_->feed_forward(psi_d_);
    }
  } else {
    psi_cmd_ = psi_d_;
    if (k % div_tracker_ == 0) measure_configuration();
  }
  if (!hybrid_) {
    psi_dot_cmd_ = psi_dot_d_;
    if (collision_) collision_->apply_reaction(psi_cmd_, psi_dot_cmd_);  // stop / hold (Ch. IV)
    q_cmd_ = kinematics::inverse_position(robot_, ws_, psi_cmd_);
    if (mapping_) {  // actuator speed of the resolved rates (compensation excluded)
      if (k > 0) max_joint_speed_ = std::max(max_joint_speed_, (q_cmd_ - q_prev_).cwiseAbs().maxCoeff() / dt_);
      q_prev_ = q_cmd_;
    }
    // Actuation compensation (II.40-II.41) varies slowly with Psi: refreshed at the
    // configuration-feedback rate and held in between.
    if (sws_) {
      if (k % div_config_ == 0) epsilon_ = statics::compensation(robot_, *sws_, psi_cmd_, Vec6::Zero(), lambda_, {});
      q_cmd_ += epsilon_;
    }
  }
  try {
    hw_.set_position_commands(q_cmd_);
  } catch (const InputError&) {
    ++command_rejections_;  // the robot keeps its last safe setpoints
    event(t, "command rejected: robot holds its last safe setpoints", -1);
  }
  hw_.write(t, dt_);
  sim_.step(dt_);
  hw_.read(t + dt_, dt_);
  // Ground truth of this step, copied once: every tick with the collision monitor (contact
  // onsets at the joint rate), else only on record and replay ticks.
  const bool record_due = (k + 1) % div_record_ == 0, frame_due = (k + 1) % div_replay_ == 0;
  if (collision_ || record_due || frame_due) sim_.truth(truth_);
  if (collision_) {
    collision_->contact_sample(t + dt_, truth_);
    if ((k + 1) % div_tracker_ == 0) collision_->tracker_sample(t + dt_, psi_cmd_, psi_dot_cmd_, hw_);
    if ((k + 1) % div_force_ == 0) collision_->force_sample(t + dt_, psi_cmd_, hw_);
    const auto& ev = collision_->detector().events();
    for (; collision_events_seen_ < ev.size(); ++collision_events_seen_) {
      const sensing::CollisionEvent& e = ev[collision_events_seen_];
      event(e.t, sensing::event_kind_name(e.kind), e.segment);
    }
  }
  if (hybrid_) {
    for (const HybridLoop::Event& e : hybrid_->events()) event(e.t, e.what, -1);
    hybrid_->clear_events();
  }
  if (record_due) record(t + dt_);
  if (frame_due) capture_frame(t + dt_);
}

// record() and capture_frame() read truth_, which the caller has refreshed after the last step.
void Loop::record(double t) {
  if (!truth_.converged) {
    ++plant_failures_;
    event(t, "plant did not converge", -1);
  }
  max_residual_ = std::max(max_residual_, truth_.residual);
  // True configuration from the plant's disk frames (III.10-III.12, noise-free).
  hw_.joint_positions(q_meas_);
  hw_.joint_efforts(effort_);
  psi_true_.setConstant(kNaN);
  for (int s = 0; s < nseg_ && s < static_cast<int>(truth_.X_W_segment_end.size()); ++s) {
    const kinematics::SegmentConfiguration c = kinematics::configuration_from_poses(
        truth_.X_W_segment_base[static_cast<size_t>(s)], truth_.X_W_segment_end[static_cast<size_t>(s)]);
    const int j = robot_.stage(robot_.segment_stages()[static_cast<size_t>(s)]).psi_offset;
    psi_true_[j] = c.theta;
    psi_true_[j + 1] = psi_d_[j + 1] + std::remainder(c.delta - psi_d_[j + 1], 2.0 * M_PI);
  }
  for (const model::Actuator& a : robot_.actuators()) {
    const auto ai = &a - robot_.actuators().data();
    const model::Stage& st = robot_.stage(a.stage);
    if (a.kind == model::ActuatorKind::kInsertion || a.kind == model::ActuatorKind::kPlanarX) {
      psi_true_[st.psi_offset] = q_meas_[ai];
    } else if (a.kind == model::ActuatorKind::kPlanarZ) {
      psi_true_[st.psi_offset + 1] = q_meas_[ai];
    } else if (a.kind == model::ActuatorKind::kWrist && a.backbones.empty()) {
      psi_true_[st.psi_offset] = q_meas_[ai] / st.wrist.radius;
    }
  }
  for (const PlantTruth::Contact& c : truth_.contacts) {
    if (c.segment >= 0 && c.segment < nseg_ && std::isnan(first_contact_time_[static_cast<size_t>(c.segment)])) {
      first_contact_time_[static_cast<size_t>(c.segment)] = t;
      first_contact_sigma_[static_cast<size_t>(c.segment)] = c.sigma;
      event(t, "contact", c.segment);
    }
  }
  // Desired tip: the master's target in telemanipulation, else the model at Psi_d.
  Pose X_des = X_des_;
  if (!mapping_) X_des = kinematics::forward_kinematics(robot_, ws_, psi_d_);
  double* row = rec_.new_row();
  if (!row) return;
  row[c_t_] = t;
  for (int i = 0; i < n_; ++i) {
    row[c_psi_d_ + i] = psi_d_[i];
    row[c_psi_cmd_ + i] = psi_cmd_[i];
    row[c_psi_true_ + i] = psi_true_[i];
    row[c_psi_meas_ + i] = measured_[i] ? psi_meas_[i] : kNaN;
  }
  for (int i = 0; i < m_; ++i) {
    row[c_q_cmd_ + i] = q_cmd_[i];
    row[c_q_meas_ + i] = q_meas_[i];
    row[c_effort_ + i] = effort_[i];
  }
  for (int i = 0; i < 3; ++i) {
    row[c_tip_true_ + i] = truth_.X_W_tip.p[i];
    row[c_tip_des_ + i] = X_des.p[i];
  }
  row[c_ori_err_] = math::rotation_angle(X_des.R.transpose() * truth_.X_W_tip.R);
  row[c_contact_] = static_cast<double>(truth_.contacts.size());
  row[c_residual_] = truth_.residual;
  if (collision_) collision_->record(row, truth_);
  if (hybrid_) hybrid_->record(row, truth_);
}

void Loop::capture_frame(double t) {
  if (frames_ >= static_cast<int>(frame_time_.size())) return;
  frame_time_[static_cast<size_t>(frames_)] = t;
  size_t base = static_cast<size_t>(frames_) * static_cast<size_t>(points_per_frame_);
  for (size_t s = 0; s < truth_.centrelines.size() && s < points_per_segment_.size(); ++s) {
    const auto& cl = truth_.centrelines[s];
    const int P = points_per_segment_[s];
    for (int i = 0; i < P; ++i) {
      const size_t src = cl.empty() ? 0 : std::min(static_cast<size_t>(i), cl.size() - 1);
      frame_points_[base + static_cast<size_t>(i)] = cl.empty() ? Vec3::Zero() : cl[src];
    }
    base += static_cast<size_t>(P);
  }
  frame_has_target_[static_cast<size_t>(frames_)] = mapping_ != nullptr;
  frame_target_[static_cast<size_t>(frames_)] = X_des_;
  for (const PlantTruth::Contact& c : truth_.contacts) {
    if (frame_contacts_.size() < frame_contacts_.capacity()) {
      frame_contacts_.push_back({frames_, c.segment, c.p_W, c.f_W});
    }
  }
  if (collision_) {
    std::array<CollisionMonitor::Estimated, sensing::kMaxReactionSegments> est;
    const int ne = collision_->estimated_contacts(psi_cmd_, est.data(), static_cast<int>(est.size()));
    for (int i = 0; i < ne && frame_contacts_.size() < frame_contacts_.capacity(); ++i) {
      const CollisionMonitor::Estimated& e = est[static_cast<size_t>(i)];
      frame_contacts_.push_back({frames_, e.segment, e.p_W, Vec3::Zero(), true, e.sigma, e.sigma_std});
    }
  }
  ++frames_;
}

bool RunResult::all_checks_ok() const {
  return std::all_of(checks.begin(), checks.end(), [](const CheckResult& c) { return c.ok; });
}

RunResult Loop::finish() const {
  RunResult res;
  res.scenario = sc_.name;
  res.seed = sc_.seed;
  res.simulated_time_s = num_ticks_ * dt_;
  auto& M = res.metrics;
  const int rows = rec_.rows();
  const std::string ctrl = sc_.controller.type;
  // Configuration tracking: true against desired, per coordinate, after the first second of
  // the motion is not excluded (the whole run counts).
  for (int i = 0; i < n_; ++i) {
    const std::string& name = robot_.psi_names()[static_cast<size_t>(i)];
    const bool angle = is_angle_coordinate(name);
    double sum = 0.0, mx = 0.0;
    int cnt = 0;
    for (int r = 0; r < rows; ++r) {
      const double d = rec_.at(r, c_psi_d_ + i), tv = rec_.at(r, c_psi_true_ + i);
      if (!std::isfinite(d) || !std::isfinite(tv)) continue;
      if (name.ends_with(".delta")) {  // delta is undefined near straight
        const int jt = robot_.psi_index(name.substr(0, name.size() - 6) + ".theta");
        if (std::abs(model::kTheta0 - rec_.at(r, c_psi_d_ + jt)) < 5.0 / kRad2Deg) continue;
      }
      const double e = tv - d;
      sum += e * e;
      mx = std::max(mx, std::abs(e));
      ++cnt;
    }
    if (cnt == 0) continue;
    const double rms = std::sqrt(sum / cnt);
    if (angle) {
      M["rms_error_deg." + ctrl + "." + name] = rms * kRad2Deg;
      M["max_error_deg." + ctrl + "." + name] = mx * kRad2Deg;
    } else {
      M["rms_error_mm." + ctrl + "." + name] = rms * 1e3;
    }
  }
  // Tip tracking.
  {
    double sum = 0.0, last = kNaN, last_o = kNaN;
    int cnt = 0;
    for (int r = 0; r < rows; ++r) {
      Vec3 d;
      for (int i = 0; i < 3; ++i) d[i] = rec_.at(r, c_tip_des_ + i) - rec_.at(r, c_tip_true_ + i);
      if (!d.allFinite()) continue;
      sum += d.squaredNorm();
      last = d.norm();
      last_o = rec_.at(r, c_ori_err_);
      ++cnt;
    }
    if (cnt > 0) {
      const std::string p = mapping_ ? "teleop." : "tip.";
      M[p + "pos_error_mm.rms"] = std::sqrt(sum / cnt) * 1e3;
      M[p + "pos_error_mm.final"] = last * 1e3;
      M[p + "ori_error_deg.final"] = last_o * kRad2Deg;
    }
  }
  for (int s = 0; s < nseg_; ++s) {
    const std::string seg = robot_.stage(robot_.segment_stages()[static_cast<size_t>(s)]).name;
    if (std::isfinite(first_contact_time_[static_cast<size_t>(s)])) {
      M["contact.true_time_s." + seg] = first_contact_time_[static_cast<size_t>(s)];
      M["contact.sigma_true_m." + seg] = first_contact_sigma_[static_cast<size_t>(s)];
    }
  }
  if (fixture_) M["vf.violation_deg.max_commanded"] = vf_violation_max_ * kRad2Deg;
  if (fixture_) {
    // The same bound on the plant's true configuration.
    double mx = -1e300;
    const int ti = fixture_->theta_index(), qi = fixture_->insertion_index();
    for (int r = 0; r < rows; ++r) {
      const double th = rec_.at(r, c_psi_true_ + ti), q = rec_.at(r, c_psi_true_ + qi);
      if (std::isfinite(th) && std::isfinite(q)) mx = std::max(mx, fixture_->safe_angle(q) - th);
    }
    M["vf.violation_deg.max"] = std::max(mx, 0.0) * kRad2Deg;
    double q_min = 1e300;
    for (int r = 0; r < rows; ++r) q_min = std::min(q_min, rec_.at(r, c_psi_true_ + qi));
    if (q_min < 1e300) M["vf.insertion_min_mm"] = q_min * 1e3;
  }
  if (collision_) collision_->metrics(rec_, M);
  if (hybrid_) hybrid_->metrics(rec_, M);
  M["plant.max_residual"] = max_residual_;
  M["plant.failures"] = plant_failures_;
  M["runner.command_rejections"] = command_rejections_;
  if (mapping_) {
    M["teleop.max_joint_speed_mm_s"] = max_joint_speed_ * 1e3;
    M["teleop.joint_speed_limit_mm_s"] = limits_.q_dot_max * 1e3;
    M["teleop.rate_rejections"] = rate_rejections_;
    M["teleop.model_pos_error_mm.final"] = teleop_model_error_[0] * 1e3;
    M["teleop.model_ori_error_deg.final"] = teleop_model_error_[1] * kRad2Deg;
    M["teleop.model_axial_error_mm.final"] = teleop_model_error_[2] * 1e3;
    M["teleop.model_tilt_error_deg.final"] = teleop_model_error_[3] * kRad2Deg;
  }
  detail::add_control_metrics(sc_, robot_, rec_, {c_t_, c_psi_d_, c_psi_true_}, ctrl, M);
  // Checks.
  for (const CheckSpec& c : sc_.checks) {
    CheckResult cr;
    cr.name = c.name.empty() ? c.metric + " " + c.op + " " + shortest(c.limit) : c.name;
    cr.limit = c.limit;
    const auto it = M.find(c.metric);
    cr.value = it == M.end() ? kNaN : it->second;
    cr.ok = check_passes(c.op, cr.value, c.limit);
    res.checks.push_back(cr);
  }
  for (const Event& e : events_) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(3) << e.t << " s: " << e.what;
    if (e.segment >= 0) os << " " << robot_.stage(robot_.segment_stages()[static_cast<size_t>(e.segment)]).name;
    res.events.push_back(os.str());
  }
  return res;
}

void Loop::fill_report(ReportData& data, const RunResult& res) const {
  data.scenario = sc_.name;
  data.robot = robot_.name();
  data.seed = sc_.seed;
  data.title = sc_.name + " on " + robot_.name();
  data.facts.push_back({"controller", sc_.controller.type});
  data.facts.push_back({"duration", shortest(sc_.duration) + " s"});
  data.facts.push_back({"joint rate", shortest(sc_.rates.joint) + " Hz"});
  if (!sc_.description.empty()) data.facts.push_back({"description", sc_.description});
  for (size_t s = 0; s < points_per_segment_.size(); ++s) {
    data.links.push_back(detail::segment_link(robot_.stage(robot_.segment_stages()[s])));
  }
  for (int f = 0; f < frames_; ++f) {
    data.time.push_back(frame_time_[static_cast<size_t>(f)]);
    ReportFrame fr;
    size_t base = static_cast<size_t>(f) * static_cast<size_t>(points_per_frame_);
    for (int P : points_per_segment_) {
      fr.centrelines.emplace_back(frame_points_.begin() + static_cast<long>(base),
                                  frame_points_.begin() + static_cast<long>(base + static_cast<size_t>(P)));
      base += static_cast<size_t>(P);
    }
    if (frame_has_target_[static_cast<size_t>(f)]) fr.target = frame_target_[static_cast<size_t>(f)];
    for (const FrameContact& c : frame_contacts_) {
      if (c.frame != f) continue;
      ReportContact rc;
      rc.p_W = c.p;
      const std::string seg = c.segment >= 0 && c.segment < nseg_ ? robot_.stage(robot_.segment_stages()[static_cast<size_t>(c.segment)]).name : std::string("body");
      if (c.estimated) {
        char buf[96];
        std::snprintf(buf, sizeof buf, " (estimated, sigma %.1f +- %.1f mm)", c.sigma * 1e3, c.sigma_std * 1e3);
        rc.label = seg + buf;
        rc.estimated = true;
      } else {
        rc.f_W = c.f;
        rc.label = seg + " (plant)";
      }
      fr.contacts.push_back(rc);
    }
    data.frames.push_back(std::move(fr));
  }
  for (const ObstacleSpec& o : sc_.obstacles) {
    ReportObstacle ro;
    ro.name = o.name.empty() ? o.type : o.name;
    ro.p = o.center;
    ro.axis = o.axis.norm() > 0 ? Vec3(o.axis.normalized()) : Vec3(Vec3::UnitZ());
    ro.radius = o.radius;
    ro.length = o.length;
    if (o.type == "sphere") ro.kind = ObstacleKind::kSphere;
    else if (o.type == "cylinder") { ro.kind = ObstacleKind::kCylinder; if (ro.length <= 0) ro.length = 0.1; ro.p -= 0.5 * ro.length * ro.axis; }
    else if (o.type == "plane") ro.kind = ObstacleKind::kPlane;
    else if (o.type == "block" || o.type == "diamond_block") {
      // Drawn as the plane of its top face (the page has no box): normal = the frame's z.
      ro.kind = ObstacleKind::kPlane;
      ro.axis = (math::rot_z(o.rpy.z()) * math::rot_y(o.rpy.y()) * math::rot_x(o.rpy.x())).col(2);
    }
    else { ro.kind = ObstacleKind::kTube; ro.thickness = 0.001; if (ro.length <= 0) ro.length = 0.05; }
    data.obstacles.push_back(ro);
  }
  for (const Event& e : events_) {
    std::string label = e.what;
    if (e.segment >= 0) label += " " + robot_.stage(robot_.segment_stages()[static_cast<size_t>(e.segment)]).name;
    data.events.push_back({e.t, label});
  }
  // Plots.
  const std::vector<double> time = rec_.column_values(c_t_);
  auto series = [&](int col, double scale, const std::string& name, const std::string& unit) {
    return rec_.series(col, scale, name, unit);
  };
  for (int s = 0; s < nseg_; ++s) {
    const model::Stage& st = robot_.stage(robot_.segment_stages()[static_cast<size_t>(s)]);
    ReportPlot p;
    p.id = "config-" + st.name;
    p.title = "Configuration of " + st.name + " (desired, true, tracker)";
    p.y_label = "angle";
    p.time = time;
    for (int c = 0; c < 2; ++c) {
      const int j = st.psi_offset + c;
      const std::string nm = robot_.psi_names()[static_cast<size_t>(j)];
      p.series.push_back(series(c_psi_d_ + j, kRad2Deg, nm + " desired", "deg"));
      p.series.push_back(series(c_psi_true_ + j, kRad2Deg, nm + " true", "deg"));
      p.series.push_back(series(c_psi_meas_ + j, kRad2Deg, nm + " tracker", "deg"));
    }
    data.plots.push_back(std::move(p));
  }
  {
    ReportPlot p;
    p.id = "tip-error";
    p.title = "Tip position error (desired - true)";
    p.y_label = "distance";
    p.time = time;
    ReportSeries s;
    s.name = "|tip error|";
    s.unit = "mm";
    for (int r = 0; r < rec_.rows(); ++r) {
      Vec3 d;
      for (int i = 0; i < 3; ++i) d[i] = rec_.at(r, c_tip_des_ + i) - rec_.at(r, c_tip_true_ + i);
      s.values.push_back(d.norm() * 1e3);
    }
    p.series.push_back(std::move(s));
    data.plots.push_back(std::move(p));
  }
  {
    ReportPlot p;
    p.id = "joints";
    p.title = "Joint positions (commanded and measured)";
    p.y_label = "position";
    p.time = time;
    for (int i = 0; i < m_; ++i) {
      p.series.push_back(series(c_q_cmd_ + i, 1e3, robot_.q_names()[static_cast<size_t>(i)] + " cmd", "mm"));
      p.series.push_back(series(c_q_meas_ + i, 1e3, robot_.q_names()[static_cast<size_t>(i)] + " meas", "mm"));
    }
    data.plots.push_back(std::move(p));
  }
  {
    ReportPlot p;
    p.id = "line-forces";
    p.title = "Actuation forces (load cells)";
    p.y_label = "force";
    p.time = time;
    for (int i = 0; i < m_; ++i) p.series.push_back(series(c_effort_ + i, 1.0, robot_.q_names()[static_cast<size_t>(i)], "N"));
    data.plots.push_back(std::move(p));
  }
  if (collision_) collision_->report(rec_, res.metrics, data);
  if (hybrid_) hybrid_->report(rec_, data);
  data.metrics = res.metrics;
  for (const CheckResult& c : res.checks) data.checks.push_back({c.name, c.ok, c.value, c.limit});
  data.scenario_yaml = sc_.text;
}

// ---- Running -----------------------------------------------------------------------------

namespace {

class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && isatty(2)), start_(std::chrono::steady_clock::now()) {}
  void update(double fraction, double t) {
    if (!enabled_) return;
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int pct = static_cast<int>(fraction * 100.0);
    if (el < 1.0 || pct == last_) return;
    last_ = pct;
    const int w = 30, fill = pct * w / 100;
    std::cerr << "\r[" << std::string(static_cast<size_t>(fill), '=') << std::string(static_cast<size_t>(w - fill), ' ')
              << "] " << std::setw(3) << pct << "%  t = " << std::fixed << std::setprecision(2) << t << " s" << std::flush;
    shown_ = true;
  }
  ~Progress() {
    if (shown_) std::cerr << "\r" << std::string(60, ' ') << "\r" << std::flush;
  }

 private:
  bool enabled_, shown_ = false;
  int last_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

std::string summary_json(const RunResult& r) {
  nlohmann::ordered_json j;
  j["scenario"] = r.scenario;
  j["seed"] = r.seed;
  nlohmann::ordered_json m = nlohmann::ordered_json::object();
  for (const auto& [k, v] : r.metrics) m[k] = std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json();
  j["metrics"] = m;
  nlohmann::ordered_json checks = nlohmann::ordered_json::array();
  for (const CheckResult& c : r.checks) {
    checks.push_back({{"name", c.name}, {"ok", c.ok},
                      {"value", std::isfinite(c.value) ? nlohmann::ordered_json(c.value) : nlohmann::ordered_json()},
                      {"limit", c.limit}});
  }
  j["checks"] = checks;
  j["events"] = r.events;
  return j.dump(2) + "\n";
}

RunResult run_scenario(const Scenario& sc, const model::Robot& robot, Simulation& sim, const RunOptions& opt) {
  Loop loop(sc, robot, sim);
  Progress progress(!opt.quiet);
  const auto start = std::chrono::steady_clock::now();
  double jitter_sum = 0.0;
  int overruns = 0;
  auto last = start;
  for (int k = 0; k < loop.num_ticks(); ++k) {
    if (opt.real_time) {
      const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                        std::chrono::duration<double>(k * loop.dt()));
      const auto now = std::chrono::steady_clock::now();
      if (now > deadline + std::chrono::duration<double>(loop.dt())) ++overruns;
      std::this_thread::sleep_until(deadline);
      const auto woke = std::chrono::steady_clock::now();
      if (k > 0) {
        const double period = std::chrono::duration<double>(woke - last).count();
        jitter_sum += (period - loop.dt()) * (period - loop.dt());
      }
      last = woke;
    }
    loop.tick(k);
    if ((k & 255) == 0) progress.update(static_cast<double>(k) / loop.num_ticks(), k * loop.dt());
  }
  RunResult res = loop.finish();
  res.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  res.overruns = overruns;
  res.period_jitter_s = loop.num_ticks() > 1 ? std::sqrt(jitter_sum / (loop.num_ticks() - 1)) : 0.0;
  if (!opt.write_files) return res;

  namespace fs = std::filesystem;
  const fs::path dir = opt.out_dir.empty() ? fs::path("runs") / (sc.name + "-" + timestamp()) : opt.out_dir;
  const fs::path partial = dir.string() + ".partial";
  try {
    fs::remove_all(partial);
    fs::create_directories(partial);
    write_text(partial / "scenario.yaml", sc.text);
    write_text(partial / "timeseries.csv", loop.recorder().csv());
    write_text(partial / "summary.json", summary_json(res));
    if (opt.write_report) {
      ReportData data;
      loop.fill_report(data, res);
      write_report(data, partial);
    }
    if (fs::exists(dir)) fs::remove_all(dir);
    fs::rename(partial, dir);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    throw;
  }
  res.dir = dir;
  return res;
}

}  // namespace tendril::app
