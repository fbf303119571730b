#include "collision_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "tendril/kinematics/segment.hpp"
#include "tendril/model/error.hpp"
#include "tendril/statics/actuation.hpp"

namespace tendril::app {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr int kMaxDetections = 64;  // per segment (repeated impacts)
/// A detection with no plant contact on any segment within this time before it is a false
/// alarm: filter lag (0.25 s), the Q window and the ramp of a weak contact fit in it.
constexpr double kExplainWindowS = 1.0;

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

/// Per impact (onset k, before onset k + 1): the first instant in any of `detections` after
/// the onset, minus the onset; impacts without one are left out.
std::vector<double> impact_latencies(const std::vector<double>& onsets,
                                     const std::vector<const std::vector<double>*>& detections) {
  std::vector<double> lat;
  for (size_t k = 0; k < onsets.size(); ++k) {
    const double a = onsets[k];
    const double b = k + 1 < onsets.size() ? onsets[k + 1] : 1e300;
    double first = 1e300;
    for (const std::vector<double>* v : detections) {
      for (double t : *v) {
        if (t >= a && t < b) {
          first = std::min(first, t);
          break;
        }
      }
    }
    if (first < 1e300) lat.push_back(first - a);
  }
  return lat;
}

/// `<prefix>.detected_impacts.<nm>` and, from two impacts on, the mean, standard deviation and
/// spread (max - min) of the latencies as `<prefix>.detect_latency_s.{mean,std,spread}.<nm>`.
void add_impact_metrics(std::map<std::string, double>& M, const std::string& prefix,
                        const std::string& nm, const std::vector<double>& lat) {
  M[prefix + ".detected_impacts." + nm] = static_cast<double>(lat.size());
  if (lat.size() < 2) return;
  const auto [lo, hi] = std::minmax_element(lat.begin(), lat.end());
  double mean = 0.0, var = 0.0;
  for (double l : lat) mean += l;
  mean /= static_cast<double>(lat.size());
  for (double l : lat) var += (l - mean) * (l - mean);
  M[prefix + ".detect_latency_s.spread." + nm] = *hi - *lo;
  M[prefix + ".detect_latency_s.std." + nm] = std::sqrt(var / static_cast<double>(lat.size() - 1));
  M[prefix + ".detect_latency_s.mean." + nm] = mean;
}

}  // namespace

