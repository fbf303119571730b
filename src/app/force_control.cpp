#include "tendril/app/force_control.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tendril/app/experiment.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/from_pose.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/actuation.hpp"

namespace tendril::app {

using model::Robot;

namespace {

int steps_of(double t, double rate) { return static_cast<int>(std::lround(t * rate)); }

int divider(double fast, double slow, const char* what) {
  const double r = fast / slow;
  const int d = static_cast<int>(std::lround(r));
  if (d < 1 || std::abs(r - d) > 1e-9) {
    throw InputError(std::string(what) + ": must divide the joint rate");
  }
  return d;
}

// Homing as the runner does it: the servos drive the straight robot to q and it settles.
void home(sim::Plant& plant, const Eigen::Ref<const VecX>& q, double dt, double seconds) {
  plant.set_position_commands(q);
  const int n = steps_of(seconds, 1.0 / dt);
  double t = -n * dt;
  for (int k = 0; k < n; ++k, t += dt) {
    plant.write(t, dt);
    plant.step(dt);
  }
}

}  // namespace

const char* estimator_configuration_name(EstimatorConfiguration c) {
  return c == EstimatorConfiguration::kTracked ? "tracked" : "commanded";
}

bool CalibrationScanOptions::is_valid(const Robot& robot, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  int s = -1;
  try {
    s = robot.stage_index(segment);
  } catch (const InputError& e) {
    return fail(std::string("segment: ") + e.what());
  }
  if (robot.stage(s).type != model::StageType::kSegment) return fail("segment: '" + segment + "' is not a continuum segment");
  if (!(delta_max >= delta_min)) return fail("delta_max: must be >= delta_min");
  if (!(delta_step > 0.0)) return fail("delta_step: must be positive");
  if (!(theta_max > theta_min)) return fail("theta_max: must be > theta_min");
  if (!(sweep_time > 0.0)) return fail("sweep_time: must be positive");
  if (!(sample_rate > 0.0) || !(joint_rate >= sample_rate)) return fail("sample_rate: must be positive and <= joint_rate");
  if (psi_base.size() != 0 && psi_base.size() != robot.num_psi()) {
    return fail("psi_base: must have " + std::to_string(robot.num_psi()) + " values");
  }
  if (!grid.is_valid(why)) return false;
  return true;
}

CalibrationScanResult calibrate_uncertainty_table(const Robot& robot, const sim::PlantOptions& plant_options,
                                                  const CalibrationScanOptions& o, std::uint64_t seed) {
  std::string why;
  if (!o.is_valid(robot, &why)) throw InputError("calibration scan: " + why);
  const int stage = robot.stage_index(o.segment);
  const model::Stage& st = robot.stage(stage);
  const int it = st.psi_offset, id = it + 1;
  CalibrationScanResult out{statics::UncertaintyTable(o.grid, st.q_count, o.segment),
                            statics::UncertaintyTable(o.grid, 2, o.segment), 0, 0, 0, 0.0};

  sim::Plant plant(robot, plant_options, seed);
  // EM trackers on the segment's base and end disks (the base: the previous segment's end disk
  // or the robot's base disk), for the configuration the plant actually reached.
  int tracker_base = -1, tracker_end = -1;
  if (o.record_configuration) {
    const auto& segs = robot.segment_stages();
    const size_t pos = static_cast<size_t>(std::find(segs.begin(), segs.end(), stage) - segs.begin());
    const std::string base_name = pos == 0 ? "tracker.base" : "tracker." + robot.stage(segs[pos - 1]).name;
    for (size_t k = 0; k < plant.trackers().size(); ++k) {
      if (plant.trackers()[k].name == base_name) tracker_base = static_cast<int>(k);
      if (plant.trackers()[k].name == "tracker." + st.name) tracker_end = static_cast<int>(k);
    }
  }
  Pose X_base, X_end;
  Vec2 lag;
  kinematics::Workspace ws(robot);
  statics::StaticsWorkspace sws(robot);
  const double dt = 1.0 / o.joint_rate;
  const int div = divider(o.joint_rate, o.sample_rate, "calibration scan: sample_rate");
  VecX psi = o.psi_base.size() ? o.psi_base : robot.psi_home();
  const double th_hi = std::min(o.theta_max, robot.psi_max()[it]);
  const double th_lo = std::max(o.theta_min, robot.psi_min()[it]);
  VecX q(robot.num_q()), tau(robot.num_q()), dev(st.q_count);
  auto command = [&](const VecX& p) {
    q = kinematics::inverse_position(robot, ws, p);
    q += statics::compensation(robot, sws, p, Vec6::Zero(), VecX(), {});
    plant.set_position_commands(q);
  };
  psi[it] = th_hi;
  psi[id] = o.delta_min;
  command(psi);
  home(plant, q, dt, 1.5);
  double t = 0.0;
  const int n_sweep = steps_of(o.sweep_time, o.joint_rate);
  const int n_settle = steps_of(0.5, o.joint_rate);
  const double rate = (th_hi - th_lo) / o.sweep_time;
  const int n_delta = static_cast<int>(std::floor((o.delta_max - o.delta_min) / o.delta_step + 1e-9)) + 1;
  for (int j = 0; j < n_delta; ++j) {
    psi[id] = o.delta_min + j * o.delta_step;
    for (int pass = 0; pass < 2; ++pass) {  // 0: bending (theta falls), 1: straightening
      const double from = pass == 0 ? th_hi : th_lo;
      const double sign = pass == 0 ? -1.0 : 1.0;
      // Settle at the start of the sweep (delta changes at straight cost nothing).
      psi[it] = from;
      command(psi);
      for (int k = 0; k < n_settle; ++k, t += dt) {
        plant.read(t, dt);
        plant.write(t, dt);
        plant.step(dt);
      }
      for (int k = 0; k <= n_sweep; ++k, t += dt) {
        psi[it] = from + sign * rate * (k * dt);
        command(psi);
        plant.read(t, dt);
        plant.write(t, dt);
        plant.step(dt);
        if (k % div != 0 || k < div) continue;
        // The load cells lag the command by the servo; the sample belongs to the configuration
        // the plant was commanded to (the estimator will be used the same way).
        plant.joint_efforts(tau);
        tau = -tau;  // load cells read tension positive (docs/plant.md); statics pushes positive
        const VecX& tau_model = statics::actuation_forces(robot, sws, psi, Vec6::Zero());
        dev = tau.segment(st.q_offset, st.q_count) - tau_model.segment(st.q_offset, st.q_count);
        const statics::MotionDirection dir =
            pass == 0 ? statics::MotionDirection::kBending : statics::MotionDirection::kStraightening;
        out.table.add_sample(dir, psi[it], psi[id], dev);
        ++out.samples;
        if (tracker_base >= 0 && tracker_end >= 0 && plant.tracker_pose(tracker_base, X_base) &&
            plant.tracker_pose(tracker_end, X_end)) {
          const kinematics::SegmentConfiguration c = kinematics::configuration_from_poses(X_base, X_end);
          lag[0] = c.theta - psi[it];
          lag[1] = c.delta_defined ? std::remainder(c.delta - psi[id], 2.0 * M_PI) : 0.0;
          out.configuration.add_sample(dir, psi[it], psi[id], lag);
          ++out.configuration_samples;
        }
      }
    }
  }
  out.empty_nodes = out.table.finish_samples();
  out.configuration.finish_samples();
  out.simulated_time = t;
  return out;
}

// ---------------------------------------------------------------------------------------------

bool ForceTrialOptions::is_valid(const Robot& robot, std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (psi0.size() != robot.num_psi() || !psi0.allFinite()) {
    return fail("psi0: must have " + std::to_string(robot.num_psi()) + " finite values");
  }
  if (!(push_direction.norm() > 1e-9) || !push_direction.allFinite()) return fail("push_direction: must be non-zero");
  if (!(force >= 0.0) || !std::isfinite(force)) return fail("force: must be >= 0");
  if (!(step_time >= 0.0) || !(duration > step_time)) return fail("duration: must exceed step_time");
  if (!(ramp_time >= 0.0) || ramp_time > duration - step_time) return fail("ramp_time: must be in [0, duration - step_time]");
  if (!(settle_window > 0.0) || settle_window > duration - step_time) return fail("settle_window: must be in (0, duration - step_time]");
  if (!(block_stiffness > 0.0)) return fail("block_stiffness: must be positive");
  if (!(approach_gap >= 0.0)) return fail("approach_gap: must be >= 0");
  if (!(probe_radius > 0.0)) return fail("probe_radius: must be positive");
  if (!(force_rate > 0.0) || !(record_rate > 0.0) || !(joint_rate >= force_rate)) return fail("rates: must be positive, force_rate <= joint_rate");
  if (!hybrid.is_valid(why)) return false;
  if (!sensing.is_valid(why)) return false;
  return true;
}

ForceTrialResult run_force_trial(const Robot& robot, const ForceTrialOptions& o, std::uint64_t seed) {
  std::string why;
  if (!o.is_valid(robot, &why)) throw InputError("force trial: " + why);
  const double dt = 1.0 / o.joint_rate;
  const int div_force = divider(o.joint_rate, o.force_rate, "force trial: force_rate");
  const int div_rec = divider(o.joint_rate, o.record_rate, "force trial: record_rate");
  const double dt_force = div_force * dt;
  const Vec3 d = o.push_direction.normalized();
  const Mat3& R_WB = robot.X_WB().R;

  control::HybridController hc(robot, o.hybrid);
  hc.reset(o.psi0);
  const VecX q0 = hc.joint_command(VecX());

  // Where the true probe is once homed: the block is placed against it.
  sim::PlantOptions po = o.plant;
  po.statics.probe_radius = o.probe_radius;
  Vec3 p_probe_W;
  {
    sim::Plant dry(robot, po, seed);
    home(dry, q0, dt, 1.5);
    p_probe_W = dry.equilibrium().tip.p;
  }
  const Vec3 d_W = R_WB * d;
  sim::Obstacle block;
  block.kind = sim::ObstacleKind::kBlock;
  block.name = "silicone block";
  block.stiffness = o.block_stiffness;
  block.size = Vec3(0.06, 0.06, 0.02);
  block.X_WT.p = p_probe_W + (o.probe_radius + o.approach_gap) * d_W;
  {
    const Vec3 z = -d_W;
    const Vec3 a = std::abs(z.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 x = (a - a.dot(z) * z).normalized();
    block.X_WT.R.col(0) = x;
    block.X_WT.R.col(1) = z.cross(x);
    block.X_WT.R.col(2) = z;
  }
  po.obstacles.push_back(block);
  sim::Plant plant(robot, po, seed);
  home(plant, q0, dt, 1.5);

  if (robot.num_segments() != 1 && o.table) {
    throw InputError("force trial: one uncertainty table per segment is needed; give none or use a one-segment robot");
  }
  control::IntrinsicWrenchSensor sensor(robot, o.sensing,
                                        o.table ? std::vector<const statics::UncertaintyTable*>{o.table}
                                                : std::vector<const statics::UncertaintyTable*>{});
  sensor.set_force_calibration(o.force_calibration);
  if (o.table && o.capstan.identified) sensor.set_capstan_friction({o.capstan});
  const control::ContactDescription contact = control::point_contact(-d);
  const statics::ContactPrior prior = control::contact_prior(contact);
  hc.engage(contact);

  kinematics::Workspace ws(robot);
  const Pose X_des = kinematics::forward_kinematics(robot, ws, o.psi0);
  const int seg_stage = robot.segment_stages().back();

  ForceTrialResult r;
  const int n = steps_of(o.duration, o.joint_rate);
  const size_t rows = static_cast<size_t>(n / div_rec + 1);
  r.time.reserve(rows);
  r.f_ref.reserve(rows);
  r.f_true.reserve(rows);
  r.f_est.reserve(rows);
  VecX tau(robot.num_q()), lambda_none;
  Vec6 w_s = Vec6::Zero(), w_ref = Vec6::Zero();
  const int ft = plant.ft_index();
  if (o.source == control::WrenchSource::kSensor && ft < 0) {
    throw InputError("force trial: source sensor: the plant has no tip force sensor");
  }
  // Trackers of the segments' base and end disks (names as the plant gives them).
  const int nseg = robot.num_segments();
  std::vector<int> tracker_end(static_cast<size_t>(nseg), -1);
  int tracker_base = -1;
  for (size_t k = 0; k < plant.trackers().size(); ++k) {
    const std::string& nm = plant.trackers()[k].name;
    if (nm == "tracker.base") tracker_base = static_cast<int>(k);
    for (int s = 0; s < nseg; ++s) {
      if (nm == "tracker." + robot.stage(robot.segment_stages()[static_cast<size_t>(s)]).name) {
        tracker_end[static_cast<size_t>(s)] = static_cast<int>(k);
      }
    }
  }
  const bool tracked = o.estimator_configuration == EstimatorConfiguration::kTracked;
  if (tracked && (tracker_base < 0 || tracker_end.back() < 0)) {
    throw InputError("force trial: estimator_configuration tracked: the plant has no trackers on the base and end disks");
  }
  VecX psi_est = o.psi0;
  Pose X_base, X_end;
  double t = 0.0;
  double peak = 0.0;
  for (int k = 0; k < n; ++k, t = k * dt) {
    plant.read(t, dt);
    double f_ref = t >= o.step_time ? o.force : 0.0;
    if (o.ramp_time > 0.0 && t >= o.step_time) f_ref = o.force * std::min(1.0, (t - o.step_time) / o.ramp_time);
    if (k % div_force == 0) {
      w_ref.setZero();
      w_ref.head<3>() = -f_ref * d;
      plant.joint_efforts(tau);
      tau = -tau;  // tension-positive load cells -> push-positive actuation forces
      psi_est = hc.psi();
      if (tracked) {
        // III.9-III.11: each segment's theta, delta from its base and end disk poses; delta is
        // unwrapped next to the command (undefined when straight: the command's).
        for (int s = 0; s < nseg; ++s) {
          const int tb = s == 0 ? tracker_base : tracker_end[static_cast<size_t>(s - 1)];
          const int te = tracker_end[static_cast<size_t>(s)];
          if (tb < 0 || te < 0 || !plant.tracker_pose(tb, X_base) || !plant.tracker_pose(te, X_end)) continue;
          const kinematics::SegmentConfiguration c = kinematics::configuration_from_poses(X_base, X_end);
          const int j = robot.stage(robot.segment_stages()[static_cast<size_t>(s)]).psi_offset;
          psi_est[j] = std::clamp(c.theta, robot.psi_min()[j], robot.psi_max()[j]);
          if (c.delta_defined) psi_est[j + 1] = hc.psi()[j + 1] + std::remainder(c.delta - hc.psi()[j + 1], 2.0 * M_PI);
        }
      }
      const Vec6 w_est = sensor.update(psi_est, hc.state().psi_dot, tau, prior);
      if (t >= o.step_time) {
        r.raw_estimate.push_back(sensor.raw().head<3>());
        r.true_force.push_back(R_WB.transpose() * plant.equilibrium().probe_force_W);
        r.direction.push_back(sensor.direction(robot.num_segments() - 1));
      }
      if (o.source == control::WrenchSource::kEstimator) {
        w_s = w_est;
      } else {
        Vec6 F_W;
        for (int i = 0; i < 6; ++i) F_W[i] = plant.state().value(ft + i);
        Vec6 F0;
        F0.head<3>() = R_WB.transpose() * F_W.head<3>();
        F0.tail<3>() = R_WB.transpose() * F_W.tail<3>();
        const statics::StaticsWorkspace& sws = hc.statics_workspace();
        w_s = control::shift_wrench(F0, sws.kin.X_0[static_cast<size_t>(seg_stage)].p, sws.kin.tip.p);
      }
      const Pose& X = hc.statics_workspace().kin.tip;
      const Vec6 t_des = control::pose_twist(X_des, X, o.motion_gain, 0.0, Vec6::Zero());
      hc.update(t_des, w_ref, w_s, dt_force, lambda_none);
      plant.set_position_commands(hc.q_des());
    }
    plant.write(t, dt);
    plant.step(dt);
    const sim::StaticsResult& eq = plant.equilibrium();
    if (!eq.converged) ++r.plant_failures;
    const double f_true = -(R_WB.transpose() * eq.probe_force_W).dot(d);
    if (t >= o.step_time) {
      peak = std::max(peak, f_true);
      if (t > o.step_time + 0.3 && eq.probe_gap > 0.0) r.contact_lost = true;
    }
    if (k % div_rec == 0) {
      r.time.push_back(t);
      r.f_ref.push_back(f_ref);
      r.f_true.push_back(f_true);
      r.f_est.push_back(-w_s.head<3>().dot(d));
    }
  }
  // Metrics of the step response: steady state over the settle window; rise time from 10 % to
  // 90 % of that final value (the usual definition; the offset from the reference is the sse).
  const double inf = std::numeric_limits<double>::infinity();
  double sum_t = 0.0, sum_e = 0.0;
  int cnt = 0;
  for (size_t i = 0; i < r.time.size(); ++i) {
    if (r.time[i] >= o.duration - o.settle_window) {
      sum_t += r.f_true[i];
      sum_e += r.f_est[i];
      ++cnt;
    }
  }
  r.steady_true = cnt ? sum_t / cnt : 0.0;
  r.steady_est = cnt ? sum_e / cnt : 0.0;
  double t10 = inf, t90 = inf;
  const double f_final = r.steady_true;
  if (f_final > 0.0) {
    for (size_t i = 0; i < r.time.size(); ++i) {
      if (r.time[i] < o.step_time) continue;
      if (t10 == inf && r.f_true[i] >= 0.1 * f_final) t10 = r.time[i];
      if (t90 == inf && r.f_true[i] >= 0.9 * f_final) t90 = r.time[i];
    }
  }
  r.rise_time = (t90 < inf && t10 < inf) ? t90 - t10 : inf;
  r.overshoot = f_final > 0.0 ? std::max(0.0, (peak - f_final) / f_final) : 0.0;
  r.sse = std::abs(r.steady_true - o.force);
  r.estimate_error = std::abs(r.steady_est - r.steady_true);
  return r;
}

ForceCalibrationResult calibrate_force_estimator(const Robot& robot, const ForceCalibrationOptions& o,
                                                 std::uint64_t seed) {
  if (robot.num_segments() < 1) throw InputError("force calibration: the robot has no segment");
  if (!(o.max_force > 0.0) || !(o.ramp_time > 0.0) || !(o.hold_time > 0.0) || !(o.block_stiffness > 0.0) ||
      !(o.ridge > 0.0)) {
    throw InputError("force calibration: max_force, ramp_time, hold_time, block_stiffness, ridge: must be positive");
  }
  if (o.directions.empty() || o.deltas.empty()) throw InputError("force calibration: directions, deltas: must not be empty");
  std::vector<double> thetas = o.thetas;
  if (thetas.empty()) {
    for (int d = 15; d <= 85; d += 10) thetas.push_back(d * 3.14159265358979323846 / 180.0);
  }
  std::sort(thetas.begin(), thetas.end());
  const model::Stage& st = robot.stage(robot.segment_stages().back());
  using Mat34 = Eigen::Matrix<double, 3, 4>;
  using Mat4 = Eigen::Matrix<double, 4, 4>;
  // fits[delta][theta][direction]
  const size_t nt = thetas.size(), nd = o.deltas.size();
  std::vector<Mat34> fit(nd * nt * 2, Mat34::Zero());
  std::vector<bool> have(nd * nt * 2, false);
  ForceCalibrationResult out{statics::UncertaintyTable(o.grid, 12, st.name), 0, 0, 0.0, 0.0};
  Mat34 prior_A = Mat34::Zero();
  prior_A.leftCols<3>().setIdentity();
  double se_before = 0.0, se_after = 0.0;
  std::vector<std::pair<Eigen::Vector4d, Vec3>> samples[2];
  for (size_t id = 0; id < nd; ++id) {
    for (size_t it = 0; it < nt; ++it) {
      samples[0].clear();
      samples[1].clear();
      for (size_t k = 0; k < o.directions.size(); ++k) {
        ForceTrialOptions t = o.trial;
        if (t.psi0.size() != robot.num_psi()) t.psi0 = robot.psi_home();
        t.psi0[st.psi_offset] = thetas[it];
        t.psi0[st.psi_offset + 1] = o.deltas[id];
        t.push_direction = o.directions[k];
        t.force = o.max_force;
        t.ramp_time = o.ramp_time;
        t.duration = t.step_time + o.ramp_time + o.hold_time;
        t.settle_window = o.hold_time;
        t.block_stiffness = o.block_stiffness;
        t.source = control::WrenchSource::kSensor;
        t.force_calibration = nullptr;
        const ForceTrialResult r = run_force_trial(robot, t, derive_seed(seed, out.trials));
        ++out.trials;
        for (size_t i = 0; i < r.raw_estimate.size(); ++i) {
          Eigen::Vector4d x;
          x << r.raw_estimate[i], 1.0;
          samples[static_cast<int>(r.direction[i])].push_back({x, r.true_force[i]});
        }
      }
      const size_t total = samples[0].size() + samples[1].size();
      for (int dir = 0; dir < 2; ++dir) {
        // A direction seen only in transients (a few samples, little excitation) is not fitted;
        // it takes the other direction's fit below.
        if (samples[dir].size() < 100 || 5 * samples[dir].size() < total) continue;
        Mat4 S_xx = o.ridge * Mat4::Identity();
        Mat34 S_yx = o.ridge * prior_A;
        for (const auto& [x, y] : samples[dir]) {
          S_xx.noalias() += x * x.transpose();
          S_yx.noalias() += y * x.transpose();
        }
        const Mat34 A = S_yx * S_xx.inverse();
        const size_t idx = (id * nt + it) * 2 + static_cast<size_t>(dir);
        fit[idx] = A;
        have[idx] = true;
        for (const auto& [x, y] : samples[dir]) {
          se_before += (x.head<3>() - y).squaredNorm();
          se_after += (A * x - y).squaredNorm();
          ++out.samples;
        }
      }
    }
  }
  // A direction without samples takes the other's fit; a configuration without any, identity.
  for (size_t c = 0; c < nd * nt; ++c) {
    for (int dir = 0; dir < 2; ++dir) {
      const size_t a = c * 2 + static_cast<size_t>(dir), b = c * 2 + static_cast<size_t>(1 - dir);
      if (!have[a]) fit[a] = have[b] ? fit[b] : prior_A;
    }
  }
  const statics::UncertaintyGrid& g = o.grid;
  Eigen::Matrix<double, 12, 1> v;
  for (int dir = 0; dir < 2; ++dir) {
    for (int i = 0; i < g.theta_nodes(); ++i) {
      const double th = g.theta_min + (g.theta_max - g.theta_min) * i / g.theta_cells;
      size_t hi = 0;
      while (hi < nt && thetas[hi] < th) ++hi;
      const size_t lo = hi == 0 ? 0 : hi - 1;
      const size_t h2 = std::min(hi, nt - 1);
      const double w = (h2 == lo || thetas[h2] == thetas[lo]) ? 0.0 : (th - thetas[lo]) / (thetas[h2] - thetas[lo]);
      for (int j = 0; j < g.delta_nodes(); ++j) {
        const double de = g.delta_min + (g.delta_max - g.delta_min) * j / g.delta_cells;
        size_t id = 0;
        for (size_t q = 1; q < nd; ++q) {
          if (std::abs(o.deltas[q] - de) < std::abs(o.deltas[id] - de)) id = q;
        }
        const Mat34 A = (1.0 - w) * fit[(id * nt + lo) * 2 + static_cast<size_t>(dir)] +
                        w * fit[(id * nt + h2) * 2 + static_cast<size_t>(dir)];
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) v[3 * r + c] = A(r, c);
          v[9 + r] = A(r, 3);
        }
        out.table.set_node(static_cast<statics::MotionDirection>(dir), i, j, v);
      }
    }
  }
  if (out.samples > 0) {
    out.rms_before = std::sqrt(se_before / out.samples);
    out.rms_after = std::sqrt(se_after / out.samples);
  }
  return out;
}

}  // namespace tendril::app
