// Tests of the run report: the page, its embedded data, the SVG figures, atomic writing.

#include "tendril/app/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "report_fixture.hpp"
#include "tendril/app/analysis_report.hpp"
#include "tendril/sensing/synthetic.hpp"
#include "tendril/kinematics/chain.hpp"
#include "tendril/model/error.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::app {
namespace {

namespace fs = std::filesystem;

const model::Robot& bajo3seg() {
  static const model::Robot robot = model::builtin_robot("bajo3seg");
  return robot;
}

const ReportData& demo() {
  static const ReportData data = testing::make_demo_report(bajo3seg());
  return data;
}

// A fresh, empty folder for one test.
fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("tendril-report-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  return dir;
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::vector<fs::path> leftovers(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path());
  return out;
}

nlohmann::json page_json(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"report-data\">";
  const size_t a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const size_t b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

// A small valid report to mutate.
ReportData small_report() {
  ReportData d;
  d.robot = "r";
  d.links = {{"seg1", 0.001, 0.003, 0.001}};
  for (int i = 0; i < 3; ++i) {
    d.time.push_back(0.1 * i);
    ReportFrame f;
    f.centrelines = {{Vec3(0, 0, 0), Vec3(0.001 * i, 0, 0.05)}};
    d.frames.push_back(f);
  }
  ReportPlot p;
  p.title = "Signal";
  p.time = {0.0, 0.1, 0.2};
  p.series = {{"a", "m", {1.0, 2.0, 3.0}}};
  d.plots.push_back(p);
  return d;
}

// Numbers of the <text> elements inside the <g class="NAME"> group of an SVG.
std::vector<double> group_numbers(const std::string& svg, const std::string& name) {
  const size_t a = svg.find("class=\"" + name + "\"");
  const size_t b = svg.find("</g>", a);
  const std::string g = svg.substr(a, b - a);
  // Plain string scanning: std::regex recurses per character and overflows the stack on long
  // SVG text under AddressSanitizer.
  std::vector<double> out;
  for (size_t e = g.find("</text>"); e != std::string::npos; e = g.find("</text>", e + 1)) {
    const size_t open = g.rfind('>', e);
    const std::string t = g.substr(open + 1, e - open - 1);
    if (!t.empty() && t.find_first_not_of("-0123456789.") == std::string::npos) out.push_back(std::stod(t));
  }
  return out;
}

// Path data "M x y L x y ..." of every series, as lists of (x, y) and the count of moves.
struct PathPoints {
  std::vector<std::pair<double, double>> xy;
  int moves = 0;
};
std::vector<PathPoints> series_paths(const std::string& svg) {
  std::vector<PathPoints> out;
  const std::string tag = "<path class=\"series\"";
  for (size_t at = svg.find(tag); at != std::string::npos; at = svg.find(tag, at + 1)) {
    const size_t end = svg.find('>', at);
    const size_t d0 = svg.find(" d=\"", at);
    if (d0 == std::string::npos || d0 > end) continue;
    const size_t d1 = svg.find('"', d0 + 4);
    const std::string data = svg.substr(d0 + 4, d1 - d0 - 4);
    PathPoints pp;
    std::string d;
    for (char c : data)
      d += (c == 'M' || c == 'L') ? std::string(" ") + c + " " : std::string(1, c);
    std::istringstream in(d);
    std::string cmd;
    double x, y;
    while (in >> cmd >> x >> y) {
      if (cmd == "M") ++pp.moves;
      pp.xy.emplace_back(x, y);
    }
    out.push_back(pp);
  }
  return out;
}

double attr(const std::string& svg, const std::string& element_start, const std::string& name) {
  const size_t a = svg.find(element_start);
  const size_t b = svg.find(name + "=\"", a);
  return std::stod(svg.substr(b + name.size() + 2));
}

TEST(DemoReport, Segment2StrikesTheSphereLateAndTheTipEndsWhereTheKinematicsSay) {
  const ReportData& d = demo();
  ASSERT_EQ(d.frames.size(), d.time.size());
  const double onset = d.metrics.at("contact.onset.seg2");
  EXPECT_GT(onset, 2.0);
  EXPECT_LT(onset, 5.0);
  bool seg2_in_contact_at_end = false;
  for (const ReportContact& c : d.frames.back().contacts)
    seg2_in_contact_at_end |= !c.estimated && c.label.rfind("seg2", 0) == 0;
  EXPECT_TRUE(seg2_in_contact_at_end);
  kinematics::Workspace ws(bajo3seg());
  const Pose X =
      kinematics::forward_kinematics(bajo3seg(), ws, testing::demo_psi(bajo3seg(), 5.0, 5.0));
  EXPECT_LT((d.frames.back().centrelines.back().back() - X.p).norm(), 1e-12);
}

TEST(ReportWriter, WritesThePageAndOneFigurePerPlotWithNoTemporaryFilesLeft) {
  const fs::path dir = scratch("write");
  const ReportFiles files = write_report(demo(), dir);
  EXPECT_EQ(files.html, dir / "report.html");
  ASSERT_EQ(files.figures.size(), demo().plots.size());
  for (const fs::path& f : files.figures) {
    EXPECT_EQ(f.parent_path(), dir / "figures");
    const std::string svg = read(f);
    EXPECT_EQ(svg.rfind("<?xml", 0), 0u) << f;
    EXPECT_NE(svg.find("</svg>"), std::string::npos) << f;
  }
  EXPECT_TRUE(fs::exists(dir / "figures" / "tip-position.svg"));
  EXPECT_TRUE(leftovers(dir).empty());
  const std::string html = read(files.html);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.substr(html.size() - 8), "</html>\n");
  // Self-contained: no element loads anything from elsewhere.
  EXPECT_EQ(count(html, "<script src"), 0u);
  EXPECT_EQ(count(html, "<link "), 0u);
  EXPECT_NE(html.find("default-src 'none'"), std::string::npos);
  if (report_has_viewer()) {
    EXPECT_NE(html.find("WebGL"), std::string::npos) << "three.js is not in the page";
    EXPECT_NE(html.find("u-legend"), std::string::npos) << "uPlot is not in the page";
  }
  fs::remove_all(dir);
}

TEST(ReportPage, ScriptEndTagsInTheDataCannotCloseTheDataElement) {
  ReportData d = small_report();
  d.events = {{0.1, "</script><script>alert(1)</script>"}};
  d.plots[0].series[0].name = "</SCRIPT>";
  d.scenario_yaml = "name: x # </script>\n";
  const std::string html = report_html(d);
  // Exactly the data element and the bundle element end; the page's text is escaped.
  EXPECT_EQ(count(html, "</script"), 2u);
  EXPECT_EQ(count(html, "</SCRIPT"), 0u);
  EXPECT_NE(html.find("&lt;/script&gt;"), std::string::npos);
  const nlohmann::json j = page_json(html);
  EXPECT_EQ(j["events"][0]["label"], "</script><script>alert(1)</script>");
  EXPECT_EQ(j["plots"][0]["series"][0]["name"], "</SCRIPT>");
}

TEST(ReportPage, EmbeddedDataCarriesTheShapesTargetsAndSignals) {
  const ReportData& d = demo();
  const nlohmann::json j = page_json(report_html(d));
  ASSERT_EQ(j["frames"].size(), d.frames.size());
  ASSERT_EQ(j["time"].size(), d.time.size());
  ASSERT_EQ(j["links"].size(), 3u);
  EXPECT_EQ(j["links"][1]["name"], "seg2");
  for (size_t i : {size_t{0}, d.frames.size() / 2, d.frames.size() - 1}) {
    const ReportFrame& f = d.frames[i];
    const auto& jf = j["frames"][i];
    for (size_t k = 0; k < f.centrelines.size(); ++k) {
      const auto& flat = jf["centrelines"][k];
      ASSERT_EQ(flat.size(), 3 * f.centrelines[k].size());
      const Vec3 last = f.centrelines[k].back();
      const size_t n = flat.size();
      // Single precision in the page: 1e-7 relative, well under a micrometre here.
      const Vec3 got(flat[n - 3].get<double>(), flat[n - 2].get<double>(),
                     flat[n - 1].get<double>());
      EXPECT_LT((got - last).norm(), 1e-7) << "frame " << i << " link " << k;
    }
    // The target pose: position and a unit quaternion that rotates x onto R's first column.
    const auto& t = jf["target"];
    ASSERT_EQ(t.size(), 7u);
    const Eigen::Quaterniond q(t[6].get<double>(), t[3].get<double>(), t[4].get<double>(),
                               t[5].get<double>());
    EXPECT_NEAR(q.norm(), 1.0, 1e-6);
    EXPECT_LT((q.toRotationMatrix().col(0) - f.target->R.col(0)).norm(), 1e-6);
    EXPECT_LT(
        (Vec3(t[0].get<double>(), t[1].get<double>(), t[2].get<double>()) - f.target->p).norm(),
        1e-7);
  }
  ASSERT_EQ(j["plots"].size(), d.plots.size());
  for (size_t p = 0; p < d.plots.size(); ++p) {
    ASSERT_EQ(j["plots"][p]["series"].size(), d.plots[p].series.size());
    for (size_t k = 0; k < d.plots[p].series.size(); ++k) {
      EXPECT_EQ(j["plots"][p]["series"][k]["unit"], d.plots[p].series[k].unit);
      EXPECT_EQ(j["plots"][p]["series"][k]["values"].size(), d.plots[p].time.size());
    }
  }
  EXPECT_EQ(j["obstacles"][0]["kind"], "sphere");
  EXPECT_EQ(j["obstacles"][1]["kind"], "tube");
}

TEST(ReportPage, NonFiniteSamplesBecomeGapsNotNumbers) {
  ReportData d = small_report();
  d.plots[0].series[0].values[1] = std::numeric_limits<double>::quiet_NaN();
  const nlohmann::json j = page_json(report_html(d));
  EXPECT_TRUE(j["plots"][0]["series"][0]["values"][1].is_null());
  EXPECT_EQ(j["plots"][0]["series"][0]["values"][2], 3.0);
}

TEST(ReportPage, ChecksAndMetricsAreInTheStaticTable) {
  ReportData d = small_report();
  d.metrics["tip.rms_error"] = 1.25e-3;
  d.checks = {{"tip.rms_error < 1 mm", false, 1.25e-3, 1e-3}, {"ran", true, 1, 1}};
  const std::string html = report_html(d);
  EXPECT_NE(html.find("<code>tip.rms_error</code></td><td class=\"num\">0.00125</td>"),
            std::string::npos);
  EXPECT_NE(html.find("1 of 2 checks failed"), std::string::npos);
  EXPECT_NE(html.find("<tr class=\"fail\"><td><code>tip.rms_error &lt; 1 mm</code>"),
            std::string::npos);
}

TEST(ReportPage, ASummaryPageHasNoReplayAndShowsItsTable) {
  ReportData d = small_report();
  d.replay = false;
  d.table = ReportTable{"Rows (rows.csv)", {"kind", "value"}, {{"free", "0.5"}, {"a<b", ""}}};
  const std::string html = report_html(d);
  EXPECT_EQ(html.find("id=\"replay\""), std::string::npos);
  EXPECT_EQ(html.find("id=\"scenario-text\""), std::string::npos) << "the table replaces the scenario text";
  EXPECT_NE(html.find("<main class=\"summary\">"), std::string::npos);
  EXPECT_NE(html.find("<h2>Rows (rows.csv)</h2>"), std::string::npos);
  EXPECT_NE(html.find("<tr><td>a&lt;b</td><td></td></tr>"), std::string::npos);
  EXPECT_NE(html.find("\"replay\":false"), std::string::npos) << "the page's script knows";
  // A run's page keeps its replay, and its events panel even when empty.
  d.replay = true;
  d.events.clear();
  const std::string run = report_html(d);
  EXPECT_NE(run.find("id=\"replay\""), std::string::npos);
  EXPECT_NE(run.find("id=\"events\""), std::string::npos);
}

TEST(AnalysisReport, ReplaysTheLogAndDrawsTheEstimateFromTheInstantItWasLocated) {
  const model::Robot robot = model::builtin_robot("bajo3seg");
  VecX a, b;
  sensing::chapter4_trajectory(a, b);
  const double L = robot.stage(robot.segment_stages()[1]).segment.length;
  const sensing::SyntheticContact contact{1, 2.4, 3.0 * L / 7.0};
  const sensing::SyntheticRun run = sensing::synthetic_run(robot, a, b, 5.0, 125.0, {&contact, 1}, nullptr);
  sensing::CollisionLog log;
  log.source = "synthetic";
  log.t = run.t;
  log.psi = run.psi;
  log.rate_hz = 125.0;
  for (size_t i = 0; i < run.t.size(); ++i) {
    log.base.push_back(run.base[i][0]);
    log.end.push_back(run.end[i]);
  }
  const sensing::CollisionAnalysis an = sensing::analyze_collision_log(robot, log, {});
  const sensing::SegmentCollision& c = an.segments[1].collision;
  ASSERT_TRUE(c.collision && c.located && c.estimate.valid);
  const ReportData d = collision_analysis_report(robot, log, an, 25.0);
  validate_report(d);
  // 25 frames per second of log time, from the first row to the last.
  EXPECT_EQ(d.time.front(), log.t.front());
  EXPECT_EQ(d.time.back(), log.t.back());
  EXPECT_NEAR(static_cast<double>(d.frames.size()), (log.t.back() - log.t.front()) * 25.0 + 1.0, 2.0);
  double located_at = -1.0;
  for (const sensing::CollisionEvent& e : an.events)
    if (e.kind == sensing::CollisionEventKind::kContactLocated && e.segment == 1) located_at = e.t;
  ASSERT_GT(located_at, 0.0);
  for (size_t f = 0; f < d.frames.size(); ++f) {
    EXPECT_EQ(d.frames[f].contacts.size(), d.time[f] >= located_at ? 1u : 0u) << d.time[f];
  }
  // The estimate sits on segment 2's centreline, between its base and end disks.
  const ReportFrame& last = d.frames.back();
  const Vec3 p = last.contacts.at(0).p_W;
  double nearest = 1.0;
  for (const Vec3& q : last.centrelines[1]) nearest = std::min(nearest, (q - p).norm());
  EXPECT_LT(nearest, L / 20.0);
  // One SMD plot per segment (no load cells: no JFD), the threshold 1 beside the ratio.
  ASSERT_EQ(d.plots.size(), 3u);
  EXPECT_EQ(d.plots[1].id, "smd-seg2");
  EXPECT_EQ(d.metrics.at("collision.detected.seg2"), 1.0);
  EXPECT_EQ(d.metrics.at("contact.sigma_est_m.seg2"), c.estimate.sigma);
  ASSERT_TRUE(d.table.has_value());
  EXPECT_EQ(d.table->rows.size(), 3u);
  EXPECT_THROW(collision_analysis_report(robot, log, an, 0.0), InputError);
}

TEST(ReportValidation, RejectsInconsistentDataNamingTheField) {
  struct Case {
    const char* field;
    std::function<void(ReportData&)> spoil;
  };
  const std::vector<Case> cases = {
      {"frames: 2 frames for 3 time stamps", [](ReportData& d) { d.frames.pop_back(); }},
      {"table.rows[1]: 1 cells for 2 columns",
       [](ReportData& d) { d.table = ReportTable{"rows", {"a", "b"}, {{"1", "2"}, {"3"}}}; }},
      {"time[2]: time stamps must not decrease", [](ReportData& d) { d.time[2] = 0.05; }},
      {"time[1]: must be finite", [](ReportData& d) { d.time[1] = NAN; }},
      {"frames[1].centrelines: 2 polylines for 1 links",
       [](ReportData& d) { d.frames[1].centrelines.push_back(d.frames[1].centrelines[0]); }},
      {"frames[0].centrelines[0]: needs at least 2 points",
       [](ReportData& d) { d.frames[0].centrelines[0].pop_back(); }},
      {"frames[2].centrelines[0]: points must be finite",
       [](ReportData& d) { d.frames[2].centrelines[0][1].x() = INFINITY; }},
      {"frames[0].disks: 2 disk lists for 1 links",
       [](ReportData& d) {
         d.frames[0].disks = {{Pose{}}, {Pose{}}};
       }},
      {"frames[1].target: must be finite",
       [](ReportData& d) {
         Pose X;
         X.p.y() = NAN;
         d.frames[1].target = X;
       }},
      {"links[0].radius: must be positive", [](ReportData& d) { d.links[0].radius = -0.001; }},
      {"links[0].name: must not be empty", [](ReportData& d) { d.links[0].name.clear(); }},
      {"obstacles[0].axis: must be a non-zero vector",
       [](ReportData& d) {
         d.obstacles.push_back({ObstacleKind::kPlane, "p", Vec3::Zero(), Vec3::Zero()});
       }},
      {"obstacles[0].radius: must be positive",
       [](ReportData& d) {
         d.obstacles.push_back({ObstacleKind::kSphere, "s", Vec3::Zero()});
       }},
      {"obstacles[0].length: must be positive",
       [](ReportData& d) {
         d.obstacles.push_back(
             {ObstacleKind::kCylinder, "c", Vec3::Zero(), Vec3::UnitZ(), 0.01, 0.0});
       }},
      {"obstacles[0].thickness: must be positive",
       [](ReportData& d) {
         d.obstacles.push_back(
             {ObstacleKind::kTube, "t", Vec3::Zero(), Vec3::UnitZ(), 0.01, 0.02, 0.0});
       }},
      {"events[0].t: must be finite",
       [](ReportData& d) {
         d.events.push_back({NAN, "x"});
       }},
      {"plots[0].series[0].values: 2 values for 3 time stamps",
       [](ReportData& d) { d.plots[0].series[0].values.pop_back(); }},
      {"plots[0].series[0].name: must not be empty",
       [](ReportData& d) { d.plots[0].series[0].name.clear(); }},
      {"plots[0].time[1]: time stamps must not decrease",
       [](ReportData& d) { d.plots[0].time[1] = -1; }},
      {"plots[1].id: figure file name 'signal' is used by another plot",
       [](ReportData& d) { d.plots.push_back(d.plots[0]); }},
  };
  EXPECT_NO_THROW(validate_report(small_report()));
  for (const Case& c : cases) {
    ReportData d = small_report();
    c.spoil(d);
    try {
      validate_report(d);
      ADD_FAILURE() << "accepted: " << c.field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("report: ") + c.field), std::string::npos)
          << "expected '" << c.field << "' in: " << e.what();
    }
  }
}

