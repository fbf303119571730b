#include "tendril/sensing/collision.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "tendril/model/error.hpp"

namespace tendril::sensing {

namespace {

/// Samples in `seconds` at rate_hz, halves rounded up: 0.5 s at 125 Hz is 63 samples also when
/// the rate is estimated from a log's time stamps a few ulps below 125 Hz.
long samples_in(double seconds, double rate_hz) {
  return static_cast<long>(std::floor(seconds * rate_hz + 0.5 + 1e-9));
}

/// The first SMD history sample at or after t [s], searched back from the newest but no further
/// than `floor`.
long first_sample_from(const SegmentSmd& smd, double t, long floor) {
  long i = smd.state().samples - 1;
  while (i > floor && smd.history(i - 1).t >= t) --i;
  return i;
}

}  // namespace

const char* combination_name(DetectorCombination c) {
  switch (c) {
    case DetectorCombination::kSmd: return "smd";
    case DetectorCombination::kJfd: return "jfd";
    case DetectorCombination::kEither: return "either";
    case DetectorCombination::kBoth: return "both";
  }
  return "?";
}

const char* event_kind_name(CollisionEventKind kind) {
  switch (kind) {
    case CollisionEventKind::kSmdDetected: return "smd-detected";
    case CollisionEventKind::kJfdDetected: return "jfd-detected";
    case CollisionEventKind::kCollision: return "collision";
    case CollisionEventKind::kContact: return "contact";
    case CollisionEventKind::kAffected: return "affected";
    case CollisionEventKind::kWholeArm: return "whole-arm";
    case CollisionEventKind::kContactLocated: return "contact-located";
    case CollisionEventKind::kIdentified: return "identified";
    case CollisionEventKind::kStop: return "stop";
    case CollisionEventKind::kHoldAll: return "hold-all";
    case CollisionEventKind::kDisplacementDetected: return "displacement-detected";
  }
  return "?";
}

bool CollisionOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& m) {
    if (why != nullptr) *why = m;
    return false;
  };
  if (!smd.is_valid(why)) return false;
  if (!jfd.is_valid(why)) return false;
  if (!contact.is_valid(why)) return false;
  if (!force_location.is_valid(why)) return false;
  if (!displacement_segments.empty() && !displacement.is_valid(why)) return false;
  if (!(both_window_s >= 0.0) || !std::isfinite(both_window_s)) {
    return fail("both_window_s: must be >= 0");
  }
  if (!(order_tie_s >= 0.0) || !std::isfinite(order_tie_s)) {
    return fail("order_tie_s: must be >= 0");
  }
  if (!(distal_explains_s >= 0.0) || !std::isfinite(distal_explains_s)) {
    return fail("distal_explains_s: must be >= 0 (0: detection order only)");
  }
  if (!(onset_explains_s >= 0.0) || !std::isfinite(onset_explains_s)) {
    return fail("onset_explains_s: must be >= 0 (0: detection times only)");
  }
  if (!(proximal_onset_keeps_s >= 0.0) || !std::isfinite(proximal_onset_keeps_s)) {
    return fail("proximal_onset_keeps_s: must be >= 0 (0: off)");
  }
  if (!(jfd_onset_fraction >= 0.0 && jfd_onset_fraction < 1.0)) {
    return fail("jfd_onset_fraction: must be in [0, 1) (0: the JFD window's start)");
  }
  if (jfd_onset_extrapolate && !(jfd_onset_fraction > 0.0)) {
    return fail("jfd_onset_extrapolate: needs jfd_onset_fraction > 0 (the ramp's second point)");
  }
  if (max_events < 1) return fail("max_events: must be at least 1");
  return true;
}

