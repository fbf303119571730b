// report_demo RUN_DIR: writes the fixture's demo report (bajo3seg, quintic, sphere) into
// RUN_DIR, for the browser test and for looking at the page by hand.
#include <exception>
#include <iostream>

#include "report_fixture.hpp"
#include "tendril/model/loader.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: report_demo RUN_DIR\n";
    return 2;
  }
  try {
    const tendril::model::Robot robot = tendril::model::builtin_robot("bajo3seg");
    const auto files = tendril::app::write_report(tendril::testing::make_demo_report(robot), argv[1]);
    std::cout << files.html.string() << "\n";
    for (const auto& f : files.figures) std::cout << f.string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "report_demo: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