TEST(ReportWriter, InvalidDataWritesNothing) {
  const fs::path dir = scratch("invalid");
  ReportData d = small_report();
  d.frames.pop_back();
  EXPECT_THROW(write_report(d, dir), InputError);
  EXPECT_FALSE(fs::exists(dir));
}

TEST(ReportWriter, AFailedRenameLeavesNoPartialFile) {
  const fs::path dir = scratch("rename");
  // report.html cannot be replaced: a non-empty folder of that name is in the way.
  fs::create_directories(dir / "report.html");
  { std::ofstream(dir / "report.html" / "keep") << "x"; }
  EXPECT_THROW(write_report(small_report(), dir), std::runtime_error);
  EXPECT_TRUE(leftovers(dir).empty());
  EXPECT_TRUE(fs::is_directory(dir / "report.html"));
  // The figures written before it are whole files.
  EXPECT_NE(read(dir / "figures" / "signal.svg").find("</svg>"), std::string::npos);
  fs::remove_all(dir);
}

TEST(ReportWriter, AFiguresFolderThatCannotBeMadeStopsBeforeThePage) {
  const fs::path dir = scratch("figures");
  fs::create_directories(dir);
  { std::ofstream(dir / "figures") << "a file, not a folder"; }
  EXPECT_THROW(write_report(small_report(), dir), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir / "report.html"));
  EXPECT_TRUE(leftovers(dir).empty());
  fs::remove_all(dir);
}