CollisionDetector::CollisionDetector(const model::Robot& robot, const Options& options)
    : robot_(&robot), options_(options), jfd_(robot, options.jfd), force_locator_(robot, options.force_location) {
  std::string why;
  if (!options_.is_valid(&why)) throw InputError("collision: " + why);
  const auto& segs = robot.segment_stages();
  if (segs.empty()) throw InputError("collision: robot '" + robot.name() + "' has no segment");
  if (segs.size() > static_cast<size_t>(kMaxReactionSegments)) {
    throw InputError("collision: at most " + std::to_string(kMaxReactionSegments) +
                     " segments are supported");
  }
  if (!options_.contact_models.empty() && options_.contact_models.size() != segs.size()) {
    throw InputError("collision: contact_models has " + std::to_string(options_.contact_models.size()) +
                     " entries, robot '" + robot.name() + "' has " + std::to_string(segs.size()) + " segments");
  }
  for (int s : segs) {
    const model::Stage& st = robot.stage(s);
    smd_.emplace_back(st.segment.length, options_.smd);
    base_.emplace_back(options_.smd.filter);
    length_.push_back(st.segment.length);
    const int n = options_.contact.intervals > 0 ? options_.contact.intervals
                                                 : std::max(1, st.segment.disks - 1);
    intervals_.push_back(std::min(n, kMaxContactDisks - 1));
    psi_offset_.push_back(st.psi_offset);
  }
  displacement_of_.assign(segs.size(), -1);
  for (int k : options_.displacement_segments) {
    if (k < 0 || k >= static_cast<int>(segs.size())) {
      throw InputError("collision: displacement_segments: segment index " + std::to_string(k) + " is not a segment of robot '" +
                       robot.name() + "' (it has " + std::to_string(segs.size()) + ", from 0)");
    }
    if (displacement_of_[static_cast<size_t>(k)] >= 0) {
      throw InputError("collision: displacement_segments: segment index " + std::to_string(k) + " is given twice");
    }
    DisplacementOptions d = options_.displacement;
    d.rate_hz = options_.smd.filter.rate_hz;  // the tracker's rate and white noise, as the SMD's
    d.jitter_position = options_.smd.tracker.jitter_position;
    d.jitter_angle = options_.smd.tracker.jitter_angle;
    displacement_of_[static_cast<size_t>(k)] = static_cast<int>(displacement_.size());
    displacement_.emplace_back(length_[static_cast<size_t>(k)], d);
  }
  segments_.resize(segs.size());
  roles_.resize(segs.size(), SegmentRole::kFree);
  jfd_quiet_.resize(segs.size(), 0.0);
  events_.reserve(static_cast<size_t>(options_.max_events));
  window_.reserve(kSmdHistory);
  reaction_.num_segments = static_cast<int>(segs.size());
}

void CollisionDetector::reset() {
  for (SegmentSmd& s : smd_) s.reset();
  for (DisplacementDrift& d : displacement_) d.reset();
  for (BasePoseHistory& b : base_) b.reset();
  jfd_.reset();
  force_locator_.reset();
  for (SegmentCollision& s : segments_) s = SegmentCollision{};
  std::fill(roles_.begin(), roles_.end(), SegmentRole::kFree);
  std::fill(jfd_quiet_.begin(), jfd_quiet_.end(), 0.0);
  events_.clear();
  dropped_events_ = 0;
  whole_arm_ = false;
  reaction_ = Reaction{};
  reaction_.num_segments = num_segments();
}

void CollisionDetector::push_event(double t, int segment, CollisionEventKind kind, double value) {
  if (events_.size() >= static_cast<size_t>(options_.max_events)) {
    ++dropped_events_;
    return;
  }
  events_.push_back({t, segment, kind, value});  // within the reserved capacity
}

