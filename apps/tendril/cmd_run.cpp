// `tendril run [SCENARIO]` and `tendril scenarios`: run a scenario against the plant and write
// its run folder; list the built-in scenarios.

#include <cstdio>
#include <iomanip>
#include <memory>
#include <ostream>
#include <sstream>

#include "cli_util.hpp"
#include "command.hpp"
#include "tendril/app/runner.hpp"
#include "tendril/app/scenario.hpp"

namespace tendril::cli {
namespace {

struct RunCmdOptions {
  std::string scenario;
  std::string out;
  std::vector<std::string> set;
  long long seed = -1;
  bool quiet = false;
  bool strict = false;
  bool json = false;
  bool real_time = false;
  bool no_report = false;
};

int run_run(Context& ctx, const RunCmdOptions& o) {
  std::vector<std::string> overrides = o.set;
  if (o.seed >= 0) overrides.push_back("seed=" + std::to_string(o.seed));
  const std::string name = o.scenario.empty() ? app::default_scenario_name() : o.scenario;
  const app::Scenario sc = app::resolve_scenario(name, overrides);
  app::RunOptions ro;
  ro.out_dir = o.out;
  ro.quiet = o.quiet || o.json;
  ro.real_time = o.real_time;
  ro.write_report = !o.no_report;
  const app::RunResult r = app::run_scenario(sc, ro);
  if (o.json) {
    ctx.out() << app::summary_json(r);
  } else {
    ctx.out() << "scenario " << r.scenario << " (seed " << r.seed << "): " << format_number(r.simulated_time_s)
              << " s simulated in " << format_number(r.wall_time_s) << " s ("
              << format_number(r.simulated_time_s / std::max(r.wall_time_s, 1e-9)) << "x real time)\n";
    print_metrics_and_checks(ctx.out(), r.metrics, r.checks);
    for (const std::string& e : r.events) ctx.out() << "event: " << e << "\n";
    if (o.real_time) {
      ctx.out() << "real time: " << r.overruns << " overruns, period jitter " << format_number(r.period_jitter_s * 1e6)
                << " us RMS\n";
    }
    ctx.out() << "run folder: " << r.dir.string() << "\n";
    if (!o.no_report) ctx.out() << "report: " << (r.dir / "report.html").string() << "\n";
  }
  return o.strict && !r.all_checks_ok() ? 3 : 0;
}

void setup_run(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand("run", "Run a scenario against the simulated robot and write a run folder");
  auto o = std::make_shared<RunCmdOptions>();
  cmd->add_option("SCENARIO", o->scenario, "Built-in scenario name (see `tendril scenarios`) or a scenario file; default: the default scenario");
  cmd->add_option("--out", o->out, "Run folder (default runs/<scenario>-<time>)");
  cmd->add_option("--seed", o->seed, "Seed of every random source (overrides the scenario's)");
  cmd->add_option("--set", o->set, "Override a scenario field: key.path=value (repeatable)");
  cmd->add_flag("--quiet", o->quiet, "No progress bar");
  cmd->add_flag("--strict", o->strict, "Exit with status 3 when a check fails");
  cmd->add_flag("--json", o->json, "Print summary.json on standard output");
  cmd->add_flag("--realtime", o->real_time, "Pace the loop on the wall clock and report period jitter");
  cmd->add_flag("--no-report", o->no_report, "Skip report.html and the figures");
  ctx.on_run(cmd, [o](Context& c) { return run_run(c, *o); });
}

struct ScenariosOptions {
  bool json = false;
};

void setup_scenarios(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand("scenarios", "List the built-in scenarios");
  auto o = std::make_shared<ScenariosOptions>();
  cmd->add_flag("--json", o->json, "Print JSON: {\"scenarios\": [{\"name\", \"description\"}, ...]}");
  ctx.on_run(cmd, [o](Context& c) {
    Json list = Json::array();
    Table table({"NAME", "DESCRIPTION"});
    for (const auto& [name, description] : app::builtin_scenarios()) {
      list.push_back({{"name", name}, {"description", description}});
      table.add_row({name, description});
    }
    if (o->json) {
      print_json(c.out(), Json{{"scenarios", list}});
    } else {
      table.print(c.out());
    }
    return 0;
  });
}

const CommandRegistrar kRun("run", setup_run);
const CommandRegistrar kScenarios("scenarios", setup_scenarios);

}  // namespace
}  // namespace tendril::cli