TEST(ReportFigure, AxesCoverTheDataAndEverySeriesIsDrawnWithItsLegend) {
  const ReportPlot& plot = demo().plots[0];  // bending angles, rad
  const std::string svg = figure_svg(plot, demo().events);
  const std::vector<double> yt = group_numbers(svg, "y-ticks");
  const std::vector<double> xt = group_numbers(svg, "x-ticks");
  ASSERT_GE(yt.size(), 3u);
  ASSERT_GE(xt.size(), 3u);
  double lo = 1e300, hi = -1e300;
  for (const ReportSeries& s : plot.series)
    for (double v : s.values) lo = std::min(lo, v), hi = std::max(hi, v);
  EXPECT_LE(yt.front(), lo);
  EXPECT_GE(yt.back(), hi);
  EXPECT_LE(xt.front(), plot.time.front());
  EXPECT_GE(xt.back(), plot.time.back() - (xt[1] - xt[0]));
  for (size_t i = 1; i < yt.size(); ++i) EXPECT_NEAR(yt[i] - yt[i - 1], yt[1] - yt[0], 1e-9);
  EXPECT_EQ(series_paths(svg).size(), plot.series.size());
  for (const ReportSeries& s : plot.series)
    EXPECT_NE(svg.find(">" + s.name + "</text>"), std::string::npos) << s.name;
  EXPECT_NE(svg.find(">angle [rad]</text>"), std::string::npos);
  EXPECT_NE(svg.find(">time [s]</text>"), std::string::npos);
  EXPECT_NE(svg.find(">contact seg2</text>"), std::string::npos);
}