void CollisionDetector::update_tracker(double t, const Eigen::Ref<const VecX>& psi,
                                       const Eigen::Ref<const VecX>& psi_dot,
                                       std::span<const Pose> X_MB, std::span<const Pose> X_MG) {
  const auto n = static_cast<size_t>(num_segments());
  if (X_MB.size() != n || X_MG.size() != n || psi.size() != robot_->num_psi() ||
      psi_dot.size() != robot_->num_psi()) {
    throw InputError("collision: update_tracker needs psi and psi_dot of size " +
                     std::to_string(robot_->num_psi()) + " and one base and end pose per segment (" +
                     std::to_string(n) + ")");
  }
  for (size_t k = 0; k < n; ++k) {
    const Pose X_BG = X_MB[k].inverse() * X_MG[k];  // IV.12-IV.13
    const auto o = static_cast<Eigen::Index>(psi_offset_[k]);
    const SmdSample& s = smd_[k].update(t, X_BG, psi[o], psi[o + 1], psi_dot[o], psi_dot[o + 1]);
    base_[k].update(X_MB[k], s.valid ? smd_[k].state().samples - 1 : -1);
    const int ki = static_cast<int>(k);
    if (const int di = displacement_of_[k]; di >= 0) {
      const DisplacementSample& ds = displacement_[static_cast<size_t>(di)].update(t, X_BG, psi[o], psi[o + 1]);
      SegmentCollision& c = segments_[k];
      if (ds.detected_now) {
        c.displacement_detected = true;
        c.displacement_time = t;
        push_event(t, ki, CollisionEventKind::kDisplacementDetected, ds.d);
      }
      if (ds.detected_now && !c.smd_detected) {
        // The tracker's detection, with the SMD's own evidence of where the deviation began.
        const SmdState& st = smd_[k].state();
        c.smd_detected = true;
        c.smd_time = t;
        c.smd_window_index = st.window_open ? st.window_start_index : std::max(0L, st.samples - 1);
        c.smd_onset_index = smd_onset(ki);
        c.onset_time = st.samples > 0 ? smd_[k].history(c.smd_onset_index).t : t;
        combine(ki, t);
      }
    }
    if (s.detected_now) {
      SegmentCollision& c = segments_[k];
      c.smd_detected = true;
      c.smd_time = t;
      c.smd_window_index = smd_[k].state().window_start_index;
      c.smd_onset_index = smd_onset(ki);
      c.onset_time = smd_[k].history(c.smd_onset_index).t;
      push_event(t, ki, CollisionEventKind::kSmdDetected, s.mu_b);
      combine(ki, t);
    }
    if (segments_[k].role == SegmentRole::kContact && !segments_[k].located) try_locate(ki, t, false);
  }
}

void CollisionDetector::update_forces(double t, const Eigen::Ref<const MatX>& J_joint,
                                      const Eigen::Ref<const VecX>& tau_lc,
                                      const Eigen::Ref<const VecX>& tau_model) {
  const bool fired = jfd_.update(t, J_joint, tau_lc, tau_model);
  track_jfd_onset(t);
  if (fired) after_forces(t);
}

void CollisionDetector::update_forces(double t, const Eigen::Ref<const VecX>& psi,
                                      const Eigen::Ref<const VecX>& psi_dot,
                                      const Eigen::Ref<const MatX>& J_joint,
                                      const Eigen::Ref<const VecX>& tau_lc,
                                      const Eigen::Ref<const VecX>& tau_model) {
  const bool fired = jfd_.update(t, psi, psi_dot, J_joint, tau_lc, tau_model);
  if (options_.force_location.enabled) force_locator_.update(t, psi, jfd_.residual());
  track_jfd_onset(t);
  if (fired) after_forces(t);
}

void CollisionDetector::track_jfd_onset(double t) {
  if (!(options_.jfd_onset_fraction > 0.0)) return;
  for (size_t k = 0; k < jfd_quiet_.size(); ++k) {
    const JfdSegment& j = jfd_.state().segments[k];
    if (!j.detected && j.chi <= options_.jfd_onset_fraction * j.xi) jfd_quiet_[k] = t;
  }
}

void CollisionDetector::after_forces(double t) {
  for (int k = 0; k < num_segments(); ++k) {
    const JfdSegment& j = jfd_.state().segments[static_cast<size_t>(k)];
    SegmentCollision& c = segments_[static_cast<size_t>(k)];
    if (j.detected && !c.jfd_detected) {
      c.jfd_detected = true;
      c.jfd_time = t;
      const double f = options_.jfd_onset_fraction;
      c.jfd_onset_time = f > 0.0 ? std::min(jfd_quiet_[static_cast<size_t>(k)], j.window_start) : j.window_start;
      // The ramp through (t_f, f xi) and (t_1, xi) back to chi = 0.
      if (options_.jfd_onset_extrapolate) {
        c.jfd_onset_time -= f / (1.0 - f) * (j.window_start - c.jfd_onset_time);
      }
      push_event(t, k, CollisionEventKind::kJfdDetected, j.chi);
      combine(k, t);
    }
  }
}

