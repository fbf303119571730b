// `tendril robots`: the built-in robot presets.

#include <memory>
#include <ostream>

#include "cli_util.hpp"
#include "command.hpp"
#include "tendril/model/loader.hpp"

namespace tendril::cli {
namespace {

struct RobotsOptions {
  bool json = false;
};

int run_robots(Context& ctx, const RobotsOptions& opts) {
  Json list = Json::array();
  Table table({"NAME", "PSI", "Q", "SUMMARY"});
  for (const std::string& name : model::builtin_robot_names()) {
    const model::Robot robot = model::builtin_robot(name);
    list.push_back({{"name", name}, {"summary", robot.summary()}});
    table.add_row(
        {name, std::to_string(robot.num_psi()), std::to_string(robot.num_q()), robot.summary()});
  }
  if (opts.json) {
    print_json(ctx.out(), Json{{"robots", list}});
  } else {
    table.print(ctx.out());
  }
  return 0;
}

void setup_robots(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand("robots", "List the built-in robot presets");
  auto opts = std::make_shared<RobotsOptions>();
  cmd->add_flag("--json", opts->json, "Print JSON: {\"robots\": [{\"name\", \"summary\"}, ...]}");
  ctx.on_run(cmd, [opts](Context& c) { return run_robots(c, *opts); });
}

const CommandRegistrar kRobots("robots", setup_robots);

}  // namespace
}  // namespace tendril::cli
