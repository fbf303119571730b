// `tendril analyze collision ROBOT --log FILE [--json]`: the online collision detector (SMD,
// Algorithm 4; JFD when the log has load cells) and contact location (Algorithm 5) run over a
// recorded CSV log. Format: docs/analyze.md.

#include <algorithm>
#include <cmath>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "cli_util.hpp"
#include "command.hpp"
#include "tendril/app/analysis_report.hpp"
#include "tendril/app/collision_trial.hpp"
#include "tendril/app/report.hpp"
#include "tendril/app/scenario.hpp"
#include "tendril/model/loader.hpp"
#include "tendril/sensing/collision_log.hpp"

namespace tendril::cli {
namespace {

struct AnalyzeCollisionOptions {
  std::string robot;
  std::string log;
  bool json = false;
  std::string combination = "smd";
  double zeta = 0.0;
  int window = sensing::PoseRateOptions{}.window;
  int q = sensing::SmdOptions{}.window_q;
  double epsilon = 0.0;  // > 0: fixed threshold
  bool no_baseline = false;
  std::string contact_model = "auto";  // one name, or one per segment, comma-separated
  bool exclude_free = false;
  double jfd_onset_fraction = 0.0;
  bool jfd_extrapolate = false;
  double proximal_onset_keeps = sensing::CollisionOptions{}.proximal_onset_keeps_s;
  bool tracker_location = false;  // Algorithm 5 alone, not the log's load cells
  bool no_identify = false;       // contacts stay on the segments the detectors fired on
  std::string scenario;  // non-empty: the detector options of this scenario instead of the flags
  std::string out;       // non-empty: write report.html and figures/ there
  std::string displacement;  // segment names, comma-separated: the displacement test there
};

Json summary_json(const sensing::SeriesSummary& s) {
  if (s.samples == 0) return nullptr;
  return Json{{"samples", s.samples}, {"mean", number_json(s.mean)},
              {"median", number_json(s.median)}, {"p95", number_json(s.p95)},
              {"max", number_json(s.max)}, {"max_time", number_json(s.max_time)}};
}

Json optional_time(bool on, double t) { return on ? number_json(t) : Json(nullptr); }

sensing::CollisionOptions detector_options(const AnalyzeCollisionOptions& o) {
  sensing::CollisionOptions opts;
  if (o.combination == "smd") opts.combination = sensing::DetectorCombination::kSmd;
  else if (o.combination == "jfd") opts.combination = sensing::DetectorCombination::kJfd;
  else if (o.combination == "either") opts.combination = sensing::DetectorCombination::kEither;
  else if (o.combination == "both") opts.combination = sensing::DetectorCombination::kBoth;
  else throw ArgError("--detector", "must be smd, jfd, either or both, got '" + o.combination + "'");
  opts.smd.zeta = o.zeta;
  opts.force_location.locate = !o.tracker_location;
  opts.force_location.identify = !o.no_identify;
  opts.smd.filter.window = o.window;
  opts.smd.window_q = o.q;
  opts.jfd.window_q = o.q;
  opts.contact.correlated_samples = o.window;
  if (o.epsilon > 0.0) {
    opts.smd.threshold = sensing::ThresholdMode::kFixed;
    opts.smd.epsilon = o.epsilon;
  }
  if (o.no_baseline) opts.smd.baseline_time = 0.0;
  // One model, or one per segment (chain order): "elastic,elastic,auto".
  std::vector<sensing::ContactFrame> models;
  for (size_t begin = 0;;) {
    const size_t end = o.contact_model.find(',', begin);
    const std::string name = o.contact_model.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    sensing::ContactFrame f{};
    if (!sensing::contact_frame_from_name(name, f)) {
      throw ArgError("--contact-model", "must be auto, base, world, normal or elastic, or one of them per segment "
                                        "separated by commas, got '" + o.contact_model + "'");
    }
    models.push_back(f);
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  opts.contact.frame = models.front();
  if (models.size() > 1) opts.contact_models = models;
  opts.contact.exclude_free = o.exclude_free;
  opts.jfd_onset_fraction = o.jfd_onset_fraction;
  opts.jfd_onset_extrapolate = o.jfd_extrapolate;
  if (!(o.proximal_onset_keeps >= 0.0) || !std::isfinite(o.proximal_onset_keeps)) {
    throw ArgError("--proximal-onset-keeps", "must be >= 0 [s] (0: off)");
  }
  opts.proximal_onset_keeps_s = o.proximal_onset_keeps;
  if (!(o.jfd_onset_fraction >= 0.0 && o.jfd_onset_fraction < 1.0)) {
    throw ArgError("--jfd-onset-fraction", "must be in [0, 1)");
  }
  if (o.jfd_extrapolate && !(o.jfd_onset_fraction > 0.0)) {
    throw ArgError("--jfd-extrapolate", "needs --jfd-onset-fraction > 0 (e.g. 0.5)");
  }
  std::string why;
  if (!opts.smd.filter.is_valid(&why)) throw ArgError("--window", why);
  if (!opts.is_valid(&why)) throw ArgError("analyze collision", why);
  return opts;
}

// --scenario: the online detector of a scenario (built-in name or file), for its robot only.
sensing::CollisionOptions scenario_options(const AnalyzeCollisionOptions& o, const model::Robot& robot) {
  const app::Scenario sc = app::resolve_scenario(o.scenario);
  const model::Robot scenario_robot = model::resolve_robot(sc.robot);
  if (scenario_robot.name() != robot.name()) {
    throw ArgError("--scenario", "scenario '" + sc.name + "' is for robot '" + scenario_robot.name() +
                                     "', the log is analysed for '" + robot.name() + "'");
  }
  return app::scenario_detector_options(sc);
}

int run_analyze_collision(Context& ctx, const AnalyzeCollisionOptions& o) {
  const model::Robot robot = load_robot_arg(o.robot);
  sensing::CollisionOptions opts = o.scenario.empty() ? detector_options(o) : scenario_options(o, robot);
  // --displacement seg1[,seg2]: the end-disk displacement test on those segments.
  for (size_t begin = 0; !o.displacement.empty();) {
    const size_t end = o.displacement.find(',', begin);
    const std::string name = o.displacement.substr(begin, end == std::string::npos ? std::string::npos : end - begin);
    const std::vector<int>& segs = robot.segment_stages();
    int k = -1;
    std::string names;
    for (size_t j = 0; j < segs.size(); ++j) {
      names += (j ? ", " : "") + robot.stage(segs[j]).name;
      if (robot.stage(segs[j]).name == name) k = static_cast<int>(j);
    }
    if (k < 0) throw ArgError("--displacement", "unknown segment '" + name + "' of robot '" + robot.name() + "' (" + names + ")");
    if (std::find(opts.displacement_segments.begin(), opts.displacement_segments.end(), k) ==
        opts.displacement_segments.end()) {
      opts.displacement_segments.push_back(k);
    }
    if (end == std::string::npos) break;
    begin = end + 1;
  }
  if (!opts.contact_models.empty() && opts.contact_models.size() != robot.segment_stages().size()) {
    throw ArgError(o.scenario.empty() ? "--contact-model" : "--scenario",
                   "names " + std::to_string(opts.contact_models.size()) + " models, robot '" +
                                          robot.name() + "' has " + std::to_string(robot.segment_stages().size()) +
                                          " segments");
  }
  const sensing::CollisionLog log = sensing::read_collision_log_file(robot, o.log);
  if (opts.combination != sensing::DetectorCombination::kSmd && !log.has_forces) {
    if (!o.scenario.empty()) {
      throw ArgError("--scenario", "scenario '" + o.scenario +
                                       "' runs the joint force deviation, which needs load-cell columns (<q>.force) in the log");
    }
    throw ArgError("--detector", "'" + o.combination + "' needs load-cell columns (<q>.force) in the log");
  }
  const sensing::CollisionAnalysis a = sensing::analyze_collision_log(robot, log, opts);
  // The report is written before anything is printed: a folder that cannot be written is an
  // error with nothing half-done (write_report renames each file into place).
  std::string report_html;
  if (!o.out.empty()) {
    app::ReportData data = app::collision_analysis_report(robot, log, a);
    data.facts.insert(data.facts.begin() + 1, {"detector", sensing::combination_name(opts.combination)});
    report_html = app::write_report(data, o.out).html.string();
  }
  const auto seg_name = [&a](int k) -> Json {
    return k < 0 ? Json(nullptr) : Json(a.segments[static_cast<size_t>(k)].name);
  };

  if (o.json) {
    Json segments = Json::array();
    for (const sensing::SegmentAnalysis& s : a.segments) {
      const sensing::SegmentCollision& c = s.collision;
      Json contact = nullptr;
      if (c.located && c.estimate.valid) {
        Json mean_smd = Json::array();
        for (int j = 0; j < c.estimate.num_disks; ++j) {
          mean_smd.push_back(number_json(c.estimate.mean_smd[static_cast<size_t>(j)]));
        }
        contact = Json{{"disk", c.estimate.disk},
                       {"sigma_disk", number_json(c.estimate.sigma_disk)},
                       {"sigma", number_json(c.estimate.sigma)},
                       {"sigma_std", number_json(c.estimate.sigma_std)},
                       {"samples", c.estimate.samples},
                       {"model", sensing::contact_frame_name(c.estimate.frame)},
                       {"located_by", c.estimate.from_forces ? "load-cells" : "tracker"},
                       {"sigma_tracker", number_json(c.smd_sigma)},
                       {"theta_c", number_json(c.contact_theta)},
                       {"delta_c", number_json(c.contact_delta)},
                       {"mean_smd", mean_smd}};
      }
      segments.push_back(Json{{"name", s.name},
                              {"smd", summary_json(s.smd)},
                              {"smd_raw", summary_json(s.smd_raw)},
                              {"epsilon", summary_json(s.epsilon)},
                              {"jfd", summary_json(s.jfd)},
                              {"enabled_from", number_json(s.enabled_from)},
                              {"enabled_to", number_json(s.enabled_to)},
                              {"detected", c.collision},
                              {"detect_time", optional_time(c.collision, c.time)},
                              {"smd_time", optional_time(c.smd_detected, c.smd_time)},
                              {"jfd_time", optional_time(c.jfd_detected, c.jfd_time)},
                              {"displacement_time", optional_time(c.displacement_detected, c.displacement_time)},
                              {"role", sensing::segment_role_name(c.role)},
                              {"identified_from", seg_name(c.identified ? c.identified_from : -1)},
                              {"contact", contact}});
    }
    Json events = Json::array();
    for (const sensing::CollisionEvent& e : a.events) {
      events.push_back(Json{{"t", number_json(e.t)},
                            {"segment", seg_name(e.segment)},
                            {"kind", sensing::event_kind_name(e.kind)},
                            {"value", number_json(e.value)}});
    }
    print_json(ctx.out(), Json{{"robot", a.robot},
                               {"log", a.source},
                               {"samples", a.samples},
                               {"rate_hz", number_json(a.rate_hz)},
                               {"detector", sensing::combination_name(opts.combination)},
                               {"zeta", number_json(a.zeta)},
                               {"lag_s", number_json(a.lag_s)},
                               {"whole_arm", a.whole_arm},
                               {"segments", segments},
                               {"events", events},
                               {"report", report_html.empty() ? Json(nullptr) : Json(report_html)}});
    return 0;
  }

  std::ostream& out = ctx.out();
  out << "robot " << a.robot << ", log " << a.source << ": " << a.samples << " samples at "
      << format_number(a.rate_hz, 6) << " Hz; detector " << sensing::combination_name(opts.combination)
      << ", gate zeta " << format_number(a.zeta, 4) << " rad/s, filter lag "
      << format_number(a.lag_s, 4) << " s\n\n";
  out << "screw motion deviation over the enabled samples [mm]\n";
  Table smd({"SEGMENT", "SAMPLES", "MEAN", "MEDIAN", "P95", "MAX", "AT [s]", "EPS MEDIAN"});
  for (const sensing::SegmentAnalysis& s : a.segments) {
    smd.add_row({s.name, std::to_string(s.smd.samples), format_number(s.smd.mean * 1e3, 4),
                 format_number(s.smd.median * 1e3, 4), format_number(s.smd.p95 * 1e3, 4),
                 format_number(s.smd.max * 1e3, 4), format_number(s.smd.max_time, 5),
                 format_number(s.epsilon.median * 1e3, 4)});
  }
  smd.print(out, "  ");
  out << "\ndetections\n";
  Table det({"SEGMENT", "DETECTED", "AT [s]", "ROLE", "DISK", "SIGMA [mm]", "+- [mm]", "FROM"});
  for (const sensing::SegmentAnalysis& s : a.segments) {
    const sensing::SegmentCollision& c = s.collision;
    const bool loc = c.located && c.estimate.valid;
    det.add_row({s.name, c.collision ? "yes" : "no", c.collision ? format_number(c.time, 6) : "-",
                 sensing::segment_role_name(c.role), loc ? "d" + std::to_string(c.estimate.disk) : "-",
                 loc ? format_number(c.estimate.sigma * 1e3, 4) : "-",
                 loc ? format_number(c.estimate.sigma_std * 1e3, 3) : "-",
                 loc ? (c.estimate.from_forces ? "load cells" : "tracker") : "-"});
  }
  det.print(out, "  ");
  if (a.whole_arm) out << "  whole-arm constraint: every segment in contact\n";
  out << "\nevents\n";
  if (a.events.empty()) out << "  none\n";
  for (const sensing::CollisionEvent& e : a.events) {
    out << "  " << format_number(e.t, 6) << " s  "
        << (e.segment < 0 ? std::string("robot") : a.segments[static_cast<size_t>(e.segment)].name)
        << "  " << sensing::event_kind_name(e.kind);
    if (e.kind == sensing::CollisionEventKind::kContactLocated) {
      out << "  sigma " << format_number(e.value * 1e3, 4) << " mm";
    } else if (e.kind == sensing::CollisionEventKind::kIdentified) {
      const sensing::SegmentCollision& c = a.segments[static_cast<size_t>(e.segment)].collision;
      out << "  by the load cells, from " << a.segments[static_cast<size_t>(c.identified_from)].name
          << " (residual ratio " << format_number(e.value, 3) << ")";
    }
    out << "\n";
  }
  if (!report_html.empty()) out << "\nreport: " << report_html << "\n";
  return 0;
}

void setup_analyze(CLI::App& app, Context& ctx) {
  auto* analyze = app.add_subcommand("analyze", "Offline analysis of recorded data");
  analyze->require_subcommand(1);
  auto* cmd = analyze->add_subcommand(
      "collision",
      "Collision detection (SMD, JFD) and contact location over a CSV log (docs/analyze.md)");
  auto o = std::make_shared<AnalyzeCollisionOptions>();
  cmd->add_option("ROBOT", o->robot, "Built-in preset name or path to a description file")->required();
  cmd->add_option("--log", o->log, "CSV log: time, commanded psi, tracker poses (docs/analyze.md)")
      ->required();
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_option("--detector", o->combination, "smd (default), jfd, either or both");
  cmd->add_option("--zeta", o->zeta, "Gate on |w| [rad/s]; 0 (default): the IV.15 bound");
  cmd->add_option("--window", o->window, "Savitzky-Golay window [samples, odd, 3-63] (default 63)");
  cmd->add_option("--q", o->q, "Q of IV.17 [samples] (default 12)");
  cmd->add_option("--epsilon", o->epsilon, "Fixed SMD threshold [m] instead of the adaptive one");
  cmd->add_flag("--no-baseline", o->no_baseline, "Test the raw SMD of IV.14 (no bias baseline)");
  cmd->add_option("--contact-model", o->contact_model,
                  "Algorithm 5's contact model: auto (default: base or elastic, the better fit), "
                  "base (A2, fixed in the segment's base), world (fixed in the tracker frame), "
                  "normal (blocked along the push direction only), elastic (fixed in the tracker "
                  "frame, the proximal part bending under the contact force); or one per "
                  "segment, comma-separated (elastic,elastic,auto: collision-stats' choice on bajo3seg)");
  cmd->add_flag("--exclude-free", o->exclude_free,
                "Leave d0, the free segment, out of the contact estimate (it stays in the table)");
  cmd->add_option("--jfd-onset-fraction", o->jfd_onset_fraction,
                  "JFD onset: the last force sample with chi <= this fraction of xi (default 0: its Q-window)");
  cmd->add_flag("--jfd-extrapolate", o->jfd_extrapolate,
                "Extrapolate the JFD's ramp to chi = 0; Algorithm 5's instant the earlier of it and the SMD's");
  CLI::Option* keeps = cmd->add_option("--proximal-onset-keeps", o->proximal_onset_keeps,
                  "A proximal segment detected first keeps its contact when its fired detector's onset "
                  "came this long before the distal one's [s] (default 0.3; 0: off)");
  cmd->add_flag("--tracker-location", o->tracker_location,
                "Locate contacts with Algorithm 5 alone (the tracker), not from the log's load cells");
  cmd->add_flag("--no-identify", o->no_identify,
                "Keep each contact on the segment its detectors fired on: the log's load cells do not move "
                "it to a more distal segment whose force they carry");
  cmd->add_option("--displacement", o->displacement,
                  "Run the end-disk displacement test on these segments too (comma-separated names, e.g. seg1; "
                  "docs/sensing.md); with --scenario, added to the scenario's");
  cmd->add_option("--out", o->out,
                  "Write a report there: report.html (the robot replayed at the commanded Psi with the "
                  "estimated contacts, the SMD and JFD against their thresholds, the events) and figures/*.svg");
  CLI::Option* scenario = cmd->add_option(
      "--scenario", o->scenario,
      "Run the online detector of this scenario (built-in name or file: its sensing.collision and "
      "plant.tracker) instead of the detector flags");
  for (const char* flag : {"--detector", "--zeta", "--window", "--q", "--epsilon", "--no-baseline", "--contact-model",
                           "--exclude-free", "--jfd-onset-fraction", "--jfd-extrapolate", "--tracker-location", "--no-identify"}) {
    scenario->excludes(cmd->get_option(flag));
  }
  scenario->excludes(keeps);
  ctx.on_run(cmd, [o](Context& c) { return run_analyze_collision(c, *o); });
}

const CommandRegistrar kAnalyze("analyze", setup_analyze);

}  // namespace
}  // namespace tendril::cli