void CollisionDetector::combine(int k, double t) {
  SegmentCollision& c = segments_[static_cast<size_t>(k)];
  if (c.collision) return;
  bool fire = false;
  switch (options_.combination) {
    case DetectorCombination::kSmd: fire = c.smd_detected; break;
    case DetectorCombination::kJfd: fire = c.jfd_detected; break;
    case DetectorCombination::kEither: fire = c.smd_detected || c.jfd_detected; break;
    case DetectorCombination::kBoth:
      fire = c.smd_detected && c.jfd_detected &&
             std::abs(c.smd_time - c.jfd_time) <= options_.both_window_s;
      break;
  }
  if (!fire) return;
  c.collision = true;
  c.time = t;
  push_event(t, k, CollisionEventKind::kCollision, 0.0);
  // Detection order: a more distal segment detected clearly earlier explains this one; with
  // distal_explains_s > 0 (a distal contact deflects the proximal segments) also one detected
  // at the same time (within order_tie_s), as one detected shortly after does. With the onsets
  // of both deviations known (onset_explains_s > 0) they decide instead of the detection times.
  const bool by_onset = options_.onset_explains_s > 0.0;
  auto onsets_known = [&](const SegmentCollision& a, const SegmentCollision& b) {
    return by_onset && a.smd_detected && b.smd_detected;
  };
  // The onset of the deviation that fired a segment: its JFD's when the JFD fired first.
  auto fired_onset = [](const SegmentCollision& s) {
    const bool jfd_first = s.jfd_detected && (!s.smd_detected || s.jfd_time <= s.smd_time);
    return jfd_first ? s.jfd_onset_time : s.onset_time;
  };
  const double keeps = options_.proximal_onset_keeps_s;
  bool explained = false;
  for (int j = k + 1; j < num_segments(); ++j) {
    const SegmentCollision& d = segments_[static_cast<size_t>(j)];
    if (!d.collision) continue;
    if (onsets_known(c, d)) {
      if (c.onset_time >= d.onset_time - options_.onset_explains_s) explained = true;
    } else if (d.time < t - options_.order_tie_s || options_.distal_explains_s > 0.0) {
      explained = true;
    }
  }
  c.role = explained ? SegmentRole::kAffected : SegmentRole::kContact;
  roles_[static_cast<size_t>(k)] = c.role;
  push_event(t, k, explained ? CollisionEventKind::kAffected : CollisionEventKind::kContact, 0.0);
  if (!explained && (options_.distal_explains_s > 0.0 || by_onset)) {
    // A proximal segment detected shortly before (or whose deviation began with this one's)
    // was deflected by this contact.
    for (int j = 0; j < k; ++j) {
      SegmentCollision& p = segments_[static_cast<size_t>(j)];
      if (p.role != SegmentRole::kContact) continue;
      if (onsets_known(p, c)) {
        if (p.onset_time < c.onset_time - options_.onset_explains_s) continue;
      } else if (options_.distal_explains_s <= 0.0 || p.time < t - options_.distal_explains_s) {
        continue;
      } else if (keeps > 0.0 && fired_onset(p) < fired_onset(c) - keeps) {
        continue;  // the proximal deviation began well before this one: its own contact
      }
      p.role = SegmentRole::kAffected;
      roles_[static_cast<size_t>(j)] = p.role;
      push_event(t, j, CollisionEventKind::kAffected, 0.0);
    }
  }
  roles_changed(t);
  if (c.role != SegmentRole::kContact) return;
  // The load cells may place the contact on a distal segment at once, at the onset of the
  // deviation that fired this one; Algorithm 5's instant, when it runs, gives them a second look.
  bool fitted = false;
  if (only_contact(k) && identify_distal(k, t, fired_onset(c), false, fitted)) return;
  try_locate(k, t, false);
}

const DisplacementDrift* CollisionDetector::displacement(int k) const {
  const int di = displacement_of_.at(static_cast<size_t>(k));
  return di < 0 ? nullptr : &displacement_[static_cast<size_t>(di)];
}

DisplacementDrift* CollisionDetector::displacement(int k) {
  const int di = displacement_of_.at(static_cast<size_t>(k));
  return di < 0 ? nullptr : &displacement_[static_cast<size_t>(di)];
}

