#pragma once
// Reactions to detected collisions (Bajo 2013, Ch. IV multi-contact experiments): a pure
// function of the detections. Either the constrained segments stop while the others continue
// their planned motion (how the reference obtains proximal-first multiple contacts), or
// everything holds.

#include <array>
#include <span>

#include "tendril/math/types.hpp"
#include "tendril/model/robot.hpp"

namespace tendril::sensing {

inline constexpr int kMaxReactionSegments = 16;

enum class ReactionMode { kNone, kStopConstrained, kHoldAll };

/// Name used in files and logs: "none", "stop-constrained", "hold-all".
const char* reaction_mode_name(ReactionMode mode);

struct ReactionOptions {
  ReactionMode mode = ReactionMode::kStopConstrained;
  bool stop_affected = false;  ///< also stop segments whose deviation a distal contact explains
};

/// What a segment's detections say, as the reaction reads it.
enum class SegmentRole {
  kFree,      ///< no collision detected
  kContact,   ///< a contact of its own (detected before any distal segment)
  kAffected,  ///< detected after a distal segment: deflected by the distal contact
};

const char* segment_role_name(SegmentRole role);

struct Reaction {
  bool hold_all = false;
  int num_segments = 0;
  std::array<bool, kMaxReactionSegments> stop{};  ///< per segment, chain order
  bool any() const;
  bool operator==(const Reaction& o) const;
};

/// The reaction to the roles of the segments (chain order). Pure.
Reaction plan_reaction(const ReactionOptions& options, std::span<const SegmentRole> roles);

/// Applies a reaction to a command: the Psi coordinates of a stopped segment are set to
/// psi_hold and their rates to 0; hold_all does so for every coordinate. psi_hold, psi and
/// psi_dot are n-vectors. No allocation.
void apply_reaction(const model::Robot& robot, const Reaction& reaction,
                    const Eigen::Ref<const VecX>& psi_hold, Eigen::Ref<VecX> psi,
                    Eigen::Ref<VecX> psi_dot);

}  // namespace tendril::sensing