TEST(ReportFigure, LongSeriesAreReducedButKeepTheirExtremes) {
  ReportPlot p;
  p.title = "spike";
  const int n = 20000;
  for (int i = 0; i < n; ++i) p.time.push_back(i * 1e-3);
  ReportSeries s{"s", "N", {}};
  for (int i = 0; i < n; ++i) s.values.push_back(i == 12345 ? 5.0 : std::sin(i * 1e-3) - 1.0);
  p.series.push_back(s);
  const std::string svg = figure_svg(p, {});
  const std::vector<PathPoints> paths = series_paths(svg);
  ASSERT_EQ(paths.size(), 1u);
  const double clip_top = attr(svg, "<clipPath", "y");
  const double clip_h = attr(svg, "<clipPath", "height");
  double y_min = 1e300, y_max = -1e300;
  for (const auto& [x, y] : paths[0].xy) y_min = std::min(y_min, y), y_max = std::max(y_max, y);
  // The single-sample spike at 5 N reaches the top of the axis (5 is a tick), the minimum at
  // -2 N the bottom (the y range is [-2, 5] on whole ticks).
  EXPECT_NEAR(y_min, clip_top, 0.11);
  EXPECT_NEAR(y_max, clip_top + clip_h, 0.11);
  EXPECT_LT(paths[0].xy.size(), static_cast<size_t>(n) / 4);
}