long CollisionDetector::smd_onset(int k) const {
  const SmdState& st = smd_[static_cast<size_t>(k)].state();
  const long oldest = std::max(0L, st.samples - kSmdHistory);
  const long newest = std::max(oldest, st.samples - 1);
  // Where the CUSUM last left 0, no later than IV.17's window when that is open.
  long i = st.cusum_start_index;
  if (st.window_open || st.detected) i = std::min(i, st.window_start_index);
  return std::clamp(i, oldest, newest);
}

bool CollisionDetector::smd_rising(int k) const {
  const SegmentSmd& smd = smd_[static_cast<size_t>(k)];
  return smd.state().samples > 0 && (segments_[static_cast<size_t>(k)].smd_detected || smd.state().cusum > 0.0);
}

void CollisionDetector::roles_changed(double t) {
  if (!whole_arm_ && std::all_of(roles_.begin(), roles_.end(),
                                 [](SegmentRole r) { return r == SegmentRole::kContact; })) {
    whole_arm_ = true;
    push_event(t, -1, CollisionEventKind::kWholeArm, 0.0);
  }
  update_reaction(t);
}

bool CollisionDetector::only_contact(int k) const {
  for (int j = 0; j < num_segments(); ++j) {
    if (j != k && roles_[static_cast<size_t>(j)] == SegmentRole::kContact) return false;
  }
  return true;
}

void CollisionDetector::update_reaction(double t) {
  const Reaction next = plan_reaction(options_.reaction, roles_);
  if (next == reaction_) return;
  if (next.hold_all && !reaction_.hold_all) push_event(t, -1, CollisionEventKind::kHoldAll, 0.0);
  if (!next.hold_all) {
    for (int k = 0; k < next.num_segments; ++k) {
      const auto i = static_cast<size_t>(k);
      if (next.stop[i] && !reaction_.stop[i]) push_event(t, k, CollisionEventKind::kStop, 0.0);
    }
  }
  reaction_ = next;
}