sensing::CollisionOptions collision_options(const Scenario& sc) {
  const CollisionSpec& c = sc.sensing.collision;
  sensing::CollisionOptions o;
  o.combination = c.detectors == "jfd"      ? sensing::DetectorCombination::kJfd
                  : c.detectors == "both"   ? sensing::DetectorCombination::kBoth
                  : c.detectors == "either" ? sensing::DetectorCombination::kEither
                                            : sensing::DetectorCombination::kSmd;
  o.smd.filter.window = c.filter_window;
  o.smd.filter.rate_hz = sc.rates.tracker;
  o.smd.window_q = c.window_q;
  o.smd.zeta = c.zeta;
  o.smd.zeta_alpha = c.zeta_alpha;
  o.smd.gate_wait_s = c.gate_wait_s;
  o.smd.threshold = c.threshold == "fixed" ? sensing::ThresholdMode::kFixed
                                           : sensing::ThresholdMode::kAdaptive;
  o.smd.epsilon = c.epsilon;
  o.smd.epsilon_floor = c.epsilon_floor;
  o.smd.epsilon_gain = c.epsilon_gain;
  o.smd.baseline_time = c.baseline_time;
  o.smd.baseline_cusum_weight = c.baseline_cusum_weight;
  o.smd.cusum_drift = c.cusum_drift;
  o.smd.cusum_limit = c.cusum_limit;
  o.distal_explains_s = c.distal_explains_s;
  o.onset_explains_s = c.onset_explains_s;
  o.proximal_onset_keeps_s = c.proximal_onset_keeps_s;
  o.locate_from_onset = c.locate_from_onset;
  o.contact.onset_search_s = c.contact_onset_search_s;
  o.contact.onset_search_after_s = c.contact_onset_search_after_s;
  o.jfd_onset_fraction = c.jfd_onset_fraction;
  // The sensor's data sheet: what the scenario's tracker claims (plant-model.md §3.1).
  const TrackerSpec& t = sc.plant.tracker;
  o.smd.tracker.jitter_position = t.jitter_position_rms;
  o.smd.tracker.jitter_angle = t.jitter_angle_rms;
  o.smd.tracker.bias_position = t.bias_position_rms;
  o.smd.tracker.bias_angle = t.bias_angle_rms;
  o.jfd.model = c.jfd_model == "fraction" ? sensing::JfdModel::kFraction : sensing::JfdModel::kCapstan;
  o.jfd.xi_floor = c.jfd_xi_floor;
  o.jfd.residual_fraction = c.jfd_residual_fraction;
  o.jfd.load_cell_noise = c.jfd_load_cell_noise;
  o.jfd.friction_fraction = c.jfd_friction_fraction;
  o.jfd.alpha = c.jfd_alpha;
  o.jfd.window_q = c.jfd_window_q;
  o.locate_contacts = c.locate;
  auto frame_of = [](const std::string& name) {
    sensing::ContactFrame f{};
    if (!sensing::contact_frame_from_name(name, f)) {
      throw InputError("sensing.collision.contact_model: unknown contact model '" + name + "'");
    }
    return f;
  };
  o.contact.frame = frame_of(c.contact_model);
  for (const std::string& m : c.contact_models) o.contact_models.push_back(frame_of(m));
  o.contact.exclude_free = c.contact_exclude_free;
  o.force_location.enabled = c.locate_with_load_cells || c.identify_with_load_cells;
  o.force_location.locate = c.locate_with_load_cells;
  o.force_location.identify = c.identify_with_load_cells;
  o.force_location.rate_hz = sc.rates.force;  // the load cells reach the detector at the force rate
  o.jfd_onset_extrapolate = c.jfd_onset_extrapolate;
  o.displacement_segments = c.displacement_segment_index;
  o.displacement.threshold = c.displacement_threshold;
  o.displacement.window_s = c.displacement_window_s;
  o.displacement.average = c.displacement_average;
  o.displacement.max_travel = c.displacement_max_travel;
  o.displacement.window_q = c.displacement_window_q;  // its rate and jitter: the SMD's (CollisionDetector)
  const std::string& r = sc.controller.reaction;
  o.reaction.mode = r == "stop_segments" ? sensing::ReactionMode::kStopConstrained
                    : r == "hold"        ? sensing::ReactionMode::kHoldAll
                                         : sensing::ReactionMode::kNone;
  o.reaction.stop_affected = c.stop_affected;
  std::string why;
  if (!o.is_valid(&why)) throw InputError("sensing.collision: " + why);
  return o;
}

