#include "tendril/app/analysis_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "app_util.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/kinematics/segment.hpp"
#include "tendril/model/error.hpp"

namespace tendril::app {

namespace {

constexpr int kPointsPerSegment = 24;

std::string fixed(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

/// Point at arc length s of segment stage `st` in W, at the configuration of ws.
Vec3 segment_point(const model::Robot& robot, const kinematics::Workspace& ws, const VecX& psi, int st, double s) {
  const model::Stage& stage = robot.stage(st);
  const int o = stage.psi_offset;
  const Pose X_BS = kinematics::segment_frame_at(stage.segment.length, psi[o], psi[o + 1], s);
  return robot.X_WB().transform((kinematics::stage_base_frame(robot, ws, st) * X_BS).p);
}

}  // namespace

ReportData collision_analysis_report(const model::Robot& robot, const sensing::CollisionLog& log,
                                     const sensing::CollisionAnalysis& a, double frame_rate) {
  if (!(frame_rate > 0.0) || !std::isfinite(frame_rate)) {
    throw InputError("collision analysis report: frame_rate must be positive [Hz]");
  }
  const std::vector<int>& segs = robot.segment_stages();
  if (a.segments.size() != segs.size() || log.t.empty()) {
    throw InputError("collision analysis report: the analysis is not of this robot's log");
  }
  ReportData d;
  d.title = "Collision analysis of " + log.source + " on " + robot.name();
  d.scenario = "analyze collision";
  d.robot = robot.name();
  d.facts.push_back({"log", std::to_string(a.samples) + " rows at " + fixed("%.4g", a.rate_hz) + " Hz"});
  d.facts.push_back({"gate zeta", fixed("%.4g", a.zeta) + " rad/s"});
  d.facts.push_back({"filter lag", fixed("%.4g", a.lag_s) + " s"});

  // Per segment: the detection and the location in one line, and the plots.
  ReportTable table;
  table.title = "Detections";
  table.columns = {"segment", "detected", "at [s]", "role", "SMD at [s]", "JFD at [s]", "disk", "sigma [mm]",
                   "+- [mm]", "located by", "max mu_b [mm]", "median epsilon [mm]", "max chi [N m]"};
  for (size_t k = 0; k < segs.size(); ++k) {
    const sensing::SegmentAnalysis& s = a.segments[k];
    const sensing::SegmentCollision& c = s.collision;
    const bool loc = c.located && c.estimate.valid;
    std::string fact = c.collision ? "detected at " + fixed("%.3f s", c.time) + " (" + sensing::segment_role_name(c.role) + ")"
                                   : "no collision detected";
    if (loc && c.estimate.disk == 0) {
      fact += "; location not resolved (d0, the no-contact guess, fits best)";
    } else if (loc) {
      fact += "; contact at disk d" + std::to_string(c.estimate.disk) + ", sigma " + fixed("%.1f", c.estimate.sigma * 1e3) +
              " +- " + fixed("%.1f mm", c.estimate.sigma_std * 1e3) + (c.estimate.from_forces ? " (load cells)" : "");
    }
    d.facts.push_back({"collision " + s.name, fact});
    auto t_or_dash = [](bool on, double t) { return on ? fixed("%.3f", t) : std::string("-"); };
    table.rows.push_back({s.name, c.collision ? "yes" : "no", t_or_dash(c.collision, c.time),
                          sensing::segment_role_name(c.role), t_or_dash(c.smd_detected, c.smd_time),
                          t_or_dash(c.jfd_detected, c.jfd_time), loc ? "d" + std::to_string(c.estimate.disk) : "-",
                          loc ? fixed("%.1f", c.estimate.sigma * 1e3) : "-",
                          loc ? fixed("%.1f", c.estimate.sigma_std * 1e3) : "-",
                          loc ? (c.estimate.from_forces ? "load cells" : "tracker") : "-",
                          s.smd.samples > 0 ? fixed("%.3g", s.smd.max * 1e3) : "-",
                          s.epsilon.samples > 0 ? fixed("%.3g", s.epsilon.median * 1e3) : "-",
                          s.jfd.samples > 0 ? fixed("%.3g", s.jfd.max) : "-"});
    // Each detector's statistic over its threshold: 1 is the threshold (epsilon grows as 1/|w|
    // at slow motion, so mu_b and epsilon themselves span decades; their values are in the table).
    auto ratio = [](const std::vector<double>& num, const std::vector<double>& den) {
      std::vector<double> r(num.size());
      for (size_t i = 0; i < num.size(); ++i) r[i] = den[i] > 0.0 ? num[i] / den[i] : std::nan("");
      return r;
    };
    auto one_where = [](const std::vector<double>& v) {
      std::vector<double> r(v.size());
      for (size_t i = 0; i < v.size(); ++i) r[i] = std::isfinite(v[i]) ? 1.0 : std::nan("");
      return r;
    };
    auto over_threshold = [&](const std::string& id, const std::string& what, const std::string& label,
                              const std::vector<double>& time, const std::vector<double>& num,
                              const std::vector<double>& den) {
      ReportPlot p;
      p.id = id + "-" + s.name;
      p.title = s.name + ": " + what;
      p.y_label = label;
      p.time = time;
      p.series.push_back({label + " " + s.name, "", ratio(num, den)});
      p.series.push_back({"threshold", "", one_where(p.series[0].values)});
      d.plots.push_back(std::move(p));
    };
    if (!s.smd_t.empty()) {
      over_threshold("smd", "screw motion deviation over its threshold (mu_b / epsilon, IV.14-IV.16)",
                     "mu_b / epsilon", s.smd_t, s.mu_b_series, s.epsilon_series);
    }
    if (!s.chi_series.empty()) {
      over_threshold("jfd", "joint force deviation over its threshold (chi / xi, IV.2-IV.5)", "chi / xi", log.t,
                     s.chi_series, s.xi_series);
    }
    // The run's metric names (docs/experiments.md), for what the log can tell.
    const std::string& nm = s.name;
    d.metrics["collision.detected." + nm] = c.collision ? 1.0 : 0.0;
    if (c.collision) d.metrics["collision.detect_time_s." + nm] = c.time;
    d.metrics["smd.detected." + nm] = c.smd_detected ? 1.0 : 0.0;
    if (c.smd_detected) d.metrics["smd.detect_time_s." + nm] = c.smd_time;
    if (!s.chi_series.empty()) {
      d.metrics["jfd.detected." + nm] = c.jfd_detected ? 1.0 : 0.0;
      if (c.jfd_detected) d.metrics["jfd.detect_time_s." + nm] = c.jfd_time;
      d.metrics["jfd.max_nm." + nm] = s.jfd.max;
    }
    if (s.smd.samples > 0) {
      d.metrics["smd.max_m." + nm] = s.smd.max;
      d.metrics["smd.epsilon_median_m." + nm] = s.epsilon.median;
    }
    if (loc && c.estimate.disk > 0) {
      d.metrics["contact.disk_est." + nm] = c.estimate.disk;
      d.metrics["contact.sigma_est_m." + nm] = c.estimate.sigma;
      d.metrics["contact.sigma_std_m." + nm] = c.estimate.sigma_std;
    }
  }
  if (a.whole_arm) d.facts.push_back({"whole arm", "every segment in contact"});
  d.table = std::move(table);

  // The events, and the instant from which each located segment's estimate is drawn.
  std::vector<double> drawn_from(segs.size(), std::numeric_limits<double>::infinity());
  for (const sensing::CollisionEvent& e : a.events) {
    std::string label = sensing::event_kind_name(e.kind);
    if (e.segment >= 0) {
      label += " " + a.segments[static_cast<size_t>(e.segment)].name;
      if (e.kind == sensing::CollisionEventKind::kContactLocated) {
        drawn_from[static_cast<size_t>(e.segment)] = std::min(drawn_from[static_cast<size_t>(e.segment)], e.t);
      }
    }
    d.events.push_back({e.t, label});
  }

  // The replay: the model at the commanded Psi of the log's rows, frame_rate per second.
  for (int st : segs) d.links.push_back(detail::segment_link(robot.stage(st)));
  kinematics::Workspace ws(robot);
  // Frame k is the first row at or after t0 + k / frame_rate (a nanosecond's tolerance for the
  // rounding of the log's times), and the last row always.
  const double t0 = log.t.front();
  long frame = 0;
  for (size_t i = 0; i < log.t.size(); ++i) {
    if (log.t[i] + 1e-9 < t0 + static_cast<double>(frame) / frame_rate && i + 1 < log.t.size()) continue;
    while (t0 + static_cast<double>(frame) / frame_rate <= log.t[i] + 1e-9) ++frame;
    kinematics::forward_kinematics(robot, ws, log.psi[i]);
    ReportFrame f;
    for (size_t k = 0; k < segs.size(); ++k) {
      const double L = robot.stage(segs[k]).segment.length;
      std::vector<Vec3> line;
      for (int j = 0; j < kPointsPerSegment; ++j) {
        line.push_back(segment_point(robot, ws, log.psi[i], segs[k], L * j / (kPointsPerSegment - 1)));
      }
      f.centrelines.push_back(std::move(line));
      const sensing::SegmentCollision& c = a.segments[k].collision;
      // d0 is the no-contact guess: nothing to draw.
      if (c.located && c.estimate.valid && c.estimate.disk > 0 && log.t[i] >= drawn_from[k]) {
        ReportContact rc;
        rc.p_W = segment_point(robot, ws, log.psi[i], segs[k], c.estimate.sigma);
        rc.estimated = true;
        rc.label = a.segments[k].name + " (estimated, sigma " + fixed("%.1f", c.estimate.sigma * 1e3) + " +- " +
                   fixed("%.1f mm)", c.estimate.sigma_std * 1e3);
        f.contacts.push_back(rc);
      }
    }
    d.time.push_back(log.t[i]);
    d.frames.push_back(std::move(f));
  }
  return d;
}

}  // namespace tendril::app
