// collision-stats: Monte-Carlo statistics of the SMD collision detector on the plant
// (issue 7): free-motion trials (false alarms), single-contact trials per segment with random
// obstacle placement (detection rate, latency, contact location) and proximal-first dual
// contacts (discrimination by detection order).

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "experiments/collision_common.hpp"
#include "experiments/experiments.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app::experiments {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// Detections within this time of the contact: the post-contact span of the around-contact window.
constexpr double kSoonS = 1.2;
constexpr double kGram = 9.80665e-3;  ///< one gram-force [N]

/// Bins of the contacts' largest normal force [g] for the detection rate by force (how hard a
/// contact must press to be found: the detectors' sensitivity, next to the overall rates).
struct ForceBin {
  double lo, hi;
  const char* tag;
};
constexpr std::array<ForceBin, 6> kForceBins{{{0.0, 3.0, "lt3g"},
                                               {3.0, 10.0, "3to10g"},
                                               {10.0, 30.0, "10to30g"},
                                               {30.0, 100.0, "30to100g"},
                                               {100.0, 300.0, "100to300g"},
                                               {300.0, std::numeric_limits<double>::infinity(), "ge300g"}}};

size_t force_bin(double grams) {
  size_t b = 0;
  while (b + 1 < kForceBins.size() && grams >= kForceBins[b].hi) ++b;
  return b;
}

const char* role_name(sensing::SegmentRole r) {
  switch (r) {
    case sensing::SegmentRole::kFree: return "free";
    case sensing::SegmentRole::kContact: return "contact";
    case sensing::SegmentRole::kAffected: return "affected";
  }
  return "?";
}

std::string detections_text(const model::Robot& robot, const CollisionTrialOutcome& o) {
  std::string s;
  for (size_t k = 0; k < o.segments.size(); ++k) {
    const sensing::SegmentCollision& d = o.segments[k].detection;
    if (!d.collision) continue;
    if (!s.empty()) s += ' ';
    s += robot.stage(robot.segment_stages()[k]).name + ":" + role_name(d.role);
  }
  return s.empty() ? "none" : s;
}

// Which detectors fired on each segment, and where the load cells placed a contact:
// "seg1:smd seg2:smd:jfd seg3:load-cells", "seg1:disp" (the displacement test, before any SMD).
std::string detected_by_text(const model::Robot& robot, const CollisionTrialOutcome& o) {
  std::string s;
  for (size_t k = 0; k < o.segments.size(); ++k) {
    const sensing::SegmentCollision& d = o.segments[k].detection;
    if (!d.smd_detected && !d.jfd_detected && !d.identified) continue;
    if (!s.empty()) s += ' ';
    // The tracker's detection is the displacement test's until the SMD fires itself.
    const bool smd = d.smd_detected && !(d.displacement_detected && d.smd_time == d.displacement_time);
    s += robot.stage(robot.segment_stages()[k]).name + (smd ? ":smd" : "") + (d.displacement_detected ? ":disp" : "") +
         (d.jfd_detected ? ":jfd" : "") + (d.identified ? ":load-cells" : "");
  }
  return s.empty() ? "none" : s;
}

// Detected after the segment's first contact.
bool detected_after_contact(const CollisionTrialOutcome::Segment& s) {
  return s.touched && s.detection.collision && s.detection.time >= s.contact_time;
}

/// The share of `total` trials whose value is at most x, on the grid x = 0, step, ... (an
/// empirical distribution; it ends at values.size() / total, below 1 when some trials have none).
ReportSeries share_at_most(const std::string& name, std::vector<double> values, int total, double step, int points) {
  std::sort(values.begin(), values.end());
  ReportSeries s{name, "", {}};
  s.values.reserve(static_cast<size_t>(points));
  for (int i = 0; i < points; ++i) {
    const double x = step * i;
    const auto k = std::upper_bound(values.begin(), values.end(), x) - values.begin();
    s.values.push_back(total > 0 ? static_cast<double>(k) / total : kNaN);
  }
  return s;
}

std::vector<double> grid(double step, int points) {
  std::vector<double> x(static_cast<size_t>(points));
  for (int i = 0; i < points; ++i) x[static_cast<size_t>(i)] = step * i;
  return x;
}

}  // namespace

