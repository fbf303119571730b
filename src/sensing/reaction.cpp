#include "tendril/sensing/reaction.hpp"

#include <algorithm>
#include <cassert>

namespace tendril::sensing {

const char* reaction_mode_name(ReactionMode mode) {
  switch (mode) {
    case ReactionMode::kNone: return "none";
    case ReactionMode::kStopConstrained: return "stop-constrained";
    case ReactionMode::kHoldAll: return "hold-all";
  }
  return "?";
}

const char* segment_role_name(SegmentRole role) {
  switch (role) {
    case SegmentRole::kFree: return "free";
    case SegmentRole::kContact: return "contact";
    case SegmentRole::kAffected: return "affected";
  }
  return "?";
}

bool Reaction::any() const {
  return hold_all || std::any_of(stop.begin(), stop.begin() + num_segments, [](bool b) { return b; });
}

bool Reaction::operator==(const Reaction& o) const {
  return hold_all == o.hold_all && num_segments == o.num_segments && stop == o.stop;
}

Reaction plan_reaction(const ReactionOptions& options, std::span<const SegmentRole> roles) {
  Reaction r;
  r.num_segments = static_cast<int>(std::min<size_t>(roles.size(), kMaxReactionSegments));
  if (options.mode == ReactionMode::kNone) return r;
  bool any = false;
  for (int k = 0; k < r.num_segments; ++k) {
    const SegmentRole role = roles[static_cast<size_t>(k)];
    const bool stop = role == SegmentRole::kContact ||
                      (options.stop_affected && role == SegmentRole::kAffected);
    r.stop[static_cast<size_t>(k)] = stop;
    any = any || role != SegmentRole::kFree;
  }
  if (options.mode == ReactionMode::kHoldAll && any) {
    r.hold_all = true;
    std::fill(r.stop.begin(), r.stop.begin() + r.num_segments, true);
  }
  return r;
}

void apply_reaction(const model::Robot& robot, const Reaction& reaction,
                    const Eigen::Ref<const VecX>& psi_hold, Eigen::Ref<VecX> psi,
                    Eigen::Ref<VecX> psi_dot) {
  assert(psi_hold.size() == robot.num_psi() && psi.size() == robot.num_psi() &&
         psi_dot.size() == robot.num_psi());
  if (reaction.hold_all) {
    psi = psi_hold;
    psi_dot.setZero();
    return;
  }
  const auto& segs = robot.segment_stages();
  for (size_t k = 0; k < segs.size() && k < static_cast<size_t>(reaction.num_segments); ++k) {
    if (!reaction.stop[k]) continue;
    const model::Stage& st = robot.stage(segs[k]);
    psi.segment(st.psi_offset, st.psi_count) = psi_hold.segment(st.psi_offset, st.psi_count);
    psi_dot.segment(st.psi_offset, st.psi_count).setZero();
  }
}

}  // namespace tendril::sensing
