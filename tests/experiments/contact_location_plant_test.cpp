// Algorithm 5 on the plant (sim::Plant, default tracker): the contact models against the
// plant's own contact mechanics, on fixed seeds. The statistics are the contact-estimation
// and collision-stats sweeps (docs/collision-experiments.md).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "experiments/collision_common.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {
namespace {

const model::Robot& bajo3seg() {
  static const model::Robot robot = model::builtin_robot("bajo3seg");
  return robot;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

TEST(ContactLocationOnThePlant, SegmentOneContactsAreFoundWithoutTheProximalBiasOfA2) {
  // Rods at disks 4 and 5 of segment 1, where A2 put every contact a disk proximal (the
  // segment's proximal part yields under the contact force; docs/sensing.md, the elastic
  // model). The same trials with the default model (kAuto: A2 or elastic) and with A2 alone:
  // the default is within one disk and its median sigma error at most 10 % of L and below A2's.
  const double L = bajo3seg().stage(bajo3seg().segment_stages()[0]).segment.length;
  std::vector<double> err_auto, err_a2;
  int trials = 0;
  for (int d : {4, 5}) {
    for (std::uint64_t seed : {41u, 42u}) {
      std::mt19937_64 rng(seed * 10 + static_cast<std::uint64_t>(d));
      experiments::CollisionTrialSpec spec;
      spec.tracker.installation_seed = rng();
      spec.seed = rng();
      experiments::place_single_contact(bajo3seg(), rng, 0, d * L / 7.0, 2.0, 3.0, spec);
      for (sensing::ContactFrame frame : {sensing::ContactFrame::kAuto, sensing::ContactFrame::kBase}) {
        spec.detector.contact.frame = frame;
        const experiments::CollisionTrialOutcome o = experiments::run_collision_trial(bajo3seg(), spec);
        ASSERT_EQ(o.first_touched, 0) << "disk " << d << " seed " << seed;
        const auto& s = o.segments[0];
        ASSERT_TRUE(s.detection.collision && s.detection.located && s.detection.estimate.valid)
            << "disk " << d << " seed " << seed;
        const sensing::ContactEstimate& e = s.detection.estimate;
        const double err = std::abs(e.sigma - s.contact_sigma) / L;
        if (frame == sensing::ContactFrame::kBase) {
          err_a2.push_back(err);
          continue;
        }
        ++trials;
        const int disk_true = static_cast<int>(std::lround(s.contact_sigma / (L / 7.0)));
        EXPECT_LE(std::abs(e.disk - disk_true), 1) << "disk " << d << " seed " << seed << ": estimate d"
                                                   << e.disk << ", sigma " << e.sigma << " true " << s.contact_sigma;
        err_auto.push_back(err);
        EXPECT_GT(e.sigma_std, 0.0);
      }
    }
  }
  ASSERT_EQ(trials, 4);
  EXPECT_LE(median(err_auto), 0.1);
  EXPECT_LT(median(err_auto), median(err_a2));
}

}  // namespace
}  // namespace tendril::app
