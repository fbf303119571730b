#pragma once
// The run report: a self-contained report.html (3-D replay, interactive plots, metrics,
// checks, scenario) and static SVG figures of the plots, written into a run folder.
//
// Usage (the runner fills the data while it records, then writes once at the end):
//   ReportData data;
//   data.robot = robot.name();
//   data.links.push_back({"seg1", 0.0025, 0.004, 0.001});
//   for each replay frame: data.time.push_back(t); data.frames.push_back(frame);
//   data.plots.push_back(plot);  data.metrics["tip.rms_error"] = 1.2e-3;
//   const ReportFiles files = write_report(data, run_dir);
//
// The page needs no network and no server: the JavaScript and CSS bundle (three.js, uPlot)
// is compiled into the library, the data goes into the page as JSON. See docs/reports.md.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tendril/math/types.hpp"

namespace tendril::app {

/// One drawn body of the robot: a polyline of the centreline, drawn as a tube with disks.
struct ReportLink {
  std::string name;             ///< e.g. "seg1"; shown in the legend
  double radius = 0.0;          ///< tube radius [m] (> 0)
  double disk_radius = 0.0;     ///< disk radius [m]; 0 draws no disks
  double disk_thickness = 0.0;  ///< disk thickness [m]
};

/// A contact point at one replay frame, in the world frame W.
struct ReportContact {
  Vec3 p_W = Vec3::Zero();  ///< contact point [m]
  std::string label;        ///< e.g. "seg2 (plant)", "seg2 (estimated)"
  std::optional<Vec3> f_W;  ///< contact force on the robot [N], drawn as an arrow
  bool estimated = false;   ///< an estimate (drawn hollow) rather than the plant's contact
};

/// The robot at one replay time stamp.
struct ReportFrame {
  /// Per link (same order as ReportData::links): centreline points in W [m], >= 2 each.
  std::vector<std::vector<Vec3>> centrelines;
  /// Per link: disk frames X_WD (disk normal = local z); empty: no disks for this frame.
  std::vector<std::vector<Pose>> disks;
  std::optional<Pose> target;           ///< master target pose X_WT, if there is a master
  std::vector<ReportContact> contacts;  ///< contacts active at this time stamp
};

enum class ObstacleKind { kSphere, kCylinder, kPlane, kTube };

/// "sphere", "cylinder", "plane", "tube" (the names used in the page and in scenarios).
const char* obstacle_kind_name(ObstacleKind kind);

/// An obstacle in W. Meaning of the fields by kind:
///   sphere:   p = centre, radius
///   cylinder: p = centre of the base disk, axis = unit axis, radius, length
///   plane:    p = a point of the plane, axis = unit normal (the free side)
///   tube:     p = centre of the entry, axis = unit axis, radius = inner radius, length,
///             thickness = wall thickness (an access tube the robot passes through)
struct ReportObstacle {
  ObstacleKind kind = ObstacleKind::kSphere;
  std::string name;
  Vec3 p = Vec3::Zero();      ///< [m]
  Vec3 axis = Vec3::UnitZ();  ///< unit vector
  double radius = 0.0;        ///< [m]
  double length = 0.0;        ///< [m]
  double thickness = 0.0;     ///< [m]
};

/// Something that happened at a time: shown on the replay timeline, the plots and the figures.
struct ReportEvent {
  double t = 0.0;     ///< [s]
  std::string label;  ///< e.g. "contact seg2", "collision detected seg2"
};

/// A recorded signal: one value per time stamp of its plot (NaN: no value, a gap).
struct ReportSeries {
  std::string name;  ///< e.g. "seg2.theta"
  std::string unit;  ///< SI unit, e.g. "rad", "m", "N"
  std::vector<double> values;
};

/// One plot: signals sharing a time base and, normally, a unit.
struct ReportPlot {
  std::string id;            ///< file name of its figure (figures/<id>.svg); empty: from title
  std::string title;         ///< e.g. "Configuration of segment 2"
  std::string y_label;       ///< quantity on the y axis, e.g. "angle"; the unit is added
  std::vector<double> time;  ///< [s], non-decreasing
  std::vector<ReportSeries> series;
  bool figure = true;  ///< also write a static SVG figure of this plot
  /// Label of the x axis; empty: "time [s]" (a Bode plot puts frequencies in `time` and says
  /// so here).
  std::string x_label;
};

/// A check of summary.json: name, whether it passed, the value and its limit.
struct ReportCheck {
  std::string name;
  bool ok = false;
  double value = 0.0;
  double limit = 0.0;
};

/// A table of results shown where a run's scenario text goes (an experiment's rows): the
/// cells as they read, one per column ("" for none).
struct ReportTable {
  std::string title;  ///< e.g. "Rows (rows.csv)"
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;
};

/// Everything a report shows. The runner fills it; write_report validates it.
struct ReportData {
  std::string title;                  ///< page title; empty: "<scenario> on <robot>"
  std::string scenario;               ///< scenario name
  std::string robot;                  ///< robot name
  std::optional<std::uint64_t> seed;  ///< the run's seed, if it has one
  /// Further facts shown under the title, in order (e.g. {"duration", "5 s"}).
  std::vector<std::pair<std::string, std::string>> facts;