CollisionMonitor::CollisionMonitor(const Scenario& sc, const model::Robot& robot,
                                   const hal::RobotInterface& hw, Recorder& rec,
                                   const sensing::CollisionOptions* options)
    : robot_(robot),
      spec_(sc.sensing.collision),
      nseg_(robot.num_segments()),
      det_(robot, options != nullptr ? *options : collision_options(sc)),
      ws_(robot) {
  const sensing::DetectorCombination comb = det_.options().combination;
  const std::string d = sensing::combination_name(comb);
  smd_on_ = comb != sensing::DetectorCombination::kJfd;
  jfd_on_ = comb != sensing::DetectorCombination::kSmd;
  if (jfd_on_) sws_ = std::make_unique<statics::StaticsWorkspace>(robot);
  tracker_end_.assign(static_cast<size_t>(nseg_), -1);
  for (size_t k = 0; k < hw.trackers().size(); ++k) {
    const std::string& nm = hw.trackers()[k].name;
    if (nm == "tracker.base") tracker_base_ = static_cast<int>(k);
    for (int s = 0; s < nseg_; ++s) {
      if (nm == "tracker." + robot.stage(robot.segment_stages()[static_cast<size_t>(s)]).name) {
        tracker_end_[static_cast<size_t>(s)] = static_cast<int>(k);
      }
    }
  }
  if (smd_on_) {
    if (tracker_base_ < 0) {
      throw InputError("sensing.collision: detectors '" + d +
                       "' need the EM tracker (plant.tracker.enabled) with a base sensor");
    }
    for (int s = 0; s < nseg_; ++s) {
      if (tracker_end_[static_cast<size_t>(s)] < 0) {
        throw InputError("sensing.collision: detectors '" + d + "' need a tracker at the end disk of " +
                         robot.stage(robot.segment_stages()[static_cast<size_t>(s)]).name);
      }
    }
  }
  X_MB_.resize(static_cast<size_t>(nseg_));
  X_MG_.resize(static_cast<size_t>(nseg_));
  effort_ = VecX::Zero(robot.num_q());
  force_psi_prev_ = VecX::Zero(robot.num_psi());
  force_psi_dot_ = VecX::Zero(robot.num_psi());
  psi_hold_ = VecX::Zero(robot.num_psi());
  held_.assign(static_cast<size_t>(nseg_), false);
  detections_.resize(static_cast<size_t>(nseg_));
  for (auto& v : detections_) v.reserve(kMaxDetections);
  last_detect_.assign(static_cast<size_t>(nseg_), kNaN);
  jfd_detections_.resize(static_cast<size_t>(nseg_));
  for (auto& v : jfd_detections_) v.reserve(kMaxDetections);
  jfd_last_detect_.assign(static_cast<size_t>(nseg_), kNaN);
  jfd_latched_.assign(static_cast<size_t>(nseg_), false);
  onsets_.resize(static_cast<size_t>(nseg_));
  for (auto& v : onsets_) v.reserve(kMaxDetections);
  last_on_.assign(static_cast<size_t>(nseg_), -1e300);

  for (int s = 0; s < nseg_; ++s) {
    const std::string& nm = robot.stage(robot.segment_stages()[static_cast<size_t>(s)]).name;
    const int a = rec.add_column("smd." + nm, "m");
    rec.add_column("smd_threshold." + nm, "m");
    rec.add_column("smd_detected." + nm, "");
    if (s == 0) c_smd_ = a;
  }
  if (jfd_on_) {
    for (int s = 0; s < nseg_; ++s) {
      const std::string& nm = robot.stage(robot.segment_stages()[static_cast<size_t>(s)]).name;
      const int a = rec.add_column("jfd." + nm, "N m");
      rec.add_column("jfd_threshold." + nm, "N m");
      rec.add_column("jfd_detected." + nm, "");
      if (s == 0) c_jfd_ = a;
    }
  }
  for (int s = 0; s < nseg_; ++s) {
    const std::string& nm = robot.stage(robot.segment_stages()[static_cast<size_t>(s)]).name;
    const int a = rec.add_column("contact_true." + nm, "");
    if (s == 0) c_contact_ = a;
  }
}

void CollisionMonitor::apply_reaction(VecX& psi_cmd, VecX& psi_dot_cmd) {
  const sensing::Reaction& r = det_.reaction();
  if (!r.any()) return;
  if (r.hold_all && !hold_all_) {
    for (int s = 0; s < nseg_; ++s) {
      if (!held_[static_cast<size_t>(s)]) continue;
      // keep what the segments stopped earlier hold
      const int o = robot_.stage(robot_.segment_stages()[static_cast<size_t>(s)]).psi_offset;
      psi_cmd.segment(o, 2) = psi_hold_.segment(o, 2);
    }
    psi_hold_ = psi_cmd;
    hold_all_ = true;
  }
  for (int s = 0; s < nseg_; ++s) {
    const auto i = static_cast<size_t>(s);
    if (r.stop[i] && !held_[i] && !hold_all_) {
      const int o = robot_.stage(robot_.segment_stages()[i]).psi_offset;
      psi_hold_.segment(o, 2) = psi_cmd.segment(o, 2);
      held_[i] = true;
    }
  }
  sensing::apply_reaction(robot_, r, psi_hold_, psi_cmd, psi_dot_cmd);
}

