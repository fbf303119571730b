// `tendril bench`: runs the built-in Google Benchmarks (bench/*_bench.cpp) in this process and
// reports, per benchmark, the median real time of the repetitions and the allocations per call.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <memory>
#include <ostream>
#include <sstream>
#include <thread>

#include "cli_util.hpp"
#include "command.hpp"

namespace tendril::cli {
namespace {

struct BenchOptions {
  std::string filter;
  double min_time = 0.1;
  int repetitions = 5;
  bool json = false;
};

struct BenchResult {
  std::string name;
  std::vector<double> real_ns;      // one per repetition
  std::vector<double> allocations;  // one per repetition, if the benchmark reports them
  std::string error;
};

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/// Collects the per-repetition runs; prints nothing.
class CollectingReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration) continue;
      std::string name = run.run_name.function_name;
      if (!run.run_name.args.empty()) name += "/" + run.run_name.args;
      if (!run.run_name.threads.empty()) name += "/" + run.run_name.threads;
      auto [it, inserted] = index_.try_emplace(name, results_.size());
      if (inserted) results_.push_back({name, {}, {}, {}});
      BenchResult& result = results_[it->second];
      if (run.error_occurred) {
        result.error = run.error_message;
        continue;
      }
      result.real_ns.push_back(run.GetAdjustedRealTime() /
                               benchmark::GetTimeUnitMultiplier(run.time_unit) * 1e9);
      const auto counter = run.counters.find("allocations_per_call");
      if (counter != run.counters.end()) result.allocations.push_back(counter->second.value);
    }
  }

  const std::vector<BenchResult>& results() const { return results_; }

 private:
  std::vector<BenchResult> results_;
  std::map<std::string, size_t> index_;
};

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) {
        const auto start = line.find_first_not_of(" \t", colon + 1);
        return start == std::string::npos ? std::string() : line.substr(start);
      }
    }
  }
  return "unknown";
}

int run_bench(Context& ctx, const BenchOptions& opts) {
  if (!(opts.min_time > 0.0)) {
    throw ArgError("--min-time",
                   "must be a positive number of seconds, got " + format_number(opts.min_time));
  }
  if (opts.repetitions < 1) {
    throw ArgError("--repetitions", "must be at least 1, got " + std::to_string(opts.repetitions));
  }
  std::ostringstream min_time;
  min_time.precision(17);
  min_time << opts.min_time;
  std::vector<std::string> args{
      "tendril-bench",
      "--benchmark_filter=" + (opts.filter.empty() ? std::string(".") : opts.filter),
      "--benchmark_min_time=" + min_time.str(),
      "--benchmark_repetitions=" + std::to_string(opts.repetitions),
  };
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  int argc = static_cast<int>(args.size());
  benchmark::Initialize(&argc, argv.data());

  CollectingReporter reporter;
  std::ostringstream bench_errors;
  reporter.SetErrorStream(&bench_errors);
  reporter.SetOutputStream(&bench_errors);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();

  const std::vector<BenchResult>& results = reporter.results();
  if (results.empty() && !opts.filter.empty()) {
    std::string detail = bench_errors.str();
    while (!detail.empty() && detail.back() == '\n') detail.pop_back();
    if (detail.rfind("Failed to match", 0) == 0) detail.clear();
    throw ArgError("--filter", "no benchmark matches '" + opts.filter + "'" +
                                   (detail.empty() ? "" : ": " + detail));
  }

  const std::string cpu = cpu_model();
  const unsigned cores = std::thread::hardware_concurrency();
  if (opts.json) {
    Json list = Json::array();
    for (const BenchResult& r : results) {
      Json j{{"name", r.name},
             {"median_ns", number_json(median(r.real_ns))},
             {"allocations_per_call",
              r.allocations.empty() ? Json(nullptr) : number_json(median(r.allocations))},
             {"repetitions", r.real_ns.size()}};
      if (!r.error.empty()) j["error"] = r.error;
      list.push_back(std::move(j));
    }
    print_json(ctx.out(), Json{{"cpu", cpu}, {"cores", cores}, {"benchmarks", list}});
  } else {
    ctx.out() << "cpu: " << cpu << " (" << cores << " cores)\n"
              << "median of " << opts.repetitions << " repetitions, min time "
              << format_number(opts.min_time) << " s each\n\n";
    Table table({"NAME", "MEDIAN_NS", "ALLOCS/CALL", "NOTE"});
    for (const BenchResult& r : results) {
      table.add_row({r.name, format_number(median(r.real_ns), 5),
                     r.allocations.empty() ? "-" : format_number(median(r.allocations), 4),
                     r.error});
    }
    table.print(ctx.out());
    if (results.empty()) ctx.out() << "(no benchmarks are built in)\n";
  }
  for (const BenchResult& r : results) {
    if (!r.error.empty()) return 1;
  }
  return 0;
}

void setup_bench(CLI::App& app, Context& ctx) {
  auto* cmd = app.add_subcommand("bench", "Run the built-in benchmarks (Google Benchmark)");
  auto opts = std::make_shared<BenchOptions>();
  cmd->add_option("--filter", opts->filter, "Run only benchmarks whose name matches REGEX");
  cmd->add_option("--min-time", opts->min_time, "Minimum time per repetition [s] (default 0.1)");
  cmd->add_option("--repetitions", opts->repetitions,
                  "Repetitions per benchmark; the median is reported (default 5)");
  cmd->add_flag("--json", opts->json, "Print JSON (INTERFACES.md)");
  ctx.on_run(cmd, [opts](Context& c) { return run_bench(c, *opts); });
}

const CommandRegistrar kBench("bench", setup_bench);

}  // namespace
}  // namespace tendril::cli
