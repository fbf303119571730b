#pragma once
// Collision detection along a whole multi-segment robot (Bajo 2013, Ch. IV): the SMD detector
// of every segment at once (smd.hpp), the JFD detector (jfd.hpp) as a second opinion, the
// discrimination of contacts by detection order, contact location (contact_location.hpp) and
// the reaction (reaction.hpp), with an event list. The runner calls update_tracker() at the
// tracker rate and update_forces() at the load-cell rate; the offline analyser
// (collision_log.hpp) calls the same functions on a recorded log.
//
// Detection order (multi-contact experiments of Ch. IV): a contact on segment k deflects the
// proximal segments too, but later (their SMD rises through the compliance of the chain), so
//   - a segment detected while no more distal segment had been detected (at least
//     order_tie_s before it) has a contact of its own (SegmentRole::kContact);
//   - a segment detected after a more distal one is deflected by that contact (kAffected).
// A single distal contact is therefore "k contact, proximal affected"; proximal-first
// multiple contacts are "all contact"; every segment in contact is the whole-arm constraint.
// On a compliant chain the proximal segment's deviation can cross its threshold first (on the
// plant a rigid obstacle on segment 2 bends segment 1 about as much as segment 2, and segment
// 1's threshold is lower): a segment detected at most distal_explains_s after a more proximal
// one that is still kContact turns that proximal segment into kAffected (event "affected").
// Proximal-first multiple contacts further apart than that stay "all contact". With
// distal_explains_s > 0 a proximal segment detected within order_tie_s after a distal one is
// kAffected too (without it, a tie reads as two contacts).
// Evidence of the onsets (onset_explains_s > 0, e.g. 0.2 s; default 0: off): when both segments were
// detected by the SMD, the instants their deviations began to rise (the CUSUM's last zero
// crossing before the detection) decide instead of the detection times: the proximal segment
// is kAffected when its deviation began at most onset_explains_s before the distal one's (a
// distal contact deflects the proximal segments from its own instant on, whichever detection
// comes first), and keeps its own contact when it began earlier. A proximal contact detected
// late then still reads as a contact, and a proximal deflection detected more than
// distal_explains_s before the distal contact is still explained by it.
// Evidence of the fired detectors' onsets (proximal_onset_keeps_s, default 0.3 s): a proximal
// segment detected first is not explained by a distal detection within distal_explains_s when
// the deviation that fired it (the JFD's onset for a JFD detection, the SMD's for an SMD one)
// began more than proximal_onset_keeps_s before the distal one's. The slow rise of a proximal
// contact delays its detection, not its onset.

#include <span>
#include <string>
#include <vector>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"
#include "tendril/sensing/contact_location.hpp"
#include "tendril/sensing/displacement.hpp"
#include "tendril/sensing/force_location.hpp"
#include "tendril/sensing/jfd.hpp"
#include "tendril/sensing/reaction.hpp"
#include "tendril/sensing/smd.hpp"