void CollisionMonitor::tracker_sample(double t, const VecX& psi_cmd, const VecX& psi_dot_cmd,
                                      const hal::RobotInterface& hw) {
  if (!smd_on_) return;
  Pose X_base;
  if (!hw.tracker_pose(tracker_base_, X_base)) return;  // dropout: the sample is skipped
  for (int s = 0; s < nseg_; ++s) {
    if (!hw.tracker_pose(tracker_end_[static_cast<size_t>(s)], X_MG_[static_cast<size_t>(s)])) return;
  }
  // A segment's base disk: the previous sensor, carried through any stage in between by the
  // model at the command (as the offline analyser does).
  kinematics::forward_kinematics(robot_, ws_, psi_cmd);
  const std::vector<int>& segs = robot_.segment_stages();
  for (int s = 0; s < nseg_; ++s) {
    const auto i = static_cast<size_t>(s);
    const Pose& X_prev_sensor = s == 0 ? X_base : X_MG_[i - 1];
    const Pose& X_0prev = s == 0 ? kinematics::stage_base_frame(robot_, ws_, segs[0])
                                 : ws_.X_0[static_cast<size_t>(segs[i - 1])];
    const Pose& X_0base = kinematics::stage_base_frame(robot_, ws_, segs[i]);
    X_MB_[i] = X_prev_sensor * (X_0prev.inverse() * X_0base);
  }
  det_.update_tracker(t, psi_cmd, psi_dot_cmd, X_MB_, X_MG_);
  for (int s = 0; s < nseg_; ++s) {
    const auto i = static_cast<size_t>(s);
    if (det_.smd(s).last().detected_now) {
      if (detections_[i].size() < detections_[i].capacity()) detections_[i].push_back(t);
      last_detect_[i] = t;
    } else if (spec_.rearm_s > 0.0 && det_.smd(s).state().detected && t - last_detect_[i] >= spec_.rearm_s) {
      det_.smd(s).rearm();
    }
    // Repeated impacts: the displacement test is rearmed with the SMD, rearm_s after it fired.
    if (sensing::DisplacementDrift* d = det_.displacement(s);
        d != nullptr && spec_.rearm_s > 0.0 && d->state().detected && t - d->state().detect_time >= spec_.rearm_s) {
      d->rearm();
    }
  }
}

void CollisionMonitor::force_sample(double t, const VecX& psi_cmd, const hal::RobotInterface& hw) {
  if (!jfd_on_) return;
  hw.joint_efforts(effort_);
  effort_ = -effort_;  // load cells read tension positive; the statics layer pushes positive
  // The command's rate over the force period (the capstan model needs the lines' direction).
  if (force_started_ && t > force_t_prev_) {
    force_psi_dot_ = (psi_cmd - force_psi_prev_) / (t - force_t_prev_);
  } else {
    force_psi_dot_.setZero();
  }
  force_psi_prev_ = psi_cmd;
  force_t_prev_ = t;
  force_started_ = true;
  const MatX& J = kinematics::joint_jacobian(robot_, ws_, psi_cmd);
  const VecX& tau_model = statics::actuation_forces(robot_, *sws_, psi_cmd, Vec6::Zero());
  det_.update_forces(t, psi_cmd, force_psi_dot_, J, effort_, tau_model);
  // Repeated impacts: the JFD is rearmed as the SMD is (rearm_s after its detection); its
  // instants feed the combined per-impact metrics (collision.detect_latency_s.*).
  for (int s = 0; s < nseg_; ++s) {
    const auto i = static_cast<size_t>(s);
    const bool detected = det_.jfd().state().segments[i].detected;
    if (detected && !jfd_latched_[i]) {
      if (jfd_detections_[i].size() < jfd_detections_[i].capacity()) jfd_detections_[i].push_back(t);
      jfd_last_detect_[i] = t;
    } else if (detected && spec_.rearm_s > 0.0 && t - jfd_last_detect_[i] >= spec_.rearm_s) {
      det_.jfd().rearm(s);
    }
    jfd_latched_[i] = det_.jfd().state().segments[i].detected;
  }
}

