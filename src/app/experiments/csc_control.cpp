// The Ch. III configuration-space controller experiments of Bajo (2013) on the simulated
// bajo3seg with the plant's default, non-ideal actuation:
//   `tendril experiment csc-phase-lag`: sinusoids 0.1-2 Hz on each theta and delta, with and
//     without the CSC (Figs. III.3-III.5); phase lag and amplitude ratio by least-squares sinusoid
//     fits over the whole periods after the transient;
//   `tendril experiment csc-quintic`: the multi-DoF quintic (Figs. III.10-III.12) under the CSC,
//     conventional joint control and joint control with the model-based actuation compensation.
// Every run is a built-in scenario (csc-phase-lag-seg1-theta, csc-quintic) with --set overrides.
//
// "joint" is conventional joint-space control as in the reference's Ch. III comparisons: the joint
// loop alone, neither the CSC nor the model-based compensation (that compensation is Ch. V's,
// later than Ch. III). "joint_comp" adds the compensation, to show how much of the gap it
// closes. The CSC runs with the compensation as its pre-compensation block C of Fig. III.1.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../app_util.hpp"
#include "../control_metrics.hpp"
#include "experiments.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app::experiments {

namespace {

struct Controller {
  const char* name;      ///< in metric names
  const char* type;      ///< controller.type
  bool compensation;
};

constexpr Controller kCsc{"csc", "csc", true};
constexpr Controller kJoint{"joint", "joint", false};
constexpr Controller kJointComp{"joint_comp", "joint", true};

RunResult run_builtin(const std::string& scenario, const Controller& c, std::vector<std::string> overrides,
                      const ExperimentOptions& options, std::uint64_t seed) {
  overrides.push_back(std::string("controller.type=") + c.type);
  overrides.push_back(std::string("controller.compensation=") + (c.compensation ? "true" : "false"));
  overrides.push_back("seed=" + std::to_string(seed));
  overrides.insert(overrides.end(), options.overrides.begin(), options.overrides.end());
  const Scenario sc = resolve_scenario(scenario, overrides);
  RunOptions ro;
  ro.quiet = true;
  ro.write_files = false;
  return run_scenario(sc, ro);
}

/// Duration of a phase-lag run at f: the transient (one period, at least 1 s) and then whole
/// periods covering at least 3 s (one period at least).
double phase_lag_duration(double f) {
  const double transient = std::max(1.0 / f, 1.0);
  const double periods = std::max(1.0, std::ceil(3.0 * f));
  return transient + periods / f + 0.01;
}

}  // namespace

ExperimentResult run_csc_phase_lag(const ExperimentOptions& options) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  ExperimentResult res;
  res.robot = robot.name();
  const std::vector<double> freqs = {0.1, 0.2, 0.5, 1.0, 1.5, 2.0};
  const std::vector<std::string> coords = {"seg1.theta", "seg1.delta", "seg2.theta",
                                           "seg2.delta", "seg3.theta", "seg3.delta"};
  std::vector<Controller> controllers = {kCsc, kJoint};
  std::uint64_t index = 0;
  int failures = 0;
  for (const std::string& coord : coords) {
    ReportPlot lag_plot, ratio_plot;
    lag_plot.id = "phase-lag-" + coord;
    lag_plot.title = "Phase lag of " + coord + " vs frequency (x axis: frequency)";
    lag_plot.y_label = "phase lag";
    lag_plot.x_label = "frequency [Hz]";
    ratio_plot.id = "amplitude-ratio-" + coord;
    ratio_plot.title = "Amplitude ratio true / desired of " + coord + " vs frequency (x axis: frequency)";
    ratio_plot.y_label = "amplitude ratio";
    ratio_plot.x_label = "frequency [Hz]";
    lag_plot.time = freqs;
    ratio_plot.time = freqs;
    for (const Controller& c : controllers) {
      ReportSeries lag{std::string(c.name), "deg", {}}, ratio{std::string(c.name), "", {}};
      for (double f : freqs) {
        options.report_status("csc-phase-lag: " + std::string(c.name) + " " + coord + " " + detail::shortest(f) + " Hz");
        const RunResult r = run_builtin(
            "csc-phase-lag-seg1-theta", c,
            {"trajectory.coordinate=" + coord, "trajectory.frequency=" + detail::shortest(f),
             "duration=" + detail::shortest(phase_lag_duration(f))},
            options, derive_seed(options.seed, index++));
        const std::string key = std::string(c.name) + "." + coord + "." + detail::frequency_tag(f);
        // The scenario names its metrics after controller.type (csc / joint).
        const std::string run_key = std::string(c.type) + "." + coord + "." + detail::frequency_tag(f);
        const auto it = r.metrics.find("phase_lag_deg." + run_key);
        const auto jt = r.metrics.find("amplitude_ratio." + run_key);
        const double lag_deg = it == r.metrics.end() ? NAN : it->second;
        const double amp = jt == r.metrics.end() ? NAN : jt->second;
        failures += static_cast<int>(r.metrics.count("plant.failures") ? r.metrics.at("plant.failures") : 0);
        res.metrics["phase_lag_deg." + key] = lag_deg;
        res.metrics["amplitude_ratio." + key] = amp;
        lag.values.push_back(lag_deg);
        ratio.values.push_back(amp);
        ExperimentRow row;
        row.add("controller", c.name).add("coordinate", coord).add("frequency_hz", f).add("phase_lag_deg", lag_deg)
            .add("amplitude_ratio", amp);
        res.rows.push_back(std::move(row));
      }
      lag_plot.series.push_back(std::move(lag));
      ratio_plot.series.push_back(std::move(ratio));
    }
    res.plots.push_back(std::move(lag_plot));
    res.plots.push_back(std::move(ratio_plot));
  }
  const double csc = res.metrics["phase_lag_deg.csc.seg1.theta.f0_5"];
  const double joint = res.metrics["phase_lag_deg.joint.seg1.theta.f0_5"];
  res.metrics["phase_lag_reduction.seg1.theta.f0_5"] = 1.0 - csc / joint;
  res.metrics["plant.failures"] = failures;
  add_check(res, "phase_lag_reduction.seg1.theta.f0_5", ">=", 0.3);
  add_check(res, "plant.failures", "==", 0.0);
  res.notes.push_back("bajo3seg, plant defaults (line compliance, friction, backlash, joint servo), tracker 1.4 mm / 0.5 deg at 125 Hz");
  res.notes.push_back("centre [60, 0, 60, 0, 60, 0] deg, amplitude 10 deg on one coordinate at a time");
  res.notes.push_back("csc: configuration-space controller (kp 4/s) with the actuation compensation; joint: the joint loop alone (no CSC, no compensation)");
  res.notes.push_back("phase lag and amplitude ratio: least-squares sinusoids at the known frequency over whole periods after max(1 period, 1 s)");
  res.trials = static_cast<int>(index);
  return res;
}

