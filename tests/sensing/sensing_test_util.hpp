#pragma once
// Shared helpers for the sensing tests: the bajo3seg preset, the Ch. IV trajectory, and a
// driver that feeds a synthetic run through a CollisionDetector.

#include <vector>

#include "tendril/model/loader.hpp"
#include "tendril/sensing/collision.hpp"
#include "tendril/sensing/synthetic.hpp"

namespace tendril::sensing::test {

inline const model::Robot& bajo3seg() {
  static const model::Robot robot = model::builtin_robot("bajo3seg");
  return robot;
}

/// Feeds every sample of run to the detector, then finish().
inline void feed(CollisionDetector& det, const SyntheticRun& run) {
  for (size_t i = 0; i < run.t.size(); ++i) {
    det.update_tracker(run.t[i], run.psi[i], run.psi_dot[i], run.base[i], run.end[i]);
  }
  det.finish(run.t.back());
}

/// The Ch. IV run on bajo3seg with the given contacts and tracker (nullptr: exact).
inline SyntheticRun chapter4_run(std::span<const SyntheticContact> contacts,
                                 SyntheticTracker* tracker) {
  VecX a, b;
  chapter4_trajectory(a, b);
  return synthetic_run(bajo3seg(), a, b, 5.0, 125.0, contacts, tracker);
}

}  // namespace tendril::sensing::test
