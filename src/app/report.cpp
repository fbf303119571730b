// The run report: validation, the page (static tables + embedded data + bundle), atomic writes.

#include "tendril/app/report.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <stdexcept>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>

#include "report_bundle.hpp"
#include "report_internal.hpp"
#include "tendril/model/error.hpp"

namespace tendril::app {
namespace fs = std::filesystem;

// The page data is for looking at: single precision (7 digits, 0.1 µm over a metre) halves
// the size of the JSON against round-trip doubles.
using PageJson = nlohmann::basic_json<std::map, std::vector, std::string, bool, std::int64_t,
                                      std::uint64_t, float>;

namespace detail {

std::string xml_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 16);
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

const char* series_colour(std::size_t k) {
  // Tableau 10, the yellow darkened for white paper.
  static const char* const kPalette[] = {"#4e79a7", "#f28e2b", "#e15759", "#76b7b2", "#59a14f",
                                         "#b6992d", "#b07aa1", "#ff9da7", "#9c755f", "#79706e"};
  return kPalette[k % (sizeof kPalette / sizeof kPalette[0])];
}

}  // namespace detail

namespace {

using detail::xml_escape;

[[noreturn]] void fail(const std::string& field, const std::string& rule) {
  throw InputError("report: " + field + ": " + rule);
}

std::string idx(const char* name, size_t i) {
  return std::string(name) + "[" + std::to_string(i) + "]";
}

bool finite(const Vec3& v) { return v.allFinite(); }
bool finite(const Pose& X) { return X.R.allFinite() && X.p.allFinite(); }

void check_times(const std::vector<double>& t, const std::string& field) {
  for (size_t i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t[i])) fail(idx(field.c_str(), i), "must be finite");
    if (i > 0 && t[i] < t[i - 1])
      fail(idx(field.c_str(), i), "time stamps must not decrease (" + std::to_string(t[i]) +
                                      " after " + std::to_string(t[i - 1]) + ")");
  }
}