void CollisionMonitor::contact_sample(double t, const PlantTruth& truth) {
  // An onset counts when the segment was free for kDebounceS before (a rigid contact may chatter
  // on release).
  constexpr double kDebounceS = 0.1;
  for (int s = 0; s < nseg_; ++s) {
    const auto i = static_cast<size_t>(s);
    bool on = false;
    for (const PlantTruth::Contact& c : truth.contacts) on = on || c.segment == s;
    if (!on) continue;
    if (t - last_on_[i] > kDebounceS && onsets_[i].size() < onsets_[i].capacity()) onsets_[i].push_back(t);
    last_on_[i] = t;
  }
}

void CollisionMonitor::record(double* row, const PlantTruth& truth) const {
  for (int s = 0; s < nseg_; ++s) {
    const sensing::SmdSample& x = det_.smd(s).last();
    const bool ok = smd_on_ && x.valid && x.enabled;
    row[c_smd_ + 3 * s] = ok ? x.mu_b : kNaN;
    row[c_smd_ + 3 * s + 1] = ok ? x.epsilon : kNaN;
    row[c_smd_ + 3 * s + 2] = det_.smd(s).state().detected ? 1.0 : 0.0;
    if (jfd_on_) {
      const sensing::JfdSegment& j = det_.jfd().state().segments[static_cast<size_t>(s)];
      row[c_jfd_ + 3 * s] = j.chi;
      row[c_jfd_ + 3 * s + 1] = j.xi;
      row[c_jfd_ + 3 * s + 2] = j.detected ? 1.0 : 0.0;
    }
    double in_contact = 0.0;
    for (const PlantTruth::Contact& c : truth.contacts) in_contact += c.segment == s ? 1.0 : 0.0;
    row[c_contact_ + s] = in_contact > 0.0 ? 1.0 : 0.0;
  }
}

int CollisionMonitor::estimated_contacts(const VecX& psi_cmd, Estimated* out, int capacity) {
  int n = 0;
  bool fk = false;
  for (int s = 0; s < nseg_ && n < capacity; ++s) {
    const sensing::SegmentCollision& c = det_.segments()[static_cast<size_t>(s)];
    // d0 is the no-contact guess: the location is not resolved, so nothing is drawn.
    if (!c.located || !c.estimate.valid || c.estimate.disk == 0) continue;
    if (!fk) kinematics::forward_kinematics(robot_, ws_, psi_cmd);
    fk = true;
    const int st = robot_.segment_stages()[static_cast<size_t>(s)];
    const model::Stage& stage = robot_.stage(st);
    const int o = stage.psi_offset;
    const Pose X_BS = kinematics::segment_frame_at(stage.segment.length, psi_cmd[o], psi_cmd[o + 1],
                                                   c.estimate.sigma);
    const Pose& X_0B = kinematics::stage_base_frame(robot_, ws_, st);
    out[n++] = {s, robot_.X_WB().transform((X_0B * X_BS).p), c.estimate.sigma, c.estimate.sigma_std};
  }
  return n;
}