void CollisionDetector::try_locate(int k, double t, bool force) {
  if (!options_.locate_contacts) return;
  const auto ki = static_cast<size_t>(k);
  SegmentCollision& c = segments_[ki];
  const SegmentSmd& smd = smd_[ki];
  const SmdState& s = smd.state();
  if (s.samples == 0) return;
  // The detection window's first sample: the SMD's when it fired, else the JFD's onset
  // (SegmentCollision::jfd_onset_time: its Q-window's start, or with jfd_onset_fraction where
  // chi began to rise).
  // With locate_from_onset, the SMD's onset (where its CUSUM last left 0), also when another
  // detector fired first while the SMD's deviation was rising.
  const bool from_onset = options_.locate_from_onset && smd_rising(k);
  long start = from_onset ? (c.smd_detected ? c.smd_onset_index : smd_onset(k)) : c.smd_window_index;
  if (!c.smd_detected && !from_onset) {
    start = first_sample_from(smd, c.jfd_onset_time, std::max(0L, s.samples - kSmdHistory + 1));
  }
  const long oldest = std::max(0L, s.samples - kSmdHistory);
  start = std::max(start, oldest);
  // The filter spreads the contact's step over one window (a ramp centred on the contact),
  // and the window opened where the ramp crossed epsilon, at the fraction f = epsilon / step
  // of it: the contact sample is start + (1/2 - f)(N - 1), and the first sample free of
  // pre-contact data half a window after it.
  const long N = options_.smd.filter.window, half = (N - 1) / 2;
  const long needed = samples_in(options_.contact.window_s, options_.smd.filter.rate_hz);
  double f = 0.5;
  if (c.smd_detected || from_onset) {
    double step = 0.0;
    int count = 0;
    for (long i = start + half; i < s.samples && i < start + half + needed; ++i) {
      if (!smd.history(i).enabled) continue;
      step += smd.history(i).mu_b;
      ++count;
    }
    if (count > 0 && step > 0.0) f = std::clamp(smd.history(start).epsilon * count / step, 0.0, 1.0);
  }
  // From the onset the crossing is of cusum_drift * epsilon, at the fraction cusum_drift * f.
  if (from_onset) f *= options_.smd.cusum_drift;
  long contact = std::max(oldest, start + std::lround((0.5 - f) * static_cast<double>(N - 1)));
  if (options_.jfd_onset_extrapolate && from_onset && c.jfd_detected) {
    // The earlier of the SMD's onset and the JFD's extrapolated one.
    contact = std::min(contact, first_sample_from(smd, c.jfd_onset_time, oldest));
  }
  // Candidate instants of the joint search (contact.onset_search_s, onset_search_after_s): the
  // window starts half a filter window after the latest, so that it holds no pre-contact data
  // for any of them.
  const double rate_hz = options_.smd.filter.rate_hz;
  const long onset_step = std::max(1L, samples_in(options_.contact.onset_step_s, rate_hz));
  const long before = std::lround(options_.contact.onset_search_s / options_.contact.onset_step_s);
  const long after = std::lround(options_.contact.onset_search_after_s / options_.contact.onset_step_s);
  const long latest = contact + after * onset_step;
  const long first = std::max(oldest, latest + half + 1 + options_.contact.skip_samples);
  const long available = s.samples - first;
  const bool moving = smd.last().valid && smd.last().enabled;
  if (!force && available < needed && (moving || available < options_.contact.min_samples)) return;
  window_.clear();
  for (long i = first; i < s.samples && i < first + needed; ++i) {
    const SmdHistorySample& h = smd.history(i);
    if (!h.enabled) continue;
    ContactSample& w = window_.emplace_back();  // within the reserved capacity
    w.theta = h.theta;
    w.delta = h.delta;
    w.theta_dot = h.theta_dot;
    w.delta_dot = h.delta_dot;
    w.r_sensed = h.r_sensed;
    base_[ki].fill(i, w);
  }
  if (static_cast<int>(window_.size()) < options_.contact.min_samples && !force) {
    if (!moving) c.located = true;  // no usable motion left: give up (estimate stays invalid)
    return;
  }
  // Candidate contact instants: the assumed one first, then the earlier and the later ones
  // every onset_step_s (docs/sensing.md, The contact instant searched with the disk).
  std::array<ContactSample, kMaxContactOnsets> onsets;
  std::array<long, kMaxContactOnsets> onset_index{};
  size_t n_onsets = 0;
  for (long j = 0; j <= before + after && n_onsets < onsets.size(); ++j) {
    const long i = j <= before ? contact - j * onset_step : contact + (j - before) * onset_step;
    if (i < oldest || i >= s.samples) continue;
    ContactSample& at = onsets[n_onsets];
    at = ContactSample{};
    const SmdHistorySample& h = smd.history(i);
    at.theta = h.theta;
    at.delta = h.delta;
    if (!base_[ki].fill(i, at) && j > 0) continue;  // no measured base pose there
    onset_index[n_onsets++] = i;
  }
  ContactLocationOptions contact_options = options_.contact;  // plain data: no allocation
  if (!options_.contact_models.empty()) contact_options.frame = options_.contact_models[ki];
  estimate_contact_location_and_instant(length_[ki], intervals_[ki],
                                        std::span<const ContactSample>(onsets.data(), n_onsets), window_,
                                        contact_options, c.estimate);
  const SmdHistorySample& h0 = smd.history(onset_index[static_cast<size_t>(c.estimate.onset)]);
  c.contact_theta = h0.theta;
  c.contact_delta = h0.delta;
  c.contact_time = h0.t;
  c.smd_sigma = c.estimate.sigma;
  c.smd_disk = c.estimate.disk;
  // The load cells' model is one point force: with another segment in contact, its force
  // changes too and would be read as this one's (Algorithm 5's estimate stays).
  const bool alone = only_contact(k);
  bool fitted = false;  // identify_distal fitted this segment's change already
  if (alone && identify_distal(k, t, c.contact_time, true, fitted)) return;
  // An identified segment is located at the instant that placed the contact on it (with the
  // samples since; the fit that placed it when that reading fails).
  bool by_forces = false;
  if (options_.force_location.enabled && options_.force_location.locate && alone && force_locator_.observable(k)) {
    if (c.identified) {
      ForceContactEstimate now;
      if (force_locator_.estimate(k, c.identified_instant, now)) c.force_estimate = now;
      by_forces = c.force_estimate.valid;
    } else {
      by_forces = fitted ? c.force_estimate.valid : force_locator_.estimate(k, c.contact_time, c.force_estimate);
    }
  }
  if (by_forces) {
    // The load cells' sigma at the same contact instant; the disk nearest to it.
    ContactEstimate& e = c.estimate;
    const int N = intervals_[ki];
    const double step = length_[ki] / N;
    e.from_forces = true;
    e.valid = true;
    e.sigma = c.force_estimate.sigma;
    e.sigma_std = c.force_estimate.sigma_std;
    e.disk = std::clamp(static_cast<int>(std::lround(e.sigma / step)), options_.contact.exclude_free ? 1 : 0, N);
    e.sigma_disk = e.disk * step;
  }
  c.located = true;
  if (c.estimate.valid) push_event(t, k, CollisionEventKind::kContactLocated, c.estimate.sigma);
}