namespace tendril::sensing {

enum class DetectorCombination {
  kSmd,     ///< screw motion deviation only
  kJfd,     ///< joint force deviation only
  kEither,  ///< whichever fires first
  kBoth,    ///< both, within both_window_s of each other
};

/// "smd", "jfd", "either", "both".
const char* combination_name(DetectorCombination c);

enum class CollisionEventKind {
  kSmdDetected,     ///< IV.17 met on a segment
  kJfdDetected,     ///< JFD met on a segment
  kCollision,       ///< the combined detector fired on a segment
  kContact,         ///< the segment is classified as touching (role kContact)
  kAffected,        ///< classified as deflected by a distal contact
  kWholeArm,        ///< every segment in contact (segment = -1)
  kContactLocated,  ///< Algorithm 5 finished; value = sigma [m]
  kIdentified,      ///< the load cells placed the contact on this segment; value = residual ratio
  kStop,            ///< the reaction stops the segment
  kHoldAll,         ///< the reaction holds the whole robot (segment = -1)
  kDisplacementDetected,  ///< the displacement test met on a segment; value = its d [m]
};

/// "smd-detected", "jfd-detected", "collision", "contact", "affected", "whole-arm",
/// "contact-located", "identified", "stop", "hold-all", "displacement-detected".
const char* event_kind_name(CollisionEventKind kind);

struct CollisionEvent {
  double t = 0.0;     ///< [s]
  int segment = -1;   ///< segment index (0-based, chain order), -1 for the whole robot
  CollisionEventKind kind = CollisionEventKind::kCollision;
  double value = 0.0; ///< sigma for kContactLocated, else the deviation that fired
};

struct CollisionOptions {
  SmdOptions smd;
  JfdOptions jfd;
  ContactLocationOptions contact;
  /// Contact location from the load cells (force_location.hpp): where it is observable, the
  /// load cells are fed with the command (update_forces with psi) and no other segment is in
  /// contact (the model is one point force), its sigma replaces Algorithm 5's
  /// (ContactEstimate::from_forces); enabled by default.
  ForceLocationOptions force_location;
  ReactionOptions reaction;
  DetectorCombination combination = DetectorCombination::kSmd;
  double both_window_s = 0.5;   ///< kBoth: the second detector within this of the first [s]
  double order_tie_s = 0.016;   ///< detections closer than this count as simultaneous [s]
  /// A detection this soon after a more proximal segment's explains that one (it becomes
  /// kAffected) [s]; 0: detection order only.
  double distal_explains_s = 0.6;
  /// Evidence of the deviation's onset (the SMD's CUSUM last leaving 0 before the detection):
  /// when both segments were detected by the SMD, a proximal segment whose deviation began at
  /// most this long before the distal segment's is explained by it (kAffected), one whose
  /// deviation began earlier has a contact of its own, whatever the detection times [s];
  /// 0: detection times only (order_tie_s, distal_explains_s).
  double onset_explains_s = 0.0;
  /// A proximal segment detected first keeps its own contact when a distal segment is detected
  /// within distal_explains_s, if the deviation that fired the proximal one began more than
  /// this before the distal one's. A segment's onset here is that of the detector that fired
  /// it first: jfd_onset_time for the JFD, onset_time for the SMD. This reads a slowly loaded
  /// proximal contact, detected late, as a contact of its own [s]; 0: off. It applies where
  /// onset_explains_s does not (that rule, when on and both SMDs fired, decides alone).
  double proximal_onset_keeps_s = 0.3;
  /// Algorithm 5's contact instant from the deviation's onset (the CUSUM's last zero crossing)
  /// rather than from the first sample of IV.17's window (also while another detector fired
  /// first). On by default: on collision-stats it locates more of segment 2's slowly loaded
  /// contacts within one disk (docs/collision-experiments.md); false: IV.17's window.
  bool locate_from_onset = true;
  /// Algorithm 5's contact instant when the JFD fired first (no SMD window yet): the last
  /// force sample at which the segment's chi was at most this fraction of xi (where the joint
  /// force deviation began to rise), rather than the first sample of the JFD's Q-window
  /// (0: the Q-window's start).
  double jfd_onset_fraction = 0.0;
  /// With jfd_onset_fraction f > 0: the JFD's onset is extrapolated along its ramp to where chi
  /// was 0, t_0 = t_f - f / (1 - f) (t_1 - t_f), from the instants t_f (chi last at f xi) and
  /// t_1 (the Q-window's first sample above xi); and Algorithm 5's instant is the earlier of the
  /// SMD's (locate_from_onset) and this one when both detectors fired by the time it runs. A
  /// slowly loaded contact crosses the SMD's threshold late, the load cells often see its ramp
  /// earlier (docs/collision-experiments.md). false: the instant of the last sample at f xi.
  bool jfd_onset_extrapolate = false;
  /// Algorithm 5's contact model per segment (chain order); empty: contact.frame on every
  /// segment. A contact on a segment whose proximal segments yield to it follows kElastic, one
  /// on the distal segment of bajo3seg is told apart better by kAuto (docs/collision-experiments.md).
  std::vector<ContactFrame> contact_models;
  /// The end-disk displacement test (displacement.hpp) on these segments (0-based, chain order;
  /// empty: none). Its rate is the SMD filter's. A segment whose test fires before its SMD is
  /// detected by the tracker then: smd_detected and smd_time say so, with the SMD's own onset
  /// (the CUSUM's last zero crossing) for the roles and Algorithm 5 (displacement_detected
  /// tells the two apart). On bajo3seg it runs on segment 1 (collision-free.yaml): on the distal
  /// segments, whose bases move, free motion reaches its threshold (docs/sensing.md).
  std::vector<int> displacement_segments;
  DisplacementOptions displacement;
  bool locate_contacts = true;  ///< run Algorithm 5 on segments classified kContact
  int max_events = 256;         ///< capacity of the event list (later events are counted, not kept)
  bool is_valid(std::string* why) const;
};

/// What the detector knows about one segment.
struct SegmentCollision {
  bool smd_detected = false, jfd_detected = false;
  double smd_time = 0.0, jfd_time = 0.0;  ///< [s]
  long smd_window_index = 0;              ///< SMD history sample that opened the window
  long smd_onset_index = 0;               ///< SMD history sample where its CUSUM last left 0
  double onset_time = 0.0;                ///< instant of smd_onset_index [s] (SMD detected)
  /// The displacement test fired (CollisionOptions::displacement_segments); when it fired before
  /// the SMD, smd_detected and smd_time are its detection (the tracker's).
  bool displacement_detected = false;
  double displacement_time = 0.0;         ///< [s]
  /// Where the JFD's deviation began (JFD detected): the last force sample with
  /// chi <= jfd_onset_fraction xi (extrapolated to chi = 0 with jfd_onset_extrapolate), or the
  /// Q-window's start when that fraction is 0 [s].
  double jfd_onset_time = 0.0;
  bool collision = false;                 ///< the combined detector fired
  double time = 0.0;                      ///< when [s]
  SegmentRole role = SegmentRole::kFree;
  bool located = false;                   ///< contact estimate available
  double contact_theta = 0.0, contact_delta = 0.0;  ///< configuration at contact [rad]
  double contact_time = 0.0;              ///< contact instant Algorithm 5 assumed [s]
  ContactEstimate estimate;               ///< the location (from the load cells when from_forces)
  double smd_sigma = 0.0;                 ///< Algorithm 5's refined sigma (the tracker's) [m]
  int smd_disk = 0;                       ///< Algorithm 5's disk
  ForceContactEstimate force_estimate;    ///< the load cells' estimate (valid when it was made)
  /// The load cells placed the contact here (ForceLocationOptions::identify): the detectors
  /// fired on the more proximal segment identified_from, whose role became kAffected.
  bool identified = false;
  int identified_from = -1;
  double identified_instant = 0.0;  ///< the contact instant of the fits that placed it here [s]
};

class CollisionDetector {
 public:
  using Options = CollisionOptions;