std::string number(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "\u221e" : "\u2212\u221e";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

PageJson vec_json(const Vec3& v) { return PageJson::array({v.x(), v.y(), v.z()}); }

// Position and unit quaternion [x, y, z, qx, qy, qz, qw] (the order three.js takes).
void append_pose(PageJson& out, const Pose& X) {
  const Eigen::Quaterniond q(X.R);
  for (double v : {X.p.x(), X.p.y(), X.p.z(), q.x(), q.y(), q.z(), q.w()}) out.push_back(v);
}

PageJson page_data(const ReportData& d) {
  PageJson j;
  j["format"] = "tendril-report/1";
  j["robot"] = d.robot;
  j["scenario"] = d.scenario;
  j["replay"] = d.replay;
  j["links"] = PageJson::array();
  for (const ReportLink& l : d.links)
    j["links"].push_back({{"name", l.name},
                          {"radius", l.radius},
                          {"disk_radius", l.disk_radius},
                          {"disk_thickness", l.disk_thickness}});
  j["time"] = PageJson::array();
  for (double t : d.time) j["time"].push_back(t);
  j["frames"] = PageJson::array();
  for (const ReportFrame& f : d.frames) {
    PageJson fj;
    fj["centrelines"] = PageJson::array();
    for (const auto& line : f.centrelines) {
      PageJson flat = PageJson::array();
      for (const Vec3& p : line)
        for (double v : {p.x(), p.y(), p.z()}) flat.push_back(v);
      fj["centrelines"].push_back(std::move(flat));
    }
    if (!f.disks.empty()) {
      fj["disks"] = PageJson::array();
      for (const auto& disks : f.disks) {
        PageJson flat = PageJson::array();
        for (const Pose& X : disks) append_pose(flat, X);
        fj["disks"].push_back(std::move(flat));
      }
    }
    if (f.target) {
      fj["target"] = PageJson::array();
      append_pose(fj["target"], *f.target);
    }
    if (!f.contacts.empty()) {
      fj["contacts"] = PageJson::array();
      for (const ReportContact& c : f.contacts) {
        PageJson cj = {{"p", vec_json(c.p_W)}, {"label", c.label}, {"estimated", c.estimated}};
        if (c.f_W) cj["f"] = vec_json(*c.f_W);
        fj["contacts"].push_back(std::move(cj));
      }
    }
    j["frames"].push_back(std::move(fj));
  }
  j["obstacles"] = PageJson::array();
  for (const ReportObstacle& o : d.obstacles) {
    const Vec3 axis = o.axis.normalized();
    j["obstacles"].push_back({{"kind", obstacle_kind_name(o.kind)},
                              {"name", o.name},
                              {"p", vec_json(o.p)},
                              {"axis", vec_json(axis)},
                              {"radius", o.radius},
                              {"length", o.length},
                              {"thickness", o.thickness}});
  }
  j["events"] = PageJson::array();
  for (const ReportEvent& e : d.events) j["events"].push_back({{"t", e.t}, {"label", e.label}});
  j["plots"] = PageJson::array();
  for (const ReportPlot& p : d.plots) {
    PageJson pj = {{"id", figure_stem(p)}, {"title", p.title}, {"y_label", p.y_label}};
    if (!p.x_label.empty()) pj["x_label"] = p.x_label;  // not time (e.g. frequency of a Bode plot)
    pj["time"] = PageJson::array();
    for (double t : p.time) pj["time"].push_back(t);
    pj["series"] = PageJson::array();
    for (size_t k = 0; k < p.series.size(); ++k) {
      const ReportSeries& s = p.series[k];
      PageJson values = PageJson::array();
      for (double v : s.values) {
        if (std::isfinite(v)) {
          values.push_back(v);
        } else {
          values.push_back(nullptr);  // a gap
        }
      }
      pj["series"].push_back({{"name", s.name},
                              {"unit", s.unit},
                              {"colour", detail::series_colour(k)},
                              {"values", std::move(values)}});
    }
    j["plots"].push_back(std::move(pj));
  }
  return j;
}

// JSON that can sit inside <script>: '<' only occurs in strings, where \u003c means the same.
std::string script_safe_json(const PageJson& j) {
  const std::string text = j.dump(-1, ' ', false, PageJson::error_handler_t::replace);
  std::string out;
  out.reserve(text.size() + 64);
  for (char c : text) {
    if (c == '<') {
      out += "\\u003c";
    } else {
      out += c;
    }
  }
  return out;
}

std::string checks_table(const ReportData& d) {
  if (d.checks.empty()) return "<p class=\"empty\">This run has no checks.</p>\n";
  std::string o =
      "<table class=\"checks\">\n<thead><tr><th>check</th><th>result</th>"
      "<th class=\"num\">value</th><th class=\"num\">limit</th></tr></thead>\n<tbody>\n";
  for (const ReportCheck& c : d.checks) {
    o += std::string("<tr class=\"") + (c.ok ? "pass" : "fail") + "\"><td><code>" +
         xml_escape(c.name) + "</code></td><td><span class=\"pill " + (c.ok ? "pass" : "fail") +
         "\">" + (c.ok ? "pass" : "fail") + "</span></td><td class=\"num\">" + number(c.value) +
         "</td><td class=\"num\">" + number(c.limit) + "</td></tr>\n";
  }
  return o + "</tbody>\n</table>\n";
}

std::string metrics_table(const ReportData& d) {
  if (d.metrics.empty()) return "<p class=\"empty\">This run has no metrics.</p>\n";
  std::string o =
      "<table class=\"metrics\">\n<thead><tr><th>metric</th>"
      "<th class=\"num\">value (SI)</th></tr></thead>\n<tbody>\n";
  for (const auto& [name, value] : d.metrics)
    o += "<tr><td><code>" + xml_escape(name) + "</code></td><td class=\"num\">" + number(value) +
         "</td></tr>\n";
  return o + "</tbody>\n</table>\n";
}

std::string events_table(const ReportData& d) {
  if (d.events.empty()) return "<p class=\"empty\">No events were recorded.</p>\n";
  std::string o =
      "<table class=\"events\">\n<thead><tr><th class=\"num\">time [s]</th>"
      "<th>event</th></tr></thead>\n<tbody>\n";
  for (const ReportEvent& e : d.events) {
    char t[32];
    std::snprintf(t, sizeof t, "%.3f", e.t);
    o += std::string("<tr><td class=\"num\"><a href=\"#\" class=\"seek\" data-t=\"") + number(e.t) +
         "\">" + t + "</a></td><td>" + xml_escape(e.label) + "</td></tr>\n";
  }
  return o + "</tbody>\n</table>\n";
}

std::string rows_table(const ReportTable& t) {
  std::string o = "<div class=\"rows-wrap\">\n<table class=\"rows\">\n<thead><tr>";
  for (const std::string& c : t.columns) o += "<th>" + xml_escape(c) + "</th>";
  o += "</tr></thead>\n<tbody>\n";
  for (const auto& row : t.rows) {
    o += "<tr>";
    for (const std::string& cell : row) o += "<td>" + xml_escape(cell) + "</td>";
    o += "</tr>\n";
  }
  return o + "</tbody>\n</table>\n</div>\n";
}

std::string figures_list(const ReportData& d) {
  std::string o;
  for (const ReportPlot& p : d.plots) {
    if (!p.figure) continue;
    const std::string file = "figures/" + figure_stem(p) + ".svg";
    o += "<li><a href=\"" + xml_escape(file) + "\">" + xml_escape(file) + "</a> &mdash; " +
         xml_escape(p.title) + "</li>\n";
  }
  return o.empty() ? "" : "<ul class=\"figures\">\n" + o + "</ul>\n";
}

std::string page_title(const ReportData& d) {
  if (!d.title.empty()) return d.title;
  if (d.scenario.empty()) return d.robot.empty() ? "Tendril run" : "Run on " + d.robot;
  return d.scenario + (d.robot.empty() ? "" : " on " + d.robot);
}

void write_file_atomically(const fs::path& path, const std::string& text) {
  // Same folder as the target, so the rename cannot cross file systems.
  fs::path tmp =
      path.parent_path() / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()));
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("report: cannot create " + tmp.string());
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.close();
    if (!out) {
      fs::remove(tmp, ec);
      throw std::runtime_error("report: cannot write " + tmp.string());
    }
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw std::runtime_error("report: cannot replace " + path.string() + ": " + ec.message());
  }
}

}  // namespace

