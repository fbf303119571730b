// The experiment framework: JSON and CSV of a result, seeds of trials, the folder.

#include "tendril/app/experiment.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "tendril/model/error.hpp"

namespace tendril::app {
namespace {

ExperimentResult sample_result() {
  ExperimentResult r;
  r.experiment = "sample";
  r.robot = "bajo3seg";
  r.seed = 7;
  r.trials = 2;
  r.metrics["detection_rate.seg1"] = 0.5;
  r.metrics["latency_s.median"] = 0.25;
  r.rows.push_back(ExperimentRow().add("segment", "seg1").add("trial", 0.0).add("latency_s", 0.25));
  r.rows.push_back(ExperimentRow().add("segment", "seg,2").add("trial", 1.0).add("note", "a \"quoted\" text"));
  add_check(r, "detection_rate.seg1", ">=", 0.9);
  add_check(r, "latency_s.median", "<=", 0.6);
  add_check(r, "missing.metric", "<=", 1.0);
  ReportPlot p;
  p.title = "Latency";
  p.y_label = "latency";
  p.time = {0.0, 1.0};
  p.series.push_back({"seg1", "s", {0.25, 0.3}});
  r.plots.push_back(p);
  return r;
}

TEST(Experiment, ChecksCompareMetricsAndAMissingMetricFails) {
  const ExperimentResult r = sample_result();
  ASSERT_EQ(r.checks.size(), 3u);
  EXPECT_FALSE(r.checks[0].ok);
  EXPECT_TRUE(r.checks[1].ok);
  EXPECT_FALSE(r.checks[2].ok);
  EXPECT_EQ(r.checks[1].name, "latency_s.median <= 0.6");
  EXPECT_FALSE(r.all_checks_ok());
}

TEST(Experiment, JsonHasTheInterfaceFields) {
  const auto j = nlohmann::json::parse(experiment_json(sample_result()));
  EXPECT_EQ(j.at("experiment"), "sample");
  EXPECT_EQ(j.at("seed"), 7);
  EXPECT_EQ(j.at("trials"), 2);
  EXPECT_DOUBLE_EQ(j.at("metrics").at("latency_s.median").get<double>(), 0.25);
  ASSERT_EQ(j.at("rows").size(), 2u);
  EXPECT_EQ(j.at("rows")[0].at("segment"), "seg1");
  EXPECT_DOUBLE_EQ(j.at("rows")[0].at("latency_s").get<double>(), 0.25);
  EXPECT_FALSE(j.at("rows")[1].contains("latency_s"));
  ASSERT_EQ(j.at("checks").size(), 3u);
  EXPECT_TRUE(j.at("checks")[2].at("value").is_null());
}

TEST(Experiment, CsvTakesTheUnionOfColumnsAndQuotes) {
  const std::string csv = experiment_csv(sample_result());
  EXPECT_EQ(csv,
            "segment,trial,latency_s,note\n"
            "seg1,0,0.25,\n"
            "\"seg,2\",1,,\"a \"\"quoted\"\" text\"\n");
}

TEST(Experiment, DerivedSeedsAreDistinctAndRepeatable) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t i = 0; i < 1000; ++i) seen.insert(derive_seed(1, i));
  EXPECT_EQ(seen.size(), 1000u);
  EXPECT_EQ(derive_seed(1, 5), derive_seed(1, 5));
  EXPECT_NE(derive_seed(1, 5), derive_seed(2, 5));
  EXPECT_NE(derive_seed(0, 0), 0u);
}

TEST(Experiment, UnknownNameIsAnInputErrorNamingIt) {
  ExperimentOptions o;
  o.write_files = false;
  try {
    run_experiment("no-such-sweep", o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown name 'no-such-sweep'"), std::string::npos) << e.what();
  }
}

TEST(Experiment, FolderHoldsJsonCsvFiguresAndReport) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("tendril-experiment-test-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ExperimentResult r = sample_result();
  write_experiment_files(r, dir);
  EXPECT_EQ(r.dir, dir);
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
  for (const char* f : {"experiment.json", "rows.csv", "report.html", "figures/latency.svg"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  std::ifstream in(dir / "rows.csv");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), experiment_csv(r));
  fs::remove_all(dir);
}

TEST(Experiment, BadPlotsWriteNothing) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("tendril-experiment-bad-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  ExperimentResult r = sample_result();
  r.plots[0].time = {1.0, 0.0};  // decreasing time stamps
  EXPECT_THROW(write_experiment_files(r, dir), InputError);
  EXPECT_FALSE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(dir.string() + ".partial"));
  EXPECT_TRUE(r.dir.empty());
}

TEST(Experiment, EveryBuiltinHasANameDescriptionAndTrials) {
  std::set<std::string> names;
  for (const ExperimentInfo& e : builtin_experiments()) {
    EXPECT_TRUE(names.insert(e.name).second) << "duplicate " << e.name;
    EXPECT_GT(std::string(e.description).size(), 10u) << e.name;
    EXPECT_GE(e.default_trials, 1) << e.name;
    EXPECT_NE(e.run, nullptr) << e.name;
  }
}

}  // namespace
}  // namespace tendril::app