  /// Throws InputError when options are invalid or the robot has no segment or more than
  /// kMaxReactionSegments.
  CollisionDetector(const model::Robot& robot, const Options& options);
  /// A copy is a checkpoint: it holds every segment's SMD (filter ring, baseline, window,
  /// history), the JFD, the base-pose histories, the roles, the events and the reaction, and
  /// continues bit for bit as the original would. Copying allocates; the copy's updates do not
  /// (the event list and the location window keep their reserved capacity). Assigning a copy to
  /// a detector of the same robot restores it. The robot must outlive both.
  CollisionDetector(const CollisionDetector& other) = default;
  CollisionDetector& operator=(const CollisionDetector& other) = default;
  CollisionDetector(CollisionDetector&&) noexcept = default;
  CollisionDetector& operator=(CollisionDetector&&) noexcept = default;

  /// One tracker sample at t [s]: the commanded psi and psi_dot (n), and for every segment
  /// (chain order) the measured poses of its base disk X_MB and end disk X_MG in the tracker
  /// frame M. No allocation, except the one-off contact location (also allocation-free).
  void update_tracker(double t, const Eigen::Ref<const VecX>& psi,
                      const Eigen::Ref<const VecX>& psi_dot, std::span<const Pose> X_MB,
                      std::span<const Pose> X_MG);