const char* obstacle_kind_name(ObstacleKind kind) {
  switch (kind) {
    case ObstacleKind::kSphere:
      return "sphere";
    case ObstacleKind::kCylinder:
      return "cylinder";
    case ObstacleKind::kPlane:
      return "plane";
    case ObstacleKind::kTube:
      return "tube";
  }
  return "unknown";
}

void validate_report(const ReportData& d) {
  for (size_t i = 0; i < d.links.size(); ++i) {
    const ReportLink& l = d.links[i];
    const std::string f = idx("links", i);
    if (l.name.empty()) fail(f + ".name", "must not be empty");
    if (!(l.radius > 0.0) || !std::isfinite(l.radius))
      fail(f + ".radius", "must be positive (got " + number(l.radius) + ")");
    if (!(l.disk_radius >= 0.0) || !std::isfinite(l.disk_radius))
      fail(f + ".disk_radius", "must be zero or positive (got " + number(l.disk_radius) + ")");
    if (!(l.disk_thickness >= 0.0) || !std::isfinite(l.disk_thickness))
      fail(f + ".disk_thickness",
           "must be zero or positive (got " + number(l.disk_thickness) + ")");
  }
  if (d.frames.size() != d.time.size())
    fail("frames", std::to_string(d.frames.size()) + " frames for " +
                       std::to_string(d.time.size()) + " time stamps");
  check_times(d.time, "time");
  for (size_t i = 0; i < d.frames.size(); ++i) {
    const ReportFrame& fr = d.frames[i];
    const std::string f = idx("frames", i);
    if (fr.centrelines.size() != d.links.size())
      fail(f + ".centrelines", std::to_string(fr.centrelines.size()) + " polylines for " +
                                   std::to_string(d.links.size()) + " links");
    for (size_t k = 0; k < fr.centrelines.size(); ++k) {
      if (fr.centrelines[k].size() < 2)
        fail(idx((f + ".centrelines").c_str(), k), "needs at least 2 points");
      for (const Vec3& p : fr.centrelines[k])
        if (!finite(p)) fail(idx((f + ".centrelines").c_str(), k), "points must be finite");
    }
    if (!fr.disks.empty() && fr.disks.size() != d.links.size())
      fail(f + ".disks", std::to_string(fr.disks.size()) + " disk lists for " +
                             std::to_string(d.links.size()) + " links (or none)");
    for (size_t k = 0; k < fr.disks.size(); ++k)
      for (const Pose& X : fr.disks[k])
        if (!finite(X)) fail(idx((f + ".disks").c_str(), k), "poses must be finite");
    if (fr.target && !finite(*fr.target)) fail(f + ".target", "must be finite");
    for (size_t k = 0; k < fr.contacts.size(); ++k) {
      const ReportContact& c = fr.contacts[k];
      if (!finite(c.p_W) || (c.f_W && !finite(*c.f_W)))
        fail(idx((f + ".contacts").c_str(), k), "point and force must be finite");
    }
  }
  for (size_t i = 0; i < d.obstacles.size(); ++i) {
    const ReportObstacle& o = d.obstacles[i];
    const std::string f = idx("obstacles", i);
    if (!finite(o.p)) fail(f + ".p", "must be finite");
    if (!finite(o.axis) || !(o.axis.norm() > 1e-12)) fail(f + ".axis", "must be a non-zero vector");
    const bool round = o.kind != ObstacleKind::kPlane;
    const bool long_ = o.kind == ObstacleKind::kCylinder || o.kind == ObstacleKind::kTube;
    if (round && !(o.radius > 0.0 && std::isfinite(o.radius)))
      fail(f + ".radius", "must be positive (got " + number(o.radius) + ")");
    if (long_ && !(o.length > 0.0 && std::isfinite(o.length)))
      fail(f + ".length", "must be positive (got " + number(o.length) + ")");
    if (o.kind == ObstacleKind::kTube && !(o.thickness > 0.0 && std::isfinite(o.thickness)))
      fail(f + ".thickness", "must be positive (got " + number(o.thickness) + ")");
  }
  for (size_t i = 0; i < d.events.size(); ++i)
    if (!std::isfinite(d.events[i].t)) fail(idx("events", i) + ".t", "must be finite");
  if (d.table) {
    for (size_t i = 0; i < d.table->rows.size(); ++i) {
      if (d.table->rows[i].size() != d.table->columns.size())
        fail(idx("table.rows", i), std::to_string(d.table->rows[i].size()) + " cells for " +
                                       std::to_string(d.table->columns.size()) + " columns");
    }
  }
  std::set<std::string> stems;
  for (size_t i = 0; i < d.plots.size(); ++i) {
    const ReportPlot& p = d.plots[i];
    const std::string f = idx("plots", i);
    check_times(p.time, f + ".time");
    for (size_t k = 0; k < p.series.size(); ++k) {
      const ReportSeries& s = p.series[k];
      const std::string sf = f + "." + idx("series", k);
      if (s.name.empty()) fail(sf + ".name", "must not be empty");
      if (s.values.size() != p.time.size())
        fail(sf + ".values", std::to_string(s.values.size()) + " values for " +
                                 std::to_string(p.time.size()) + " time stamps");
    }
    if (p.figure && !stems.insert(figure_stem(p)).second)
      fail(f + ".id", "figure file name '" + figure_stem(p) + "' is used by another plot");
  }
}