TEST(ReportFigure, GapsBreakTheLine) {
  ReportPlot p = small_report().plots[0];
  p.time = {0, 1, 2, 3, 4};
  p.series[0].values = {0, 1, NAN, 3, 4};
  const std::vector<PathPoints> paths = series_paths(figure_svg(p, {}));
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(paths[0].moves, 2);
  EXPECT_EQ(paths[0].xy.size(), 4u);
}

TEST(ReportFigure, ASampleBetweenGapsIsDrawnAsADot) {
  // A lone move-to draws nothing; the isolated sample becomes a zero-length segment, which
  // the round line caps show as a dot (a detection rate with one filled force bin, say).
  ReportPlot p = small_report().plots[0];
  p.time = {0, 1, 2, 3, 4};
  p.series[0].values = {0, 1, NAN, 3, NAN};
  const std::vector<PathPoints> paths = series_paths(figure_svg(p, {}));
  ASSERT_EQ(paths.size(), 1u);
  EXPECT_EQ(paths[0].moves, 2);
  ASSERT_EQ(paths[0].xy.size(), 4u);  // 0, 1, then 3 twice
  EXPECT_EQ(paths[0].xy[2], paths[0].xy[3]);
  EXPECT_NE(paths[0].xy[1], paths[0].xy[2]);
}

TEST(ReportFigure, MillimetreValuesReadInMillimetres) {
  ReportPlot p = small_report().plots[0];
  p.y_label = "length change";
  p.series[0].values = {-0.002, 0.0005, 0.003};
  const std::string svg = figure_svg(p, {});
  EXPECT_NE(svg.find(">length change [mm]</text>"), std::string::npos);
  const std::vector<double> yt = group_numbers(svg, "y-ticks");
  EXPECT_LE(yt.front(), -2.0);
  EXPECT_GE(yt.back(), 3.0);
}

TEST(ReportFigure, FileStemsAreFileSafe) {
  ReportPlot p;
  p.title = "Tip position [m] / seg2";
  EXPECT_EQ(figure_stem(p), "tip-position-m-seg2");
  p.id = "../../etc/passwd";
  EXPECT_EQ(figure_stem(p), "etc-passwd");
  p.id = "";
  p.title = "\u03b8";
  EXPECT_EQ(figure_stem(p), "plot");
}

}  // namespace
}  // namespace tendril::app
