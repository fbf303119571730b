// report_demo [--minimal | --summary] RUN_DIR: writes the fixture's demo report (bajo3seg,
// quintic, sphere) into RUN_DIR, for the browser test and for looking at the page by hand.
// --minimal writes a report with no frames and no plots (only a metric, a check and the
// scenario); --summary an experiment's page (no replay, two plots with their own x, a table).
#include <algorithm>
#include <exception>
#include <iostream>
#include <string>

#include "report_fixture.hpp"
#include "tendril/model/loader.hpp"

int main(int argc, char** argv) {
  const bool minimal = argc == 3 && std::string(argv[1]) == "--minimal";
  const bool summary = argc == 3 && std::string(argv[1]) == "--summary";
  if (argc != 2 && !minimal && !summary) {
    std::cerr << "usage: report_demo [--minimal | --summary] RUN_DIR\n";
    return 2;
  }
  try {
    tendril::app::ReportData data;
    if (minimal) {
      data.scenario = "empty";
      data.robot = "bajo3seg";
      data.metrics["run.ticks"] = 0;
      data.checks.push_back({"run.ticks >= 0", true, 0, 0});
      data.scenario_yaml = "name: empty\n";
    } else if (summary) {
      data.title = "Experiment demo";
      data.scenario = "demo";
      data.replay = false;
      data.metrics["rate"] = 0.75;
      data.checks.push_back({"rate >= 0.5", true, 0.75, 0.5});
      tendril::app::ReportPlot share;
      share.id = "share";
      share.title = "Share within a latency";
      share.x_label = "latency [s]";
      share.y_label = "share";
      tendril::app::ReportPlot rank = share;
      rank.id = "rank";
      rank.title = "Sorted values";
      rank.x_label = "trial";
      for (int i = 0; i <= 20; ++i) {
        share.time.push_back(0.05 * i);
        rank.time.push_back(i);
      }
      share.series = {{"a", "", {}}, {"b", "", {}}};
      rank.series = {{"value", "", {}}};
      for (int i = 0; i <= 20; ++i) {
        share.series[0].values.push_back(std::min(1.0, 0.08 * i));
        share.series[1].values.push_back(std::min(0.75, 0.05 * i));
        rank.series[0].values.push_back(0.4 + 0.02 * i);
      }
      data.plots = {share, rank};
      data.table = tendril::app::ReportTable{"Rows (rows.csv)", {"kind", "trial", "value"}, {}};
      for (int i = 0; i < 40; ++i) data.table->rows.push_back({i % 2 ? "b" : "a", std::to_string(i), "<0.5>"});
    } else {
      data = tendril::testing::make_demo_report(tendril::model::builtin_robot("bajo3seg"));
    }
    const auto files = tendril::app::write_report(data, argv[argc - 1]);
    std::cout << files.html.string() << "\n";
    for (const auto& f : files.figures) std::cout << f.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "report_demo: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