ExperimentResult run_csc_quintic(const ExperimentOptions& options) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  ExperimentResult res;
  res.robot = robot.name();
  const std::vector<std::string> coords = {"seg1.theta", "seg1.delta", "seg2.theta",
                                           "seg2.delta", "seg3.theta", "seg3.delta"};
  std::uint64_t index = 0;
  for (const Controller& c : {kCsc, kJoint, kJointComp}) {
    options.report_status("csc-quintic: " + std::string(c.name));
    const RunResult r = run_builtin("csc-quintic", c, {}, options, derive_seed(options.seed, index++));
    for (const std::string& coord : coords) {
      const auto it = r.metrics.find("rms_error_deg." + std::string(c.type) + "." + coord);
      const double v = it == r.metrics.end() ? NAN : it->second;
      res.metrics["rms_error_deg." + std::string(c.name) + "." + coord] = v;
    }
  }
  double worst_csc = 0.0, min_ratio = 1e300, min_ratio_comp = 1e300;
  for (const std::string& coord : coords) {
    const double csc = res.metrics["rms_error_deg.csc." + coord];
    const double joint = res.metrics["rms_error_deg.joint." + coord];
    const double comp = res.metrics["rms_error_deg.joint_comp." + coord];
    worst_csc = std::max(worst_csc, csc);
    ExperimentRow row;
    row.add("coordinate", coord).add("csc_deg", csc).add("joint_deg", joint).add("joint_comp_deg", comp);
    if (coord.ends_with(".theta")) {
      res.metrics["rms_ratio.joint_over_csc." + coord] = joint / csc;
      res.metrics["rms_ratio.joint_comp_over_csc." + coord] = comp / csc;
      min_ratio = std::min(min_ratio, joint / csc);
      min_ratio_comp = std::min(min_ratio_comp, comp / csc);
      row.add("joint_over_csc", joint / csc).add("joint_comp_over_csc", comp / csc);
    }
    res.rows.push_back(std::move(row));
  }
  res.metrics["rms_error_deg.csc.max"] = worst_csc;
  res.metrics["rms_ratio.joint_over_csc.theta_min"] = min_ratio;
  res.metrics["rms_ratio.joint_comp_over_csc.theta_min"] = min_ratio_comp;
  add_check(res, "rms_error_deg.csc.max", "<=", 0.5);
  add_check(res, "rms_ratio.joint_over_csc.theta_min", ">=", 3.0);
  res.notes.push_back("quintic [45, 0, 45, 45, 45, -45] -> [60, 15, 60, 30, 30, -30] deg in 5 s (Ch. III), plant defaults");
  res.notes.push_back("csc: CSC with the actuation compensation; joint: conventional joint control (no CSC, no compensation); joint_comp: joint control with the model-based compensation (not a Ch. III controller; the 3x figure is not reached against it)");
  res.trials = static_cast<int>(index);
  return res;
}

}  // namespace tendril::app::experiments
