// report_demo [--minimal] RUN_DIR: writes the fixture's demo report (bajo3seg, quintic,
// sphere) into RUN_DIR, for the browser test and for looking at the page by hand. --minimal
// writes a report with no frames and no plots (only a metric, a check and the scenario).
#include <exception>
#include <iostream>
#include <string>

#include "report_fixture.hpp"
#include "tendril/model/loader.hpp"

int main(int argc, char** argv) {
  const bool minimal = argc == 3 && std::string(argv[1]) == "--minimal";
  if (argc != 2 && !minimal) {
    std::cerr << "usage: report_demo [--minimal] RUN_DIR\n";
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