  /// One load-cell sample with the command of its instant (see JfdDetector::update: the
  /// options' JFD model, the capstan by default). No allocation.
  void update_forces(double t, const Eigen::Ref<const VecX>& psi, const Eigen::Ref<const VecX>& psi_dot,
                     const Eigen::Ref<const MatX>& J_joint, const Eigen::Ref<const VecX>& tau_lc,
                     const Eigen::Ref<const VecX>& tau_model);
  /// The same without the command: the IV.3-IV.5 fraction bound whatever the options' model.
  void update_forces(double t, const Eigen::Ref<const MatX>& J_joint,
                     const Eigen::Ref<const VecX>& tau_lc, const Eigen::Ref<const VecX>& tau_model);

  /// Runs contact location now on every kContact segment not yet located (end of a log).
  void finish(double t);

  void reset();
  int num_segments() const { return static_cast<int>(smd_.size()); }
  const SegmentSmd& smd(int k) const { return smd_[static_cast<size_t>(k)]; }
  SegmentSmd& smd(int k) { return smd_[static_cast<size_t>(k)]; }
  /// Segment k's displacement test; nullptr where it does not run.
  const DisplacementDrift* displacement(int k) const;
  DisplacementDrift* displacement(int k);
  const JfdDetector& jfd() const { return jfd_; }
  /// For rearming a segment's JFD (repeated impacts); the segment's combined state stays.
  JfdDetector& jfd() { return jfd_; }
  const std::vector<SegmentCollision>& segments() const { return segments_; }
  const std::vector<CollisionEvent>& events() const { return events_; }
  int dropped_events() const { return dropped_events_; }
  bool whole_arm() const { return whole_arm_; }
  /// The current reaction (plan_reaction of the roles).
  const Reaction& reaction() const { return reaction_; }
  const Options& options() const { return options_; }

 private:
  void push_event(double t, int segment, CollisionEventKind kind, double value);
  void combine(int k, double t);
  void try_locate(int k, double t, bool force);
  /// ForceLocationOptions::identify: moves segment k's contact to a more distal segment, from
  /// the load cells' change since `instant`, and locates it now (locate_now) or when its window
  /// is ready; fitted is set when segment k's own fit was made (into its force_estimate).
  bool identify_distal(int k, double t, double instant, bool locate_now, bool& fitted);
  long smd_onset(int k) const;
  bool smd_rising(int k) const;
  void update_reaction(double t);
  /// After roles changed: the whole-arm event when every segment is in contact, the reaction.
  void roles_changed(double t);
  /// No segment but k is classified kContact (the load cells' one-force model holds).
  bool only_contact(int k) const;
  void after_forces(double t);
  void track_jfd_onset(double t);

  const model::Robot* robot_;
  Options options_;
  std::vector<SegmentSmd> smd_;
  std::vector<DisplacementDrift> displacement_;  // one per entry of displacement_segments
  std::vector<int> displacement_of_;             // per segment: index into displacement_, or -1
  std::vector<double> length_;
  std::vector<int> intervals_;
  std::vector<int> psi_offset_;
  JfdDetector jfd_;
  ForceLocator force_locator_;
  std::vector<SegmentCollision> segments_;
  // A vector whose copies keep the source's capacity, so that a copied detector's updates
  // stay within the storage its constructor reserved (std::vector copies only the elements).
  template <class T>
  class Reserved : public std::vector<T> {
   public:
    Reserved() = default;
    Reserved(const Reserved& o) : std::vector<T>() {
      this->reserve(o.capacity());
      this->assign(o.begin(), o.end());
    }
    Reserved& operator=(const Reserved& o) {
      if (this == &o) return *this;
      if (this->capacity() < o.capacity()) this->reserve(o.capacity());
      this->assign(o.begin(), o.end());
      return *this;
    }
    Reserved(Reserved&&) noexcept = default;
    Reserved& operator=(Reserved&&) noexcept = default;
  };

  Reserved<CollisionEvent> events_;     // capacity options.max_events
  Reserved<ContactSample> window_;      // capacity kSmdHistory
  std::vector<BasePoseHistory> base_;  // measured base poses for the contact model (kWorld)
  std::vector<SegmentRole> roles_;
  std::vector<double> jfd_quiet_;  // per segment: last force sample with chi <= jfd_onset_fraction xi [s]
  int dropped_events_ = 0;
  bool whole_arm_ = false;
  Reaction reaction_;
};

}  // namespace tendril::sensing