std::string report_html(const ReportData& d) {
  validate_report(d);
  const std::string title = page_title(d);
  int passed = 0;
  for (const ReportCheck& c : d.checks) passed += c.ok ? 1 : 0;
  const int failed = static_cast<int>(d.checks.size()) - passed;

  std::string facts;
  auto add_fact = [&](const std::string& k, const std::string& v) {
    facts += "<span class=\"fact\"><span class=\"k\">" + xml_escape(k) + "</span> " +
             xml_escape(v) + "</span>\n";
  };
  if (!d.robot.empty()) add_fact("robot", d.robot);
  if (!d.scenario.empty()) add_fact("scenario", d.scenario);
  if (d.seed) add_fact("seed", std::to_string(*d.seed));
  for (const auto& [k, v] : d.facts) add_fact(k, v);

  std::string badge;
  if (!d.checks.empty()) {
    badge = std::string("<div class=\"badge ") + (failed == 0 ? "pass" : "fail") + "\">" +
            (failed == 0 ? "all " + std::to_string(passed) + " checks passed"
                         : std::to_string(failed) + " of " + std::to_string(d.checks.size()) +
                               " checks failed") +
            "</div>\n";
  }

  std::string o;
  o.reserve(detail::report_bundle_js().size() + 1024 * 1024);
  o += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
  o += "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
  // Nothing may be fetched: the page works from a file, offline, forever.
  o += "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; "
       "script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:\">\n";
  o += "<meta name=\"generator\" content=\"tendril\">\n";
  o += "<title>" + xml_escape(title) + " \u2014 Tendril report</title>\n";
  o += "<style>\n" + detail::report_bundle_css() + "\n</style>\n</head>\n<body>\n";
  o += "<header class=\"top\">\n<div class=\"brand\">Tendril <span>" + std::string(d.replay ? "run" : "experiment") + " report</span></div>\n";
  o += "<h1>" + xml_escape(title) + "</h1>\n<div class=\"facts\">\n" + facts + "</div>\n" + badge;
  o += std::string("</header>\n<main") + (d.replay ? "" : " class=\"summary\"") + ">\n";
  if (d.replay) {
    o += "<section class=\"card replay\" id=\"replay\">\n<h2>Replay</h2>\n"
         "<div class=\"viewer\" id=\"viewer\"><noscript><p class=\"empty\">The 3-D replay needs "
         "JavaScript.</p></noscript></div>\n<div class=\"controls\" id=\"controls\"></div>\n"
         "</section>\n";
  }
  o += "<section class=\"card results\" id=\"results\">\n<h2>Checks</h2>\n" + checks_table(d) +
       "<h2>Metrics</h2>\n" + metrics_table(d) + "</section>\n";
  o += std::string("<section class=\"card signals\" id=\"signals\">\n<h2>") + (d.replay ? "Signals" : "Plots") +
       "</h2>\n<p class=\"hint\">Drag to zoom, double-click to zoom out" +
       (d.replay ? ", click to move the replay there" : "") + ".</p>\n<div class=\"plots\" id=\"plots\"></div>\n</section>\n";
  if (d.replay || !d.events.empty()) {
    o += "<section class=\"card events-card\" id=\"events\">\n<h2>Events</h2>\n" + events_table(d) +
         "</section>\n";
  }
  if (d.table) {
    o += "<section class=\"card scenario\" id=\"table\">\n<h2>" + xml_escape(d.table->title) + "</h2>\n" +
         rows_table(*d.table);
  } else {
    o += "<section class=\"card scenario\" id=\"scenario\">\n<h2>Scenario</h2>\n"
         "<pre><code id=\"scenario-text\">" +
         xml_escape(d.scenario_yaml.empty() ? "# no scenario text" : d.scenario_yaml) + "</code></pre>\n";
  }
  const std::string figures = figures_list(d);
  if (!figures.empty()) o += "<h2>Figures</h2>\n" + figures;
  o += "</section>\n</main>\n";
  o += "<footer>Written by Tendril. This page is self-contained: it needs no network.</footer>\n";
  o += "<script type=\"application/json\" id=\"report-data\">" + script_safe_json(page_data(d)) +
       "</script>\n";
  o += "<script>\n" + detail::report_bundle_js() + "\n</script>\n</body>\n</html>\n";
  return o;
}

ReportFiles write_report(const ReportData& data, const fs::path& run_dir) {
  // Everything is rendered before anything is written: bad data leaves the folder untouched.
  const std::string html = report_html(data);
  std::vector<std::pair<fs::path, std::string>> figures;
  for (const ReportPlot& p : data.plots)
    if (p.figure)
      figures.emplace_back(run_dir / "figures" / (figure_stem(p) + ".svg"),
                           figure_svg(p, data.events));

  std::error_code ec;
  fs::create_directories(run_dir, ec);
  if (ec)
    throw std::runtime_error("report: cannot create " + run_dir.string() + ": " + ec.message());
  ReportFiles files;
  if (!figures.empty()) {
    fs::create_directories(run_dir / "figures", ec);
    if (ec)
      throw std::runtime_error("report: cannot create " + (run_dir / "figures").string() + ": " +
                               ec.message());
  }
  for (const auto& [path, text] : figures) {
    write_file_atomically(path, text);
    files.figures.push_back(path);
  }
  files.html = run_dir / "report.html";
  write_file_atomically(files.html, html);
  return files;
}

bool report_has_viewer() { return detail::report_bundle_full(); }

}  // namespace tendril::app