void CollisionMonitor::metrics(const Recorder& rec, std::map<std::string, double>& M) const {
  const int rows = rec.rows();
  const int c_t = rec.column("t");
  // Plant contact onsets per segment, and whether any segment touched, from the recorded flags.
  // Contact onsets at the joint rate (contact_sample); any contact from the recorded flags.
  const std::vector<std::vector<double>>& onsets = onsets_;
  std::vector<double> any_contact_t;  // instants with a contact somewhere
  for (int r = 0; r < rows; ++r) {
    bool any = false;
    const double t = rec.at(r, c_t);
    for (int s = 0; s < nseg_; ++s) any = any || rec.at(r, c_contact_ + s) > 0.5;
    if (any) any_contact_t.push_back(t);
  }
  auto contact_within = [&](double t) {
    // any plant contact in [t - window, t]
    const auto it = std::lower_bound(any_contact_t.begin(), any_contact_t.end(), t - kExplainWindowS);
    return it != any_contact_t.end() && *it <= t;
  };
  const double first_any = any_contact_t.empty() ? kNaN : any_contact_t.front();
  // The free-motion margin: the largest mu_b / epsilon away from any contact.
  if (smd_on_) {
    for (int s = 0; s < nseg_; ++s) {
      double mx = 0.0;
      for (int r = 0; r < rows; ++r) {
        const double mu = rec.at(r, c_smd_ + 3 * s), eps = rec.at(r, c_smd_ + 3 * s + 1);
        if (!std::isfinite(mu) || !(eps > 0.0) || contact_within(rec.at(r, c_t))) continue;
        mx = std::max(mx, mu / eps);
      }
      M["smd.max_ratio_free." + robot_.stage(robot_.segment_stages()[static_cast<size_t>(s)]).name] = mx;
    }
  }
  int false_alarms = 0, before_contact = 0, jfd_false_alarms = 0;
  int best_seg = -1;
  size_t best_impacts = 0;
  for (int s = 0; s < nseg_; ++s) {
    const auto i = static_cast<size_t>(s);
    const std::string& nm = robot_.stage(robot_.segment_stages()[i]).name;
    const sensing::SegmentCollision& c = det_.segments()[i];
    if (smd_on_) {
      // The first detection (with rearm_s the detector's own time is that of the latest).
      const double first = detections_[i].empty() ? kNaN : detections_[i].front();
      M["smd.detected." + nm] = c.smd_detected ? 1.0 : 0.0;
      if (c.smd_detected) M["smd.detect_time_s." + nm] = first;
      M["smd.detections." + nm] = static_cast<double>(detections_[i].size());
      for (double t : detections_[i]) {
        if (!contact_within(t)) ++false_alarms;
        if (!(t >= first_any)) ++before_contact;
      }
      if (c.smd_detected && !onsets[i].empty() && first >= onsets[i].front()) {
        M["smd.detect_latency_s." + nm] = first - onsets[i].front();
      }
    }
    if (jfd_on_) {
      for (double t : jfd_detections_[i]) {
        if (!contact_within(t)) ++jfd_false_alarms;
      }
      M["jfd.detections." + nm] = static_cast<double>(jfd_detections_[i].size());
      M["jfd.detected." + nm] = c.jfd_detected ? 1.0 : 0.0;
      if (c.jfd_detected) M["jfd.detect_time_s." + nm] = c.jfd_time;
      if (c.jfd_detected && !onsets[i].empty() && c.jfd_time >= onsets[i].front()) {
        M["jfd.detect_latency_s." + nm] = c.jfd_time - onsets[i].front();
      }
    }
    M["collision.detected." + nm] = c.collision ? 1.0 : 0.0;
    if (c.collision) {
      M["collision.time_s." + nm] = c.time;
      M["collision.role." + nm] = c.role == sensing::SegmentRole::kContact ? 1.0 : 2.0;
    } else {
      M["collision.role." + nm] = 0.0;
    }
    M["contact.impacts." + nm] = static_cast<double>(onsets[i].size());
    if (c.located && c.estimate.valid) {
      M["contact.sigma_est_m." + nm] = c.estimate.sigma;
      M["contact.sigma_std_m." + nm] = c.estimate.sigma_std;
      M["contact.disk_est." + nm] = c.estimate.disk;
      M["contact.samples." + nm] = c.estimate.samples;
    }
    // Per impact: the first SMD detection after its onset and before the next one.
    if (smd_on_ && !onsets[i].empty()) {
      add_impact_metrics(M, "smd", nm, impact_latencies(onsets[i], {&detections_[i]}));
      if (onsets[i].size() > best_impacts) {
        best_impacts = onsets[i].size();
        best_seg = s;
      }
    }
    // Per impact, the instant the robot notices it: the first detection by any of the run's
    // detectors (SMD, rearmed JFD) on any segment after the onset and before the next one.
    if (!onsets[i].empty()) {
      std::vector<const std::vector<double>*> all;
      for (int j = 0; j < nseg_; ++j) {
        const auto jj = static_cast<size_t>(j);
        if (smd_on_) all.push_back(&detections_[jj]);
        if (jfd_on_) all.push_back(&jfd_detections_[jj]);
      }
      add_impact_metrics(M, "collision", nm, impact_latencies(onsets[i], all));
      if (!smd_on_ && onsets[i].size() > best_impacts) {
        best_impacts = onsets[i].size();
        best_seg = s;
      }
    }
  }
  if (smd_on_) {
    M["smd.false_alarms"] = false_alarms;
    M["smd.detections_before_contact"] = before_contact;
  }
  if (best_seg >= 0 && best_impacts >= 2) {
    const std::string& nm = robot_.stage(robot_.segment_stages()[static_cast<size_t>(best_seg)]).name;
    for (const char* d : {"smd", "collision"}) {
      const auto it = M.find(std::string(d) + ".detect_latency_s.spread." + nm);
      if (it != M.end()) M[std::string(d) + ".detect_latency_s.spread"] = it->second;
    }
  }
  int contact_segments = 0;
  for (const sensing::SegmentCollision& c : det_.segments()) {
    contact_segments += c.collision && c.role == sensing::SegmentRole::kContact ? 1 : 0;
  }
  M["collision.contact_segments"] = contact_segments;
  if (jfd_on_) M["jfd.false_alarms"] = jfd_false_alarms;
  M["collision.whole_arm"] = det_.whole_arm() ? 1.0 : 0.0;
  M["collision.events_dropped"] = det_.dropped_events();
}