ExperimentResult run_collision_stats(const ExperimentOptions& options) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  const sim::TrackerOptions tracker = tracker_from_overrides(options, true);
  const sensing::CollisionOptions detector = detector_from_overrides(options);
  const int nseg = static_cast<int>(robot.segment_stages().size());
  const int n = options.trials;
  ExperimentResult res;
  res.robot = robot.name();
  auto seg_name = [&](int k) { return robot.stage(robot.segment_stages()[static_cast<size_t>(k)]).name; };
  // Contact trials run the whole Ch. IV motion, as the free-motion trials and the reference's
  // experiments do: the baseline has the motion before the contact to adapt, the detector and
  // Algorithm 5 the rest of it to finish (detection_rate_within_1_2s keeps the short window's
  // figure).
  const TrialWindow window = TrialWindow::kWholeMotion;
  int done = 0;
  const int total = (nseg + 1 + (nseg >= 2 ? 1 : 0)) * n;
  auto progress = [&](const char*, int) { options.report_progress(done++, total); };
  auto new_spec = [&](std::mt19937_64& rng) {
    CollisionTrialSpec spec;
    spec.tracker = tracker;
    spec.tracker.installation_seed = rng();
    spec.seed = rng();
    spec.detector = detector;
    return spec;
  };

  // Free motion: the whole perturbed Ch. IV trajectory, no obstacle.
  int false_positives = 0, plant_failure_trials = 0, invalid_plant = 0;
  // Every trial's row says whether (and from when) the plant's statics failed to converge.
  auto note_plant = [&plant_failure_trials](const CollisionTrialOutcome& o, ExperimentRow& row) {
    row.add("plant_failures", static_cast<double>(o.plant_failures));
    if (o.plant_failures == 0) return;
    ++plant_failure_trials;
    row.add("first_failure_s", o.first_failure_time);
  };
  double max_ratio = 0.0, max_cusum = 0.0, max_jfd_ratio = 0.0;
  std::vector<double> free_ratio, free_cusum, free_jfd, free_disp;  // each free trial's largest, over its alarm level
  double max_disp_ratio = kNaN;
  for (int i = 0; i < n; ++i) {
    progress("free-motion", i);
    std::mt19937_64 rng(derive_seed(options.seed, static_cast<std::uint64_t>(i)));
    CollisionTrialSpec spec = new_spec(rng);
    perturbed_chapter4(rng, 8.0 * 3.14159265358979323846 / 180.0, spec.psi_from, spec.psi_to);
    spec.t_begin = 0.0;
    spec.t_end = spec.duration + 0.5;
    const CollisionTrialOutcome o = run_collision_trial(robot, spec);
    bool fp = false;
    double ratio = 0.0, cusum = 0.0, jfd_ratio = 0.0, disp = kNaN;
    for (const auto& s : o.segments) {
      fp = fp || s.detection.collision;
      if (!std::isnan(s.max_displacement_ratio)) disp = std::isnan(disp) ? s.max_displacement_ratio : std::max(disp, s.max_displacement_ratio);
      ratio = std::max(ratio, s.max_ratio);
      cusum = std::max(cusum, s.max_cusum);
      jfd_ratio = std::max(jfd_ratio, s.max_jfd_ratio);
    }
    false_positives += fp;  // counted whatever the plant did: a failure is no excuse for an alarm
    max_ratio = std::max(max_ratio, ratio);
    max_cusum = std::max(max_cusum, cusum);
    max_jfd_ratio = std::max(max_jfd_ratio, jfd_ratio);
    free_ratio.push_back(ratio);
    if (detector.smd.cusum_limit > 0.0) free_cusum.push_back(cusum / detector.smd.cusum_limit);
    free_jfd.push_back(jfd_ratio);
    if (!std::isnan(disp)) {
      free_disp.push_back(disp);
      max_disp_ratio = std::isnan(max_disp_ratio) ? disp : std::max(max_disp_ratio, disp);
    }
    ExperimentRow row;
    row.add("kind", "free")
        .add("trial", static_cast<double>(i))
        .add("detections", detections_text(robot, o))
        .add("max_mu_over_epsilon", ratio)
        .add("max_cusum", cusum)
        .add("max_jfd_over_xi", jfd_ratio);
    if (!std::isnan(disp)) row.add("max_displacement_over_threshold", disp);
    note_plant(o, row);
    res.rows.push_back(row);
  }
  res.metrics["false_positive_rate"] = n > 0 ? static_cast<double>(false_positives) / n : kNaN;
  res.metrics["free.max_mu_over_epsilon"] = max_ratio;
  res.metrics["free.max_cusum"] = max_cusum;
  res.metrics["free.max_jfd_over_xi"] =
      detector.combination != sensing::DetectorCombination::kSmd ? max_jfd_ratio : kNaN;
  // The displacement test's largest d / threshold (NaN when it runs on no segment).
  res.metrics["free.max_displacement_over_threshold"] = max_disp_ratio;
  if (n > 0) {
    // How close free motion comes to an alarm: 1 is each statistic's threshold.
    ReportPlot margin;
    margin.id = "free-motion-margin";
    margin.title = "Free motion: each trial's largest detector statistic over its alarm level";
    margin.y_label = "largest value / alarm level";
    margin.x_label = "free-motion trials, sorted by each statistic";
    margin.time = grid(1.0, n);
    auto sorted = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v;
    };
    margin.series.push_back({"SMD mu_b / epsilon", "", sorted(free_ratio)});
    if (!free_cusum.empty()) margin.series.push_back({"SMD CUSUM S / h", "", sorted(free_cusum)});
    if (detector.combination != sensing::DetectorCombination::kSmd) {
      margin.series.push_back({"JFD chi / xi", "", sorted(free_jfd)});
    }
    if (free_disp.size() == static_cast<size_t>(n)) {
      margin.series.push_back({"displacement d / threshold", "", sorted(free_disp)});
    }
    margin.series.push_back({"threshold", "", std::vector<double>(static_cast<size_t>(n), 1.0)});
    res.plots.push_back(std::move(margin));
  }

  // Single contacts on each segment.
  std::vector<double> latencies, latencies_any;
  ReportPlot by_force;
  by_force.id = "detection-by-force";
  by_force.title = "Detection rate of single contacts by their largest contact force";
  by_force.y_label = "detection rate";
  by_force.x_label = "log10 force [g], bins 0-3, 3-10, 10-30, 30-100, 100-300, >300 g";
  for (const ForceBin& b : kForceBins) {
    const double hi = std::isfinite(b.hi) ? b.hi : 1000.0;
    by_force.time.push_back(std::log10(b.lo > 0.0 ? std::sqrt(b.lo * hi) : 1.0));
  }
  // The same bins for Algorithm 5: the share of the bin's valid contacts located within one disk.
  ReportPlot location_by_force;
  location_by_force.id = "location-by-force";
  location_by_force.title = "Contacts located within one disk, by their largest contact force";
  location_by_force.y_label = "estimated disk within 1 of the true disk";
  location_by_force.x_label = by_force.x_label;
  location_by_force.time = by_force.time;
  constexpr double kLatencyStep = 0.01;  // [s]
  constexpr int kLatencyPoints = 151;    // 0 - 1.5 s
  constexpr double kSigmaStep = 0.005;
  constexpr int kSigmaPoints = 101;  // 0 - 0.5 L
  auto share_plot = [](const char* id, const char* title, const char* x_label, std::vector<double> x) {
    ReportPlot p;
    p.id = id;
    p.title = title;
    p.y_label = "share of the valid contacts";
    p.x_label = x_label;
    p.time = std::move(x);
    return p;
  };
  ReportPlot latency_share = share_plot("latency", "Single contacts detected within a latency (from the first plant contact)",
                                        "latency [s] (target: median <= 0.6 s)", grid(kLatencyStep, kLatencyPoints));
  ReportPlot sigma_share = share_plot("sigma-error", "Single contacts located within an error of sigma",
                                      "|sigma estimated - sigma true| / segment length (target: median <= 0.1)",
                                      grid(kSigmaStep, kSigmaPoints));
  int disc_single = 0, disc_single_ok = 0, pre_contact_alarms = 0;
  for (int k = 0; k < nseg; ++k) {
    const double L = robot.stage(robot.segment_stages()[static_cast<size_t>(k)]).segment.length;
    int touched = 0, detected = 0, detected_soon = 0, detected_any = 0, located = 0, within1 = 0;
    int within1_tracker = 0, by_forces = 0, identified = 0;
    std::vector<double> sigma_err, sigma_err_tracker, found_force, missed_force, latency;
    std::array<int, kForceBins.size()> bin_trials{}, bin_detected{}, bin_within1{};
    for (int i = 0; i < n; ++i) {
      progress(seg_name(k).c_str(), i);
      std::mt19937_64 rng(derive_seed(options.seed, static_cast<std::uint64_t>((k + 1) * 1000003 + i)));
      CollisionTrialSpec spec = new_spec(rng);
      const double t_c = place_single_contact(robot, rng, k, -1.0, 1.5, 3.5, spec, window);
      const CollisionTrialOutcome o = run_collision_trial(robot, spec);
      const CollisionTrialOutcome::Segment& s = o.segments[static_cast<size_t>(k)];
      ExperimentRow row;
      row.add("kind", seg_name(k)).add("trial", static_cast<double>(i)).add("planned_time_s", t_c);
      row.add("first_touched", o.first_touched >= 0 ? seg_name(o.first_touched) : std::string("none"));
      note_plant(o, row);
      if (plant_failed_before_contact(o, {k})) {
        ++invalid_plant;
        row.add("detections", detections_text(robot, o));
        res.rows.push_back(row.add("valid", 0.0));
        continue;
      }
      for (int j = 0; j < nseg; ++j) {
        const auto& sj = o.segments[static_cast<size_t>(j)];
        if (sj.detection.collision && (!sj.touched || sj.detection.time < sj.contact_time) &&
            (o.first_touched < 0 || sj.detection.time < o.first_contact_time)) {
          ++pre_contact_alarms;
        }
      }
      row.add("detections", detections_text(robot, o)).add("detected_by", detected_by_text(robot, o));
      row.add("cusum", s.max_cusum).add("jfd_ratio", s.max_jfd_ratio);
      // Counted only when the planned segment is the one the plant touched first.
      if (!s.touched || o.first_touched != k) {
        res.rows.push_back(row.add("valid", 0.0));
        continue;
      }
      ++touched;
      row.add("valid", 1.0).add("contact_time_s", s.contact_time).add("sigma_true_mm", s.contact_sigma * 1e3);
      row.add("max_contact_force_g", s.max_contact_force / kGram);
      const bool det = detected_after_contact(s);
      detected += det;
      identified += det && s.detection.identified;
      detected_soon += det && s.detection.time - s.contact_time <= kSoonS;
      (det ? found_force : missed_force).push_back(s.max_contact_force / kGram);
      const size_t bin = force_bin(s.max_contact_force / kGram);
      ++bin_trials[bin];
      bin_detected[bin] += det;
      row.add("detected", det ? 1.0 : 0.0);
      // The segment whose detection the load cells moved here (docs/sensing.md, Which segment touches).
      if (det && s.detection.identified) row.add("identified_from", seg_name(s.detection.identified_from));
      if (det) {
        latencies.push_back(s.detection.time - s.contact_time);
        latency.push_back(s.detection.time - s.contact_time);
        row.add("latency_s", s.detection.time - s.contact_time);
      }
      double first_det = std::numeric_limits<double>::infinity();
      for (const auto& sj : o.segments) {
        if (sj.detection.collision && sj.detection.time >= o.first_contact_time) {
          first_det = std::min(first_det, sj.detection.time);
        }
      }
      if (std::isfinite(first_det)) {
        latencies_any.push_back(first_det - o.first_contact_time);
        ++detected_any;
      }
      const sensing::ContactEstimate& e = s.detection.estimate;
      if (det && s.detection.located && e.valid) {
        ++located;
        const int disk_true = static_cast<int>(std::lround(s.contact_sigma / (L / (e.num_disks - 1))));
        const bool near = std::abs(e.disk - disk_true) <= 1;
        within1 += near;
        bin_within1[bin] += near;
        sigma_err.push_back(std::abs(e.sigma - s.contact_sigma) / L);
        // Algorithm 5's own estimate (the tracker's), kept beside the load cells' when they located.
        const double sigma_tracker = s.detection.smd_sigma;
        within1_tracker += std::abs(s.detection.smd_disk - disk_true) <= 1;
        sigma_err_tracker.push_back(std::abs(sigma_tracker - s.contact_sigma) / L);
        by_forces += e.from_forces;
        row.add("disk_true", static_cast<double>(disk_true))
            .add("disk_est", static_cast<double>(e.disk))
            .add("sigma_est_mm", e.sigma * 1e3)
            .add("sigma_std_mm", e.sigma_std * 1e3)
            .add("contact_model", std::string(sensing::contact_frame_name(e.frame)))
            .add("located_by", std::string(e.from_forces ? "load-cells" : "tracker"))
            .add("sigma_tracker_mm", sigma_tracker * 1e3);
        if (e.from_forces) {
          // How the load cells' estimate was read: its instant after the assumed contact and
          // the share of the change its fit explains.
          const sensing::ForceContactEstimate& fe = s.detection.force_estimate;
          row.add("force_read_s", fe.t_after - s.detection.contact_time).add("force_explained", fe.explained);
        }
      }
      if (k > 0) {
        // A single contact on a distal segment: it alone reads "contact".
        bool ok = s.detection.collision && s.detection.role == sensing::SegmentRole::kContact;
        for (int j = 0; j < nseg; ++j) {
          if (j != k && o.segments[static_cast<size_t>(j)].detection.role == sensing::SegmentRole::kContact) ok = false;
        }
        ++disc_single;
        disc_single_ok += ok;
        row.add("discrimination_ok", ok ? 1.0 : 0.0);
      }
      res.rows.push_back(row);
    }
    const std::string nm = seg_name(k);
    res.metrics["trials_valid." + nm] = touched;
    res.metrics["detection_rate." + nm] = touched > 0 ? static_cast<double>(detected) / touched : kNaN;
    res.metrics["detection_rate_within_1_2s." + nm] =
        touched > 0 ? static_cast<double>(detected_soon) / touched : kNaN;
    // Detected contacts that the load cells placed here from a proximal segment's detection.
    res.metrics["identified_by_load_cells." + nm] = detected > 0 ? static_cast<double>(identified) / detected : kNaN;
    res.metrics["detection_rate_any." + nm] = touched > 0 ? static_cast<double>(detected_any) / touched : kNaN;
    res.metrics["disk_within_1." + nm] = located > 0 ? static_cast<double>(within1) / touched : kNaN;
    res.metrics["located_rate." + nm] = touched > 0 ? static_cast<double>(located) / touched : kNaN;
    res.metrics["sigma_error_frac.median." + nm] = quantile(sigma_err, 0.5);
    res.metrics["located_by_load_cells." + nm] = located > 0 ? static_cast<double>(by_forces) / located : kNaN;
    res.metrics["disk_within_1.tracker." + nm] = located > 0 ? static_cast<double>(within1_tracker) / touched : kNaN;
    res.metrics["sigma_error_frac.median.tracker." + nm] = quantile(sigma_err_tracker, 0.5);
    // How hard the contacts pressed: the detected and the missed ones, in grams-force.
    res.metrics["contact_force_g.median.detected." + nm] = quantile(found_force, 0.5);
    res.metrics["contact_force_g.max.missed." + nm] = quantile(missed_force, 1.0);
    ReportSeries rate{nm, "", {}}, near{nm, "", {}};
    for (size_t b = 0; b < kForceBins.size(); ++b) {
      const std::string tag = std::string(kForceBins[b].tag) + "." + nm;
      const double r = bin_trials[b] > 0 ? static_cast<double>(bin_detected[b]) / bin_trials[b] : kNaN;
      const double w = bin_trials[b] > 0 ? static_cast<double>(bin_within1[b]) / bin_trials[b] : kNaN;
      res.metrics["trials_valid.by_force." + tag] = bin_trials[b];
      res.metrics["detection_rate.by_force." + tag] = r;
      res.metrics["disk_within_1.by_force." + tag] = w;
      rate.values.push_back(r);
      near.values.push_back(w);
    }
    by_force.series.push_back(std::move(rate));
    location_by_force.series.push_back(std::move(near));
    latency_share.series.push_back(share_at_most(nm, latency, touched, kLatencyStep, kLatencyPoints));
    sigma_share.series.push_back(share_at_most(nm, sigma_err, touched, kSigmaStep, kSigmaPoints));
  }
  res.plots.push_back(std::move(latency_share));
  res.plots.push_back(std::move(sigma_share));
  res.plots.push_back(std::move(by_force));
  res.plots.push_back(std::move(location_by_force));
  res.metrics["latency_s.median"] = quantile(latencies, 0.5);
  res.metrics["latency_s.p95"] = quantile(latencies, 0.95);
  res.metrics["latency_s.max"] = quantile(latencies, 1.0);
  res.metrics["latency_any_s.median"] = quantile(latencies_any, 0.5);
  res.metrics["pre_contact_alarms"] = pre_contact_alarms;

  // Proximal-first dual contacts: segment a touched first, a more distal b 1.2-1.6 s later.
  int disc_dual = 0, disc_dual_ok = 0;
  for (int i = 0; i < n && nseg >= 2; ++i) {
    progress("dual", i);
    std::mt19937_64 rng(derive_seed(options.seed, static_cast<std::uint64_t>(99 * 1000003 + i)));
    const int pair = i % 3;
    const int a = nseg >= 3 ? (pair == 2 ? 1 : 0) : 0;
    const int b = nseg >= 3 ? (pair == 0 ? 1 : 2) : 1;
    CollisionTrialSpec spec = new_spec(rng);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double t1 = place_single_contact(robot, rng, a, -1.0, 1.2, 1.8, spec, window);
    const double t2 = t1 + 1.2 + 0.4 * u(rng);
    const double Lb = robot.stage(robot.segment_stages()[static_cast<size_t>(b)]).segment.length;
    ExperimentRow row;
    row.add("kind", "dual").add("trial", static_cast<double>(i)).add("segments", seg_name(a) + "+" + seg_name(b));
    if (!add_contact_on_plant(robot, rng, b, Lb * (3.0 + 4.0 * u(rng)) / 7.0, t2, spec)) {
      res.rows.push_back(row.add("valid", 0.0));
      continue;
    }
    if (window == TrialWindow::kAroundContact) spec.t_end = t2 + 1.0;
    const CollisionTrialOutcome o = run_collision_trial(robot, spec);
    const auto& sa = o.segments[static_cast<size_t>(a)];
    const auto& sb = o.segments[static_cast<size_t>(b)];
    row.add("detections", detections_text(robot, o));
    note_plant(o, row);
    const bool failed = plant_failed_before_contact(o, {a, b});  // either touch instant unknown
    invalid_plant += failed;
    if (failed || !sa.touched || !sb.touched || o.first_touched != a) {
      res.rows.push_back(row.add("valid", 0.0));
      continue;
    }
    const bool ok = sa.detection.role == sensing::SegmentRole::kContact &&
                    sb.detection.role == sensing::SegmentRole::kContact;
    ++disc_dual;
    disc_dual_ok += ok;
    res.rows.push_back(row.add("valid", 1.0)
                           .add("contact_gap_s", sb.contact_time - sa.contact_time)
                           .add("first_force_g", sa.max_contact_force / kGram)
                           .add("second_force_g", sb.max_contact_force / kGram)
                           .add("discrimination_ok", ok ? 1.0 : 0.0));
  }
  options.report_progress(total, total);
  const int disc = disc_single + disc_dual;
  res.metrics["dual_discrimination_rate"] =
      disc > 0 ? static_cast<double>(disc_single_ok + disc_dual_ok) / disc : kNaN;
  res.metrics["dual_discrimination_rate.single_distal"] =
      disc_single > 0 ? static_cast<double>(disc_single_ok) / disc_single : kNaN;
  res.metrics["dual_discrimination_rate.proximal_first"] =
      disc_dual > 0 ? static_cast<double>(disc_dual_ok) / disc_dual : kNaN;
  res.metrics["trials_valid.dual"] = disc_dual;
  // Trials whose plant failed to converge at some step, and contact trials left out for it.
  res.metrics["plant_failure_trials"] = plant_failure_trials;
  res.metrics["trials_invalid.plant_failure"] = invalid_plant;

  add_check(res, "false_positive_rate", "<=", 0.0);
  for (int k = 0; k < nseg; ++k) {
    add_check(res, "detection_rate." + seg_name(k), ">=", k < 2 ? 1.0 : 0.95);
  }
  add_check(res, "latency_s.median", "<=", 0.6);
  add_check(res, "dual_discrimination_rate", ">=", 0.9);
  for (int k = 0; k < std::min(nseg, 2); ++k) {  // the location figures of issue 7 (segments 1-2)
    add_check(res, "disk_within_1." + seg_name(k), ">=", 0.9);
    add_check(res, "sigma_error_frac.median." + seg_name(k), "<=", 0.1);
  }
  res.notes.push_back("bajo3seg on the plant, joint control with compensation, Ch. IV trajectory with both end points "
                      "moved by up to 8 deg; tracker installation and noise drawn per trial; rigid rods "
                      "(radius 2-5 mm) across in the path of a random point from disk 2 to the end disk");
  res.notes.push_back("detection rate, latency and location count the trials whose first plant contact was on the "
                      "planned segment (trials_valid.*)");
  return res;
}

}  // namespace tendril::app::experiments
