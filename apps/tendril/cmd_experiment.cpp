// `tendril experiment NAME` and `tendril experiments`: run a built-in sweep of many runs and
// write its folder; list the built-in experiments (INTERFACES.md, docs/experiments.md).

#include <unistd.h>

#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>

#include "cli_util.hpp"
#include "command.hpp"
#include "tendril/app/experiment.hpp"

namespace tendril::cli {
namespace {

struct ExperimentCmdOptions {
  std::string name;
  int trials = 0;
  long long seed = 1;
  std::string out;
  std::vector<std::string> set;
  bool quiet = false;
  bool json = false;
  bool strict = false;
  bool no_files = false;
};

std::string cell_text(const app::ExperimentValue& v) {
  if (const double* d = std::get_if<double>(&v)) return format_number(*d);
  return std::get<std::string>(v);
}

int run_experiment_cmd(Context& ctx, const ExperimentCmdOptions& o) {
  if (o.seed < 0) throw InputError("experiment: --seed: must be >= 0, got " + std::to_string(o.seed));
  app::ExperimentOptions eo;
  eo.trials = o.trials;
  eo.seed = static_cast<std::uint64_t>(o.seed);
  eo.out_dir = o.out;
  eo.quiet = o.quiet || o.json;
  eo.write_files = !o.no_files;
  eo.overrides = o.set;
  const bool show = !eo.quiet && isatty(2);
  std::ostream& err = ctx.err();
  if (show) {
    eo.progress = [&err](int done, int total) {
      err << "\r" << done << " / " << total << std::flush;
      if (done == total) err << "\n";
    };
  }
  if (!eo.quiet) eo.status = [&err](const std::string& line) { err << line << "\n"; };
  const app::ExperimentResult r = app::run_experiment(o.name, eo);
  if (o.json) {
    ctx.out() << app::experiment_json(r);
  } else {
    ctx.out() << "experiment " << r.experiment << " (seed " << r.seed << ", " << r.trials << " trials) in "
              << format_number(r.wall_time_s) << " s\n";
    for (const std::string& n : r.notes) ctx.out() << "note: " << n << "\n";
    if (!r.rows.empty()) {
      const std::vector<std::string> columns = app::experiment_columns(r);
      Table rows(columns);
      for (const app::ExperimentRow& row : r.rows) {
        std::vector<std::string> cells(columns.size());
        for (const auto& [k, v] : row.cells)
          cells[static_cast<size_t>(std::find(columns.begin(), columns.end(), k) - columns.begin())] = cell_text(v);
        rows.add_row(cells);
      }
      ctx.out() << "\n";
      rows.print(ctx.out());
    }
    ctx.out() << "\n";
    print_metrics_and_checks(ctx.out(), r.metrics, r.checks);
    if (!r.dir.empty()) {
      ctx.out() << "folder: " << r.dir.string() << "\n";
      ctx.out() << "report: " << (r.dir / "report.html").string() << "\n";
    }
  }
  return o.strict && !r.all_checks_ok() ? 3 : 0;
}

void setup_experiment(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand("experiment", "Run a built-in experiment (a sweep of many runs) and write its folder");
  auto o = std::make_shared<ExperimentCmdOptions>();
  cmd->add_option("NAME", o->name, "Experiment name (see `tendril experiments`)")->required();
  cmd->add_option("--trials", o->trials, "Trials per case (default: the experiment's own)")->check(CLI::Range(1, 1000000));
  cmd->add_option("--seed", o->seed, "Seed of the sweep; trial i uses a seed derived from it (default 1)");
  cmd->add_option("--out", o->out, "Folder (default runs/<experiment>-<time>)");
  cmd->add_option("--set", o->set, "Override a field of every scenario the experiment runs: key.path=value (repeatable)");
  cmd->add_flag("--quiet", o->quiet, "No progress on standard error");
  cmd->add_flag("--json", o->json, "Print the experiment's JSON on standard output");
  cmd->add_flag("--strict", o->strict, "Exit with status 3 when a check fails");
  cmd->add_flag("--no-files", o->no_files, "Write no folder (print only)");
  ctx.on_run(cmd, [o](Context& c) { return run_experiment_cmd(c, *o); });
}

struct ExperimentsOptions {
  bool json = false;
};

void setup_experiments(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand("experiments", "List the built-in experiments");
  auto o = std::make_shared<ExperimentsOptions>();
  cmd->add_flag("--json", o->json,
                "Print JSON: {\"experiments\": [{\"name\", \"description\", \"default_trials\"}, ...]}");
  ctx.on_run(cmd, [o](Context& c) {
    Json list = Json::array();
    Table table({"NAME", "TRIALS", "DESCRIPTION"});
    for (const app::ExperimentInfo& e : app::builtin_experiments()) {
      list.push_back({{"name", e.name}, {"description", e.description}, {"default_trials", e.default_trials}});
      table.add_row({e.name, std::to_string(e.default_trials), e.description});
    }
    if (o->json) {
      print_json(c.out(), Json{{"experiments", list}});
    } else {
      table.print(c.out());
    }
    return 0;
  });
}

const CommandRegistrar kExperiment("experiment", setup_experiment);
const CommandRegistrar kExperiments("experiments", setup_experiments);

}  // namespace
}  // namespace tendril::cli