void CollisionMonitor::report(const Recorder& rec, const std::map<std::string, double>& M,
                              ReportData& data) const {
  const std::vector<double> time = rec.column_values(rec.column("t"));
  auto series = [&](int col, double scale, const std::string& name, const std::string& unit) {
    return rec.series(col, scale, name, unit);
  };
  auto metric = [&](const std::string& k) {
    const auto it = M.find(k);
    return it == M.end() ? kNaN : it->second;
  };
  for (int s = 0; s < nseg_; ++s) {
    const std::string& nm = robot_.stage(robot_.segment_stages()[static_cast<size_t>(s)]).name;
    if (smd_on_) {
      ReportPlot p;
      p.id = "smd-" + nm;
      p.title = "Screw motion deviation of " + nm + " (IV.14, baseline removed) and threshold";
      p.y_label = "deviation";
      p.time = time;
      p.series.push_back(series(c_smd_ + 3 * s, 1e3, "mu_b " + nm, "mm"));
      p.series.push_back(series(c_smd_ + 3 * s + 1, 1e3, "epsilon " + nm, "mm"));
      data.plots.push_back(std::move(p));
    }
    if (jfd_on_) {
      ReportPlot p;
      p.id = "jfd-" + nm;
      p.title = "Joint force deviation of " + nm + " (IV.2) and threshold";
      p.y_label = "generalised force";
      p.time = time;
      p.series.push_back(series(c_jfd_ + 3 * s, 1.0, "chi " + nm, "N m"));
      p.series.push_back(series(c_jfd_ + 3 * s + 1, 1.0, "xi " + nm, "N m"));
      data.plots.push_back(std::move(p));
    }
    const sensing::SegmentCollision& c = det_.segments()[static_cast<size_t>(s)];
    std::string fact;
    const double t_true = metric("contact.true_time_s." + nm);
    if (c.collision) {
      fact = "detected at " + fmt("%.3f s", c.time) + " (" + sensing::segment_role_name(c.role) + ")";
    } else {
      fact = "no collision detected";
    }
    if (std::isfinite(t_true)) fact += "; plant contact from " + fmt("%.3f s", t_true);
    if (c.located && c.estimate.valid && c.estimate.disk == 0) {
      fact += "; contact location not resolved (d0, the no-contact guess, fits best)";
    } else if (c.located && c.estimate.valid) {
      fact += "; contact estimated at disk d" + std::to_string(c.estimate.disk) + ", sigma " +
              fmt("%.1f", c.estimate.sigma * 1e3) + " +- " + fmt("%.1f mm", c.estimate.sigma_std * 1e3);
    }
    const double s_true = metric("contact.sigma_true_m." + nm);
    if (std::isfinite(s_true)) fact += " (true " + fmt("%.1f mm", s_true * 1e3) + ")";
    data.facts.push_back({"collision " + nm, fact});
  }
  if (smd_on_) data.facts.push_back({"SMD false alarms", fmt("%.0f", metric("smd.false_alarms"))});
}

}  // namespace tendril::app
