// contact-estimation: the analogue of Tables IV.1-IV.3 on the plant. For each segment and
// contact disk, N trials with a rigid sphere in the path of that disk; per trial the mean SMD
// of every guessed disk d0 ... dN (Algorithm 5), the estimated disk and the continuous sigma.

#include <cmath>
#include <algorithm>
#include <functional>
#include <limits>
#include <random>
#include <string>

#include "experiments/collision_common.hpp"
#include "experiments/experiments.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app::experiments {

namespace {

// "d<j>" (appended, not operator+: GCC 12 reports a false -Wrestrict for "d" + to_string).
std::string disk_name(int j) {
  std::string s = "d";
  s += std::to_string(j);
  return s;
}

}  // namespace

ExperimentResult run_contact_estimation(const ExperimentOptions& options) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  // The detector of collision-stats: the collision-trial scenario with the overrides
  // (plant.tracker.*, sensing.collision.*), e.g. sensing.collision.contact_model=base.
  const sim::TrackerOptions tracker = tracker_from_overrides(options, true);
  const sensing::CollisionOptions detector = detector_from_overrides(options);
  const int nseg = static_cast<int>(robot.segment_stages().size());
  const int n = options.trials;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  ExperimentResult res;
  res.robot = robot.name();
  const int first_disk = 2, last_disk = 6;
  // Estimated sigma / L by true disk, per segment (medians over the located trials).
  ReportPlot sigma_plot;
  sigma_plot.id = "sigma-by-disk";
  sigma_plot.title = "Estimated contact location by the disk touched (medians of the located trials)";
  sigma_plot.y_label = "sigma / segment length";
  sigma_plot.x_label = "disk touched";
  for (int d = first_disk; d <= last_disk; ++d) sigma_plot.time.push_back(d);
  std::vector<int> intervals_of;
  int done = 0, total = 0;
  for (int k = 0; k < nseg; ++k) {
    const int disks = robot.stage(robot.segment_stages()[static_cast<size_t>(k)]).segment.disks;
    total += std::max(0, std::min(last_disk, disks - 1) - first_disk + 1) * n;
  }
  for (int k = 0; k < nseg; ++k) {
    const model::Stage& st = robot.stage(robot.segment_stages()[static_cast<size_t>(k)]);
    const double L = st.segment.length;
    const int intervals = st.segment.disks - 1;
    int total = 0, exact = 0, within1 = 0, world = 0, elastic = 0;
    std::vector<double> err;
    intervals_of.push_back(intervals);
    // Tables IV.1-IV.3 as a plot: per disk touched, the mean SMD of every guessed disk.
    ReportPlot smd_plot;
    smd_plot.id = "smd-by-guessed-disk-" + st.name;
    smd_plot.title = st.name + ": mean SMD per guessed disk, by the disk touched (Table IV." + std::to_string(k + 1) + ")";
    smd_plot.y_label = "mean SMD";
    smd_plot.x_label = "guessed disk (the estimate is the smallest)";
    for (int j = 0; j <= intervals; ++j) smd_plot.time.push_back(j);
    ReportSeries sigma_series{st.name, "", {}};
    for (int d = first_disk; d <= last_disk; ++d) {
      if (d > intervals) {
        sigma_series.values.push_back(kNaN);
        continue;
      }
      std::vector<double> smd_sum(static_cast<size_t>(intervals + 1), 0.0), sigma_frac;
      int located = 0;
      for (int i = 0; i < n; ++i) {
        options.report_progress(done++, total);
        const auto index = static_cast<std::uint64_t>((k * 100 + d) * 100003 + i);
        std::mt19937_64 rng(derive_seed(options.seed, index));
        CollisionTrialSpec spec;
        spec.tracker = tracker;
        spec.tracker.installation_seed = rng();
        spec.seed = rng();
        spec.detector = detector;
        const double sigma = L * d / intervals;
        place_single_contact(robot, rng, k, sigma, 1.8, 3.2, spec, TrialWindow::kWholeMotion);
        const CollisionTrialOutcome o = run_collision_trial(robot, spec);
        const CollisionTrialOutcome::Segment& s = o.segments[static_cast<size_t>(k)];
        ExperimentRow row;
        row.add("segment", st.name).add("disk", disk_name(d)).add("trial", static_cast<double>(i + 1));
        const sensing::ContactEstimate& e = s.detection.estimate;
        const bool ok = s.touched && o.first_touched == k && s.detection.collision &&
                        s.detection.time >= s.contact_time && s.detection.located && e.valid;
        row.add("sigma_true_mm", s.touched ? s.contact_sigma * 1e3 : kNaN);
        for (int j = 0; j <= intervals; ++j) {
          row.add(disk_name(j), ok ? e.mean_smd[static_cast<size_t>(j)] * 1e3 : kNaN);
        }
        ++total;
        if (ok) {
          const int disk_true = static_cast<int>(std::lround(s.contact_sigma / (L / intervals)));
          exact += e.disk == disk_true;
          within1 += std::abs(e.disk - disk_true) <= 1;
          err.push_back(std::abs(e.sigma - s.contact_sigma) / L);
          ++located;
          for (int j = 0; j <= intervals; ++j) smd_sum[static_cast<size_t>(j)] += e.mean_smd[static_cast<size_t>(j)];
          sigma_frac.push_back(e.sigma / L);
          world += e.frame == sensing::ContactFrame::kWorld;
          elastic += e.frame == sensing::ContactFrame::kElastic;
          row.add("estimate", disk_name(e.disk))
              .add("model", sensing::contact_frame_name(e.frame))
              .add("sigma_est_mm", e.sigma * 1e3)
              .add("sigma_std_mm", e.sigma_std * 1e3)
              .add("disk_error", static_cast<double>(e.disk - disk_true))
              .add("located_by", std::string(e.from_forces ? "load-cells" : "tracker"))
              .add("sigma_tracker_mm", s.detection.smd_sigma * 1e3);
        } else {
          row.add("estimate", s.detection.collision ? "not located" : "not detected");
        }
        res.rows.push_back(row);
      }
      ReportSeries curve{"contact at " + disk_name(d), "m", {}};
      for (double v : smd_sum) curve.values.push_back(located > 0 ? v / located : kNaN);
      smd_plot.series.push_back(std::move(curve));
      sigma_series.values.push_back(quantile(sigma_frac, 0.5));
    }
    res.plots.push_back(std::move(smd_plot));
    sigma_plot.series.push_back(std::move(sigma_series));
    res.metrics["trials." + st.name] = total;
    res.metrics["disk_exact." + st.name] = total > 0 ? static_cast<double>(exact) / total : kNaN;
    res.metrics["disk_within_1." + st.name] = total > 0 ? static_cast<double>(within1) / total : kNaN;
    res.metrics["sigma_error_frac.median." + st.name] = quantile(err, 0.5);
    res.metrics["sigma_error_frac.p90." + st.name] = quantile(err, 0.9);
    res.metrics["located_rate." + st.name] = total > 0 ? static_cast<double>(err.size()) / total : kNaN;
    // Located trials whose estimate came from the world-fixed contact model (kAuto's choice).
    res.metrics["world_model_rate." + st.name] =
        err.empty() ? kNaN : static_cast<double>(world) / static_cast<double>(err.size());
    // ... and from the elastic world-fixed model (kAuto's other candidate besides A2).
    res.metrics["elastic_model_rate." + st.name] =
        err.empty() ? kNaN : static_cast<double>(elastic) / static_cast<double>(err.size());
  }
  options.report_progress(total, total);
  if (std::adjacent_find(intervals_of.begin(), intervals_of.end(), std::not_equal_to<>()) == intervals_of.end() &&
      !intervals_of.empty()) {
    ReportSeries truth{"true disk", "", {}};
    for (double d : sigma_plot.time) truth.values.push_back(d / intervals_of.front());
    sigma_plot.series.push_back(std::move(truth));
  }
  res.plots.push_back(std::move(sigma_plot));
  for (int k = 0; k < std::min(nseg, 2); ++k) {
    const std::string nm = robot.stage(robot.segment_stages()[static_cast<size_t>(k)]).name;
    add_check(res, "disk_within_1." + nm, ">=", 0.9);
    add_check(res, "sigma_error_frac.median." + nm, "<=", 0.1);
  }
  res.notes.push_back("mean SMD per guessed disk d0 ... d7 in mm (columns d0 ... d7), as Tables IV.1-IV.3; the "
                      "true disk is the one nearest the plant's first contact; a trial that is not detected "
                      "or not located counts as a miss; model: the contact model of the estimate (base: A2, world: "
                      "fixed in the tracker frame, elastic: fixed in the tracker frame with the proximal part "
                      "bending under the contact force; docs/sensing.md); --set sensing.collision.contact_model="
                      "auto|base|world|normal|elastic selects the model");
  res.notes.push_back("located_by: on segments with a proximal segment the load cells' estimate (docs/sensing.md, "
                      "Contact location from the load cells) gives the disk and sigma, the table stays Algorithm 5's "
                      "(sigma_tracker_mm); --set sensing.collision.locate_with_load_cells=false gives Algorithm 5's alone");
  return res;
}

}  // namespace tendril::app::experiments