bool CollisionDetector::identify_distal(int k, double t, double instant, bool locate_now, bool& fitted) {
  const ForceLocationOptions& fo = options_.force_location;
  if (!fo.enabled || !fo.identify) return false;
  SegmentCollision& c = segments_[static_cast<size_t>(k)];
  if (c.identified) return false;  // placed here by its own proximal segment's fit: stays
  // The fits of the change since `instant`, from segment k on: a candidate j must leave at most
  // identify_ratio of the residual of every observable segment from k to j - 1 (valid fits or
  // not: their residual shares r^2 / |d rho|^2). Segment k itself, when it is not observable
  // (its coordinates fit any sigma), has no fit to compare with; the segments between do.
  const double ratio2 = fo.identify_ratio * fo.identify_ratio;
  double reference = std::numeric_limits<double>::infinity();  // smallest residual share so far
  int best = -1;
  double best_residual = 0.0, best_reference = 0.0;
  ForceContactEstimate other, winner;
  for (int j = k; j < num_segments(); ++j) {
    if (!force_locator_.observable(j)) continue;
    ForceContactEstimate& e = j == k ? c.force_estimate : other;  // segment k's is kept
    force_locator_.estimate(j, instant, e);
    fitted = fitted || j == k;
    if (!(e.change > 0.0)) return false;  // no change to read
    const double r = std::max(0.0, 1.0 - e.explained);
    // Within one disk interval of its base the point is the end disk of the segment before.
    const bool candidate = j > k && e.valid && !segments_[static_cast<size_t>(j)].collision &&
                           e.sigma >= length_[static_cast<size_t>(j)] / intervals_[static_cast<size_t>(j)];
    if (candidate && std::isfinite(reference) && r <= ratio2 * reference && (best < 0 || r < best_residual)) {
      best = j;
      best_residual = r;
      best_reference = reference;
      winner = e;
    }
    reference = std::min(reference, r);
  }
  if (best < 0) return false;
  // Segment k was deflected by the contact on segment best.
  c.role = SegmentRole::kAffected;
  roles_[static_cast<size_t>(k)] = c.role;
  c.located = true;
  c.estimate.valid = false;
  push_event(t, k, CollisionEventKind::kAffected, 0.0);
  SegmentCollision& d = segments_[static_cast<size_t>(best)];
  d.collision = true;
  d.time = t;
  d.identified = true;
  d.identified_from = k;
  d.role = SegmentRole::kContact;
  roles_[static_cast<size_t>(best)] = d.role;
  d.jfd_onset_time = instant;  // Algorithm 5's instant there when its SMD is quiet
  d.identified_instant = instant;
  d.force_estimate = winner;
  const double ratio = best_reference > 0.0 ? std::sqrt(best_residual / best_reference) : 0.0;
  push_event(t, best, CollisionEventKind::kIdentified, ratio);
  push_event(t, best, CollisionEventKind::kCollision, 0.0);
  push_event(t, best, CollisionEventKind::kContact, 0.0);
  roles_changed(t);
  try_locate(best, t, locate_now);
  return true;
}

void CollisionDetector::finish(double t) {
  for (int k = 0; k < num_segments(); ++k) {
    const SegmentCollision& c = segments_[static_cast<size_t>(k)];
    if (c.role == SegmentRole::kContact && !c.located) try_locate(k, t, true);
  }
}

}  // namespace tendril::sensing