  std::vector<ReportLink> links;
  std::vector<double> time;         ///< replay time stamps [s], non-decreasing
  std::vector<ReportFrame> frames;  ///< one per time stamp
  std::vector<ReportObstacle> obstacles;
  std::vector<ReportEvent> events;

  std::vector<ReportPlot> plots;
  std::map<std::string, double> metrics;  ///< dotted name -> value (SI)
  std::vector<ReportCheck> checks;
  std::string scenario_yaml;  ///< the resolved scenario, shown verbatim
  /// false: a summary page (an experiment's) without the 3-D replay and, when there are none,
  /// the events; the plots come first.
  bool replay = true;
  std::optional<ReportTable> table;  ///< shown instead of scenario_yaml when set
};

/// What write_report wrote, as absolute or run_dir-relative paths as given.
struct ReportFiles {
  std::filesystem::path html;                  ///< run_dir/report.html
  std::vector<std::filesystem::path> figures;  ///< run_dir/figures/<id>.svg, in plot order
};

/// Throws InputError naming the field (e.g. "report: frames[3].centrelines: 2 polylines for
/// 3 links") if data is inconsistent: sizes that disagree, non-finite geometry, decreasing
/// time stamps, non-positive radii, a zero axis, duplicate figure ids.
void validate_report(const ReportData& data);

/// The complete report.html text for data (validated first).
std::string report_html(const ReportData& data);

/// Options of the static figures.
struct FigureOptions {
  int width = 720;     ///< [px]
  int height = 400;    ///< [px]
  int font_size = 13;  ///< [px]
};

/// A static SVG line plot of one plot: axes with ticks, axis labels with units, a legend, and
/// the events as dashed vertical lines. Long series are reduced to their per-pixel min/max.
std::string figure_svg(const ReportPlot& plot, const std::vector<ReportEvent>& events,
                       const FigureOptions& options = {});

/// File stem of a plot's figure: its id, else its title, in lower-case letters, digits, "_" and
/// "-" only ("Tip position" -> "tip-position").
std::string figure_stem(const ReportPlot& plot);

/// Writes run_dir/figures/<id>.svg for every plot with figure = true, then run_dir/report.html.
/// Each file is written to a temporary file in the same folder and renamed into place, so a
/// reader never sees half a file and a failed write leaves none behind. Creates run_dir if
/// needed. Throws InputError for invalid data (nothing written) and std::runtime_error naming
/// the path when the file system refuses.
ReportFiles write_report(const ReportData& data, const std::filesystem::path& run_dir);

/// True when the page bundle contains the 3-D replay and plots (node was available at build
/// time); false when the build fell back to the tables-only page.
bool report_has_viewer();

}  // namespace tendril::app
